// Writers against kill -9, a full disk (file-size limit) and a second writer (docs/reliability.md):
// `cfgen generate` (JSONL and --format webdataset), `cfgen export`, `cfgen convert`, `cfgen shards merge`,
// the OpenDRIVE map cache (`cfgen map info --cache`) and `cfgen synth` (with --then-generate).
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include "cf/base/output_lock.hpp"
#include "cli_fixture.hpp"

#ifdef CF_TEST_HAVE_EXPORT  // the shard writers need cf::export
namespace cf::cli::testing {
namespace {

const std::string kScenes = repo("examples/scenes");
const std::string kClip = repo("tests/data/bench2drive/Synthetic_Town99_Route7_Weather3");
const std::string kMap = repo("tests/data/bench2drive/Town99.xodr");

/// Runs `bash -c "<prefix>; exec cfgen <args>"` with output discarded; returns the pid of cfgen itself.
pid_t spawn_cfgen(const std::string& args, const std::string& prefix = "true") {
  const std::string cmd = prefix + "; exec \"" + CF_CFGEN_BIN + "\" " + args + " >/dev/null 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/bash", "bash", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// Every regular file below `dir` (relative path -> bytes).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

/// Names of temporaries (`*.tmp.<digits>`) and lock files below `dir`.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (cf::temporary_target(n) || (n.size() > 5 && n.compare(n.size() - 5, 5, ".lock") == 0)) v.push_back(n);
  }
  return v;
}

double seconds_of(const std::string& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run_cfgen(args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Kills `cfgen <args>` with SIGKILL at `kills` random points of a run (even kills: uniform over 1.2x its
/// duration; odd kills: 0-30 ms after its lock or first temporary appeared; fixed seed), reruns it to completion and returns the directory's files. `check_after_kill` sees the directory
/// after every kill. `reset` prepares the directory before the reference run and the killed runs.
struct KillResult {
  std::map<std::string, std::string> reference, after;
  std::vector<std::string> leftovers;
  int killed_mid_run = 0;
  int temporaries_after_kills = 0;  // *.tmp.* found after each kill, summed (what later runs had to clean)
};
/// `planted`: names (relative to `dir`) of stale temporaries created before the final rerun, as a writer
/// killed between open and rename leaves them; the rerun must remove them.
KillResult kill_and_rerun(const std::string& args, const fs::path& dir, int kills, const std::function<void()>& reset,
                          const std::function<void(int)>& check_after_kill = {},
                          const std::vector<std::string>& planted = {}) {
  KillResult k;
  reset();
  const double duration = seconds_of(args);
  k.reference = snapshot(dir);
  reset();
  std::mt19937 rng(18);
  std::uniform_int_distribution<long> at(0, static_cast<long>(1.2e6 * duration));
  std::uniform_int_distribution<long> in_window(0, 30000);
  for (int i = 0; i < kills; ++i) {
    const pid_t pid = spawn_cfgen(args);
    int status = 0;
    bool reaped = false;
    if (i % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(at(rng)));
    } else {
      // Odd kills land while the writer writes: once its lock or first temporary exists, 0-30 ms later.
      for (int w = 0; w < 20000 && leftovers(dir).empty() && !reaped; ++w) {
        reaped = ::waitpid(pid, &status, WNOHANG) == pid;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      std::this_thread::sleep_for(std::chrono::microseconds(in_window(rng)));
    }
    if (!reaped) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    if (WIFSIGNALED(status)) ++k.killed_mid_run;
    for (const auto& l : leftovers(dir)) k.temporaries_after_kills += cf::temporary_target(l) ? 1 : 0;
    if (check_after_kill) check_after_kill(i);
  }
  for (const auto& p : planted) {
    fs::create_directories((dir / p).parent_path());
    write_text(dir / p, "partial");
  }
  EXPECT_EQ(run_cfgen(args).exit_code, 0) << args;
  k.after = snapshot(dir);
  k.leftovers = leftovers(dir);
  return k;
}

void expect_identical(const KillResult& k) {
  EXPECT_FALSE(k.reference.empty());
  EXPECT_TRUE(k.after == k.reference) << "the rerun after kill -9 differs from an uninterrupted run";
  EXPECT_TRUE(k.leftovers.empty()) << "left behind: " << ::testing::PrintToString(k.leftovers);
  EXPECT_GT(k.killed_mid_run, 0) << "no kill landed inside a run";
  std::cout << "  " << k.killed_mid_run << " kill(s) inside a run, " << k.temporaries_after_kills
            << " temporaries seen after them\n";
}

constexpr int kKills = 6;

TEST(WriterCrash, GenerateJsonlKilledAnywhereIsAbsentOrCompleteAndTheRerunIsIdentical) {
  Scratch s("crash_gen");
  const auto out = s / "tuples.jsonl";
  const std::string args = "generate " + kScenes + " -o " + out.string() + " -q -j 2";
  ASSERT_EQ(run_cfgen(args).exit_code, 0);
  const std::string reference = slurp(out);
  const auto reset = [&] {
    std::error_code ec;
    fs::remove(out, ec);
  };
  const auto k = kill_and_rerun(
      args, s.dir(), kKills, reset,
      [&](int) {
        // A reader sees no file or the complete one, never a prefix.
        if (fs::exists(out)) EXPECT_TRUE(slurp(out) == reference) << "partial output visible after kill -9";
      },
      {"tuples.jsonl.tmp.999999", "tuples.jsonl.tmp.1"});
  expect_identical(k);
  EXPECT_TRUE(k.after.at("tuples.jsonl") == reference);
}

TEST(WriterCrash, GenerateWebDatasetKilledAnywhereRerunsIdenticallyWithoutStrayTemporaries) {
  Scratch s("crash_wds");
  const auto dir = s / "wds";
  const std::string args =
      "generate " + kScenes + " --format webdataset -o " + dir.string() + " --num-shards 2 --no-env -q -j 2";
  const auto reset = [&] {
    fs::remove_all(dir);
    fs::create_directories(dir);
  };
  expect_identical(kill_and_rerun(args, dir, kKills, reset, {},
                                  {"cfgen-00000-000.tar.tmp.999999", "cfgen-00001-003.tar.tmp.2",
                                   "cfgen-00000.manifest.json.tmp.77"}));
}

TEST(WriterCrash, ExportKilledAnywhereRerunsIdenticallyWithoutStrayTemporaries) {
  Scratch s("crash_export");
  const auto tuples = s / "tuples.jsonl";
  ASSERT_EQ(run_cfgen("generate " + kScenes + " -o " + tuples.string() + " -q").exit_code, 0);
  const auto dir = s / "ds";
  for (const std::string fmt : {"jsonl", "webdataset"}) {
    const std::string args = "export " + tuples.string() + " --format " + fmt + " -o " + dir.string() +
                             " --num-shards 3 --no-env -q";
    const auto reset = [&] {
      fs::remove_all(dir);
      fs::create_directories(dir);
    };
    SCOPED_TRACE(fmt);
    // After any kill, `shards verify` accepts the directory only if it is the complete dataset.
    std::map<std::string, std::string> reference;
    const auto k = kill_and_rerun(args, dir, kKills, reset, {},
                                  {"cfgen-00002.jsonl.tmp.999999", "cfgen-00001-000.tar.tmp.5"});
    expect_identical(k);
    reference = k.reference;
    reset();
    std::mt19937 rng(7);
    for (int i = 0; i < 3; ++i) {
      const pid_t pid = spawn_cfgen(args);
      std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<long>(0, 40000)(rng)));
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      if (run_cfgen("shards verify -q " + dir.string()).exit_code == 0) {
        auto now = snapshot(dir);
        for (auto it = now.begin(); it != now.end();)
          it = (cf::temporary_target(fs::path(it->first).filename().string()) ||
                it->first.find(".lock") != std::string::npos)
                   ? now.erase(it)
                   : std::next(it);
        EXPECT_TRUE(now == reference) << "verify accepted an incomplete export";
      }
    }
  }
}

TEST(WriterCrash, ConvertKilledAnywhereRerunsIdenticallyWithoutStrayTemporaries) {
  Scratch s("crash_convert");
  const auto dir = s / "scenes";
  const std::string args = "convert --bench2drive " + kClip + " --map " + kMap + " -o " + dir.string();
  const auto reset = [&] { fs::remove_all(dir); };
  const auto k = kill_and_rerun(args, s.dir(), kKills, reset, {}, {"scenes/x_0015.json.tmp.999999"});
  expect_identical(k);
}

TEST(WriterCrash, ShardsMergeKilledAnywhereRerunsIdenticallyWithoutStrayTemporaries) {
  Scratch s("crash_merge");
  const auto dir = s / "ds";
  ASSERT_EQ(run_cfgen("generate " + kScenes + " --format jsonl -o " + dir.string() + " --num-shards 3 --no-env -q")
                .exit_code,
            0);
  const auto shards_only = snapshot(dir);
  const std::string args = "shards merge -q " + dir.string();
  const auto reset = [&] {
    for (const auto& e : fs::directory_iterator(dir))
      if (!shards_only.count(e.path().filename().string())) fs::remove_all(e.path());
  };
  const auto k = kill_and_rerun(args, dir, kKills, reset, {}, {"cfgen.jsonl.tmp.999999", "cfgen.dataset.json.tmp.3"});
  EXPECT_TRUE(k.after == k.reference);
  EXPECT_TRUE(k.leftovers.empty()) << ::testing::PrintToString(k.leftovers);
  EXPECT_GT(k.reference.size(), shards_only.size());
}

// ---- the OpenDRIVE map cache (`cfgen map info --cache`, also `--map-cache` of generate/convert) ----------------

/// The cache entries (`*.cfmap`) below `dir`.
std::vector<std::string> cache_entries(const fs::path& dir) {
  std::vector<std::string> v;
  if (!fs::exists(dir)) return v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".cfmap") v.push_back(e.path().filename().string());
  return v;
}

TEST(WriterCrash, MapCacheKilledAnywhereIsAbsentOrCompleteAndTheRerunIsIdentical) {
  Scratch s("crash_cache");
  const auto cache = s / "cache";
  const std::string args = "map info " + kMap + " --cache " + cache.string();
  ASSERT_EQ(run_cfgen(args).exit_code, 0);
  ASSERT_EQ(cache_entries(cache).size(), 1u);
  const std::string entry = cache_entries(cache).front();
  const std::string reference = slurp(cache / entry);
  const auto reset = [&] { fs::remove_all(cache); };
  const auto k = kill_and_rerun(
      args, s.dir(), kKills, reset,
      [&](int) {
        // A reader (the next load) finds no entry or the complete one, never a prefix.
        for (const auto& e : cache_entries(cache)) EXPECT_TRUE(slurp(cache / e) == reference) << "partial entry " << e;
      },
      {"cache/" + entry + ".tmp.999999", "cache/" + entry + ".tmp.3"});
  expect_identical(k);
  // The rerun of a killed load is a miss that rewrites the entry, or a hit; either way the entry is the same.
  EXPECT_TRUE(k.after.at("cache/" + entry) == reference);
}

TEST(WriterLock, MapCacheWritersAtOnceAreSafeByConstruction) {
  Scratch s("cache_race");
  const auto cache = s / "cache";
  const std::string args = "map info " + kMap + " --cache " + cache.string();
  ASSERT_EQ(run_cfgen(args).exit_code, 0);
  const std::string entry = cache_entries(cache).front();
  const std::string reference = slurp(cache / entry);
  for (int round = 0; round < 3; ++round) {
    fs::remove_all(cache);
    std::vector<pid_t> pids;
    for (int i = 0; i < 4; ++i) pids.push_back(spawn_cfgen(args));
    for (const pid_t p : pids) {
      int status = 0;
      ::waitpid(p, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a concurrent map info failed";
    }
    EXPECT_EQ(cache_entries(cache), std::vector<std::string>{entry});
    EXPECT_TRUE(slurp(cache / entry) == reference);
    EXPECT_TRUE(leftovers(cache).empty()) << ::testing::PrintToString(leftovers(cache));
  }
  // While another process holds the entry's lock, a load leaves the write to it: exit 0, no entry.
  fs::remove_all(cache);
  fs::create_directories(cache);
  {
    cf::OutputLock held((cache / (entry + ".lock")).string(), entry);
    const CliRun r = run_cfgen(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(cache_entries(cache).empty());
  }
  EXPECT_TRUE(leftovers(cache).empty()) << ::testing::PrintToString(leftovers(cache));
}

// ---- a second writer -----------------------------------------------------------------------------------------

void expect_refused(const CliRun& r, const std::string& lock) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is being written by another process (pid " + std::to_string(::getpid()) + ", lock file " + lock),
            std::string::npos)
      << r.err;
}

TEST(WriterLock, ASecondWriterOfTheSameOutputIsRefusedAndWritesNothing) {
  Scratch s("lock");
  const auto out = s / "t.jsonl";
  {
    cf::OutputLock held((s / "t.jsonl.lock").string(), "t.jsonl");  // stands for a running generate
    expect_refused(run_cfgen("generate " + kScenes + " -o " + out.string() + " -q"), (s / "t.jsonl.lock").string());
    EXPECT_FALSE(fs::exists(out));
  }
  ASSERT_EQ(run_cfgen("generate " + kScenes + " -o " + out.string() + " -q").exit_code, 0);

  const auto ds = s / "ds";
  fs::create_directories(ds);
  {
    cf::OutputLock held((ds / "x-00001.lock").string(), "shard 1");
    expect_refused(run_cfgen("export " + out.string() + " --format jsonl --name x -o " + ds.string() +
                             " --num-shards 2 --no-env -q"),
                   (ds / "x-00001.lock").string());
    EXPECT_FALSE(fs::exists(ds / "x-00000.manifest.json"));
    // Another shard of the same dataset is not blocked (Slurm array tasks share the directory).
    EXPECT_EQ(run_cfgen("export " + out.string() + " --format jsonl --name x -o " + ds.string() +
                        " --num-shards 2 --shard-index 0 --no-env -q")
                  .exit_code,
              0);
  }
  ASSERT_EQ(run_cfgen("export " + out.string() + " --format jsonl --name x -o " + ds.string() +
                      " --num-shards 2 --shard-index 1 --no-env -q")
                .exit_code,
            0);
  {
    cf::OutputLock held((ds / "x.lock").string(), "merge");
    expect_refused(run_cfgen("shards merge -q " + ds.string()), (ds / "x.lock").string());
    EXPECT_FALSE(fs::exists(ds / "x.dataset.json"));
  }
  EXPECT_EQ(run_cfgen("shards merge -q " + ds.string()).exit_code, 0);

  const auto scenes = s / "scenes";
  fs::create_directories(scenes);
  {
    cf::OutputLock held((scenes / ".cfgen-convert.lock").string(), "convert");
    expect_refused(run_cfgen("convert --bench2drive " + kClip + " --map " + kMap + " -o " + scenes.string()),
                   (scenes / ".cfgen-convert.lock").string());
    for (const auto& e : fs::directory_iterator(scenes))
      EXPECT_EQ(e.path().filename(), ".cfgen-convert.lock") << "convert wrote while refused";
  }
  EXPECT_TRUE(leftovers(s.dir()).empty()) << ::testing::PrintToString(leftovers(s.dir()));
}

// ---- a full disk ---------------------------------------------------------------------------------------------

/// Runs cfgen under a file-size limit of `kib` KiB with SIGXFSZ ignored, so writes fail with EFBIG the way
/// they fail with ENOSPC on a full disk.
CliRun run_limited(const std::string& args, int kib) {
  const auto err_path = fs::temp_directory_path() / ("cfgen_limited_stderr_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd = "bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec '" + CF_CFGEN_BIN +
                          "' " + args + "\" >/dev/null 2>'" + err_path.string() + "'";
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_path);
  fs::remove(err_path);
  return r;
}

TEST(WriterFullDisk, EveryWriterFailsClearlyAndLeavesNothingAReaderWouldAccept) {
  Scratch s("full");
  const auto tuples = s / "tuples.jsonl";
  ASSERT_EQ(run_cfgen("generate " + kScenes + " -o " + tuples.string() + " -q").exit_code, 0);
  ASSERT_GT(fs::file_size(tuples), 64u << 10) << "the limit below must cut the output";
  auto expect_clear = [](const CliRun& r) {
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  };
  const auto cut = s / "cut.jsonl";
  expect_clear(run_limited("generate " + kScenes + " -o " + cut.string() + " -q", 16));
  EXPECT_FALSE(fs::exists(cut));

  for (const std::string fmt : {"jsonl", "webdataset"}) {
    SCOPED_TRACE(fmt);
    const auto ds = s / ("ds_" + fmt);
    expect_clear(run_limited("generate " + kScenes + " --format " + fmt + " -o " + ds.string() + " --no-env -q", 16));
    EXPECT_NE(run_cfgen("shards verify -q " + ds.string()).exit_code, 0) << "verify accepts a cut dataset";
    const auto ex = s / ("ex_" + fmt);
    expect_clear(run_limited("export " + tuples.string() + " --format " + fmt + " -o " + ex.string() + " --no-env -q", 16));
    EXPECT_NE(run_cfgen("shards verify -q " + ex.string()).exit_code, 0) << "verify accepts a cut dataset";
  }
  // merge: shards written without a limit, the merged file cut.
  const auto ds = s / "merge";
  ASSERT_EQ(run_cfgen("export " + tuples.string() + " --format jsonl -o " + ds.string() + " --num-shards 2 --no-env -q")
                .exit_code,
            0);
  const auto r = run_limited("shards merge -q " + ds.string(), 16);
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(ds / "cfgen.jsonl"));
  EXPECT_FALSE(fs::exists(ds / "cfgen.dataset.json"));

  const auto scenes = s / "scenes";
  expect_clear(run_limited("convert --bench2drive " + kClip + " --map " + kMap + " -o " + scenes.string(), 4));
  for (const auto& e : fs::directory_iterator(scenes)) {
    // Scenes that fit are complete files; the one that did not is absent.
    EXPECT_EQ(run_cfgen("validate " + e.path().string()).exit_code, 0) << e.path();
  }
  // The map cache: a warning naming the entry, the map info itself still printed, no entry, no temporary.
  const auto cache = s / "cache";
  const CliRun c = run_limited("map info " + kMap + " --cache " + cache.string(), 4);
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.err.find("warning"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("cannot write the map cache"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("File too large"), std::string::npos) << c.err;
  EXPECT_TRUE(cache_entries(cache).empty());
  EXPECT_TRUE(leftovers(s.dir()).empty()) << ::testing::PrintToString(leftovers(s.dir()));
}

// ---- cfgen synth (scene files, the --then-generate tuples, the SUMO work directory in $TMPDIR) -------------
#ifdef CF_TEST_HAVE_SYNTH

/// The synth work directories (`cfgen-synth-*`) under `tmp`.
std::vector<std::string> work_dirs(const fs::path& tmp) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(tmp))
    if (e.path().filename().string().rfind("cfgen-synth-", 0) == 0) v.push_back(e.path().filename().string());
  return v;
}

/// Points $TMPDIR (inherited by every cfgen the test starts) at `dir` for the test's lifetime.
class TmpDirEnv {
 public:
  explicit TmpDirEnv(const fs::path& dir) {
    if (const char* t = std::getenv("TMPDIR")) old_ = t;
    fs::create_directories(dir);
    ::setenv("TMPDIR", dir.c_str(), 1);
  }
  ~TmpDirEnv() {
    if (old_) {
      ::setenv("TMPDIR", old_->c_str(), 1);
    } else {
      ::unsetenv("TMPDIR");
    }
  }

 private:
  std::optional<std::string> old_;
};

TEST(WriterCrash, SynthKilledAnywhereRerunsIdenticallyWithoutStrayTemporaries) {
  Scratch s("crash_synth");
  const TmpDirEnv tmp(s / "tmp");
  const auto scenes = s / "scenes", tuples = s / "t.jsonl";
  const std::string args = "synth --net grid --seed 11 --scenes 3 -q -o " + scenes.string() + " --then-generate " +
                           tuples.string();
  const auto reset = [&] {
    fs::remove_all(scenes);
    fs::remove(tuples);
  };
  const auto k = kill_and_rerun(args, s.dir(), kKills, reset, {},
                                {"scenes/grid_11_x.json.tmp.999999", "t.jsonl.tmp.4",
                                 "tmp/cfgen-synth-AbC123/net.net.xml"});
  expect_identical(k);
  EXPECT_TRUE(work_dirs(s / "tmp").empty()) << ::testing::PrintToString(work_dirs(s / "tmp"));
  EXPECT_GE(k.reference.size(), 4u);  // three scenes and the tuples
}

TEST(WriterLock, ASecondSynthOfTheSameOutputIsRefusedAndALiveWorkDirectoryIsKept) {
  Scratch s("lock_synth");
  const TmpDirEnv tmp(s / "tmp");
  const auto scenes = s / "scenes", tuples = s / "t.jsonl";
  fs::create_directories(scenes);
  const std::string args = "synth --net grid --seed 11 --scenes 1 -q -o " + scenes.string();
  {
    cf::OutputLock held((scenes / ".cfgen-synth.lock").string(), "synth");
    expect_refused(run_cfgen(args), (scenes / ".cfgen-synth.lock").string());
    for (const auto& e : fs::directory_iterator(scenes))
      EXPECT_EQ(e.path().filename(), ".cfgen-synth.lock") << "synth wrote while refused";
  }
  {
    cf::OutputLock held((s / "t.jsonl.lock").string(), "t.jsonl");
    expect_refused(run_cfgen(args + " --then-generate " + tuples.string()), (s / "t.jsonl.lock").string());
    EXPECT_FALSE(fs::exists(tuples));
  }
  // A work directory whose synth is alive (its flock held) survives another synth's sweep; a dead one goes.
  const auto live = s / "tmp" / "cfgen-synth-live01", dead = s / "tmp" / "cfgen-synth-dead01";
  fs::create_directories(live);
  fs::create_directories(dead);
  write_text(live / "net.net.xml", "in use");
  write_text(dead / "net.net.xml", "left by kill -9");
  const int fd = ::open(live.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const CliRun r = run_cfgen(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ::close(fd);
  EXPECT_EQ(work_dirs(s / "tmp"), std::vector<std::string>{"cfgen-synth-live01"});
  EXPECT_TRUE(leftovers(s.dir()).empty()) << ::testing::PrintToString(leftovers(s.dir()));
}

TEST(WriterFullDisk, SynthFailsClearlyAndLeavesNoPartialScene) {
  Scratch s("full_synth");
  const TmpDirEnv tmp(s / "tmp");
  const auto scenes = s / "scenes", net = s / "n.net.xml";
  // The network is made beforehand (without a limit): netgenerate itself does not notice a cut output file.
  ASSERT_EQ(std::system(("netgenerate --grid --grid.number 2 --grid.length 120 -o '" + net.string() + "' >/dev/null 2>&1").c_str()), 0);
  const std::string args = "synth --net " + net.string() + " --seed 11 --scenes 3 -q -o " + scenes.string();
  ASSERT_EQ(run_cfgen(args).exit_code, 0);
  std::uintmax_t smallest = UINTMAX_MAX;
  for (const auto& e : fs::directory_iterator(scenes)) smallest = std::min(smallest, fs::file_size(e.path()));
  fs::remove_all(scenes);
  // The limit lets SUMO's own (small) route files in the work directory through but cuts every scene file.
  const int kib = static_cast<int>(smallest / 1024) - 4;
  ASSERT_GT(kib, 16);
  const CliRun r = run_limited(args, kib);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  if (fs::exists(scenes))
    for (const auto& e : fs::directory_iterator(scenes))
      EXPECT_EQ(run_cfgen("validate " + e.path().string()).exit_code, 0) << "a cut scene file: " << e.path();
  EXPECT_TRUE(work_dirs(s / "tmp").empty()) << ::testing::PrintToString(work_dirs(s / "tmp"));
  EXPECT_TRUE(leftovers(s.dir()).empty()) << ::testing::PrintToString(leftovers(s.dir()));
}

#endif  // CF_TEST_HAVE_SYNTH

}  // namespace
}  // namespace cf::cli::testing
#endif  // CF_TEST_HAVE_EXPORT
