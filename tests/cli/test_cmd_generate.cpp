// `cfgen generate` end to end: byte-identical output for every --jobs value, the summary, and bad input
// (exit 1, diagnostics, no output unless --skip-invalid).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

namespace fs = std::filesystem;
using cf::cli::testing::repo;
using cf::cli::testing::run_cfgen;
using cf::cli::testing::slurp;

namespace {
fs::path tmp(const std::string& name) { return cf::cli::testing::scratch("cfgen_gen", name); }
}  // namespace

TEST(CmdGenerate, OutputIsByteIdenticalAcrossJobCounts) {
  const auto a = tmp("j1.jsonl"), b = tmp("j2.jsonl"), c = tmp("j3.jsonl");
  const auto summary = tmp("summary.json");
  auto r1 = run_cfgen("generate " + repo("examples/scenes") + " -o " + a.string() + " -j 1 -q --summary-json " +
                      summary.string());
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  ASSERT_EQ(run_cfgen("generate " + repo("examples/scenes") + " -o " + b.string() + " -j 2 -q").exit_code, 0);
  ASSERT_EQ(run_cfgen("generate " + repo("examples/scenes") + " -o " + c.string() + " -j 3 -q").exit_code, 0);
  const std::string s1 = slurp(a);
  ASSERT_FALSE(s1.empty());
  EXPECT_TRUE(s1 == slurp(b)) << "--jobs 2 differs from --jobs 1";
  EXPECT_TRUE(s1 == slurp(c)) << "--jobs 3 differs from --jobs 1";
  // The summary counts what the file holds.
  const auto sj = nlohmann::json::parse(slurp(summary));
  std::size_t lines = 0, exec = 0;
  std::istringstream in(s1);
  for (std::string l; std::getline(in, l); ++lines) exec += nlohmann::json::parse(l)["executable"].get<bool>() ? 1 : 0;
  EXPECT_EQ(sj["scenes_read"], 6);
  EXPECT_EQ(sj["tuples"], lines);
  EXPECT_EQ(sj["executable"], exec);
}

TEST(CmdGenerate, InvalidSceneFailsWithDiagnosticsAndWritesNothing) {
  const auto out = tmp("bad.jsonl");
  fs::remove(out);
  const auto r = run_cfgen("generate " + repo("examples/scenes/red_light.json") + " " +
                           repo("tests/data/bad/missing_required.json") + " -o " + out.string() + " -q");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing_required.json:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // With --skip-invalid the valid scene is generated and the skip is counted.
  const auto r2 = run_cfgen("generate " + repo("examples/scenes/red_light.json") + " " +
                            repo("tests/data/bad/missing_required.json") + " -o " + out.string() + " --json --skip-invalid");
  EXPECT_EQ(r2.exit_code, 0) << r2.err;
  const auto sj = nlohmann::json::parse(r2.out);
  EXPECT_EQ(sj["scenes_read"], 1);
  EXPECT_EQ(sj["scenes_skipped"], 1);
  EXPECT_TRUE(fs::exists(out));
}

TEST(CmdGenerate, UnknownClassIsAnError) {
  const auto r = run_cfgen("generate " + repo("examples/scenes") + " -o " + tmp("x.jsonl").string() + " --classes nope");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown class 'nope'"), std::string::npos) << r.err;
}

// --all-classes: 31 tuples per scene (reference + 30), the forced ones counted in the summary (JSON and text)
// and marked in the file; with --classes, only those classes are forced.
TEST(CmdGenerate, AllClassesForcesEveryClassAndCountsTheForcedTuples) {
  const auto out = tmp("all.jsonl"), summary = tmp("all_summary.json");
  const auto r = run_cfgen("generate " + repo("examples/scenes") + " -o " + out.string() +
                           " -j 2 --all-classes --summary-json " + summary.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sj = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(sj["tuples"], 6 * 31);
  std::int64_t forced = 0;
  std::istringstream in(slurp(out));
  for (std::string l; std::getline(in, l);)
    forced += nlohmann::json::parse(l)["activation"].get<std::string>().rfind("forced: ", 0) == 0;
  EXPECT_GT(forced, 0);
  EXPECT_EQ(sj["forced_tuples"], forced);
  EXPECT_NE(r.err.find(std::to_string(forced) + " of them forced by --all-classes"), std::string::npos) << r.err;

  const auto two = tmp("two.jsonl");
  const auto r2 = run_cfgen("generate " + repo("examples/scenes/red_light.json") + " -o " + two.string() +
                            " -q --all-classes --no-reference --classes turn_left,4");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  std::istringstream in2(slurp(two));
  std::vector<std::string> classes;
  for (std::string l; std::getline(in2, l);) classes.push_back(nlohmann::json::parse(l)["instruction"]["class_id"]);
  EXPECT_EQ(classes, (std::vector<std::string>{"turn_left", "change_to_the_left_lane"}));
}
