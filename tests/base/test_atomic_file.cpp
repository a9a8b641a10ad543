#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cf/base/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
/// The directories made here, removed when the process exits.
struct Made {
  std::vector<fs::path> dirs;
  ~Made() {
    std::error_code ec;
    for (const auto& d : dirs) fs::remove_all(d, ec);
  }
};
fs::path temp_dir(const std::string& name) {
  static Made made;
  auto d = fs::temp_directory_path() / ("cf_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  made.dirs.push_back(d);
  return d;
}
}  // namespace

TEST(AtomicFile, CommitReplacesTheTargetAndLeavesNoTemporary) {
  const auto d = temp_dir("commit");
  const auto target = d / "out.jsonl";
  { std::ofstream(target) << "old"; }
  {
    cf::AtomicFile f(target.string());
    f.write("new ");
    f.write(std::string(3 << 20, 'x'));  // larger than the buffer
    // Before commit the old content is still there.
    EXPECT_EQ(slurp(target), "old");
    f.commit();
  }
  const auto got = slurp(target);
  EXPECT_EQ(got.size(), 4u + (3u << 20));
  EXPECT_EQ(got.substr(0, 4), "new ");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, DestroyedWithoutCommitLeavesTheOldFile) {
  const auto d = temp_dir("abort");
  const auto target = d / "out.jsonl";
  { std::ofstream(target) << "old"; }
  {
    cf::AtomicFile f(target.string());
    f.write("partial");
  }
  EXPECT_EQ(slurp(target), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, UnwritableDirectoryThrowsNamingThePath) {
  try {
    cf::AtomicFile f("/nonexistent-dir-cf/out.jsonl");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-cf/out.jsonl.tmp."), std::string::npos) << e.what();
  }
}
