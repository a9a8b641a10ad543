#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cf/base/output_lock.hpp"

namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("cf_lock_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
void touch(const fs::path& p) { std::ofstream(p) << "x"; }
}  // namespace

TEST(OutputLock, ASecondHolderIsRefusedWithThePidAndTheLockFileGoesOnRelease) {
  const auto d = temp_dir("second");
  const auto lock = (d / "out.jsonl.lock").string();
  {
    cf::OutputLock first(lock, "out.jsonl");
    EXPECT_TRUE(fs::exists(lock));
    try {
      cf::OutputLock second(lock, "out.jsonl");  // another open file description: flock conflicts
      FAIL() << "second lock taken";
    } catch (const cf::OutputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("out.jsonl is being written by another process (pid " + std::to_string(::getpid())),
                std::string::npos)
          << m;
      EXPECT_NE(m.find(lock), std::string::npos) << m;
    }
  }
  EXPECT_FALSE(fs::exists(lock));
  cf::OutputLock again(lock, "out.jsonl");  // free again
  fs::remove_all(d);
}

TEST(OutputLock, TheLockOfAKilledHolderIsFree) {
  const auto d = temp_dir("killed");
  const auto lock = (d / "x.lock").string();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    cf::OutputLock held(lock, "x");
    char c = 1;
    (void)!::write(ready[1], &c, 1);
    for (;;) ::pause();
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_THROW(cf::OutputLock(lock, "x"), cf::OutputError);  // held by the live child
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(fs::exists(lock));     // kill -9 leaves the file behind...
  EXPECT_NO_THROW(cf::OutputLock(lock, "x"));  // ...but not the lock
  EXPECT_FALSE(fs::exists(lock));
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(d);
}

TEST(OutputLock, TemporaryTargetParsesOnlyAtomicFileTemporaries) {
  EXPECT_EQ(cf::temporary_target("a.tar.tmp.123"), "a.tar");
  EXPECT_EQ(cf::temporary_target("a.json" + cf::temporary_suffix(7)), "a.json");
  EXPECT_FALSE(cf::temporary_target("a.tar"));
  EXPECT_FALSE(cf::temporary_target("a.tmp."));
  EXPECT_FALSE(cf::temporary_target("a.tmp.12x"));
  EXPECT_FALSE(cf::temporary_target(".tmp.12"));
  EXPECT_FALSE(cf::temporary_target("a.tmp.json"));
}

TEST(OutputLock, RemoveStaleTemporariesRemovesOnlyTheChosenTargets) {
  const auto d = temp_dir("stale");
  fs::create_directories(d / "sub");
  for (const char* n : {"a.jsonl.tmp.1", "a.jsonl.tmp.99999", "a.jsonl", "b.jsonl.tmp.5", "a.jsonl.tmp.x"})
    touch(d / n);
  touch(d / "sub" / "a.jsonl.tmp.3");
  const auto is_a = [](const std::string& t) { return t == "a.jsonl"; };
  EXPECT_EQ(cf::remove_stale_temporaries(d.string(), is_a), 2u);
  EXPECT_FALSE(fs::exists(d / "a.jsonl.tmp.1"));
  EXPECT_FALSE(fs::exists(d / "a.jsonl.tmp.99999"));
  for (const char* n : {"a.jsonl", "b.jsonl.tmp.5", "a.jsonl.tmp.x", "sub/a.jsonl.tmp.3"}) EXPECT_TRUE(fs::exists(d / n)) << n;
  EXPECT_EQ(cf::remove_stale_temporaries(d.string(), is_a, true), 1u);
  EXPECT_FALSE(fs::exists(d / "sub" / "a.jsonl.tmp.3"));
  EXPECT_EQ(cf::remove_stale_temporaries((d / "missing").string(), is_a), 0u);
  fs::remove_all(d);
}

TEST(AtomicFile, AFileSizeLimitIsAnOutputErrorNamingTheTargetAndLeavesNothing) {
  const auto d = temp_dir("efbig");
  const auto target = (d / "big.bin").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int code = 3;
    try {
      cf::AtomicFile f(target);
      f.write(std::string(3 << 20, 'x'));
      f.commit();
      code = 4;
    } catch (const cf::OutputError& e) {
      const std::string m = e.what();
      code = m.find("cannot write " + target) != std::string::npos && m.find("File too large") != std::string::npos ? 0 : 5;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(fs::is_empty(d)) << "target or temporary left behind";
  fs::remove_all(d);
}
