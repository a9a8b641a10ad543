#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

using cf::cli::testing::repo;
using cf::cli::testing::run_cfgen;

TEST(CfgenValidate, ExampleScenesAreAllValid) {
  const auto r = run_cfgen("validate " + repo("examples/scenes"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto lines = r.out_lines();
  ASSERT_EQ(lines.size(), 7u) << r.out;
  EXPECT_EQ(lines[0], "OK   " + repo("examples/scenes/blocked_lane.json") + " (scene blocked_lane)");
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(lines[k].rfind("OK   ", 0), 0u) << lines[k];
  EXPECT_EQ(lines.back(), "6 files: 6 valid, 0 invalid");
}

TEST(CfgenValidate, EveryBadFileFailsWithCompilerStyleDiagnostics) {
  const auto r = run_cfgen("validate " + repo("tests/data/bad"));
  EXPECT_EQ(r.exit_code, 1);
  const auto lines = r.out_lines();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "13 files: 0 valid, 13 invalid");
  const std::string missing = repo("tests/data/bad/missing_required.json");
  const auto at = std::find(lines.begin(), lines.end(), "FAIL " + missing);
  ASSERT_NE(at, lines.end()) << r.out;
  ASSERT_NE(at + 1, lines.end());
  EXPECT_EQ(*(at + 1), missing + ":6:18: /ego/footprint/width_m: missing required key \"width_m\"");
}

TEST(CfgenValidate, MixedInputsKeepTheirOrderAndCount) {
  const std::string good = repo("tests/data/scenes/minimal.json");
  const std::string bad = repo("tests/data/bad/wrong_type.json");
  const auto r = run_cfgen("validate " + good + " " + bad + " " + repo("tests/data/scenes/trajectory_ego.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out_lines(), (std::vector<std::string>{
                               "OK   " + good + " (scene minimal)",
                               "FAIL " + bad,
                               bad + ":9:64: /ego/history/1/speed_mps: expected number, got string",
                               "OK   " + repo("tests/data/scenes/trajectory_ego.json") + " (cfgen.trajectory)",
                               "3 files: 2 valid, 1 invalid",
                           }));
}

TEST(CfgenValidate, MissingPathsAndEmptyDirectoriesAreInvalid) {
  const auto dir = std::filesystem::temp_directory_path() / ("cfgen_empty_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto r = run_cfgen("validate /nonexistent/scene.json " + dir.string());
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out_lines(), (std::vector<std::string>{
                               "FAIL /nonexistent/scene.json",
                               "/nonexistent/scene.json: cannot open file: no such file",
                               "FAIL " + dir.string(),
                               dir.string() + ": no *.json files in directory",
                               "2 files: 0 valid, 2 invalid",
                           }));
}

TEST(CfgenValidate, JsonReportIsMachineReadable) {
  const auto r = run_cfgen("validate --json " + repo("tests/data/bad/unknown_reference.json") + " " +
                           repo("examples/scenes/red_light.json"));
  EXPECT_EQ(r.exit_code, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["summary"], (nlohmann::json{{"files", 2}, {"valid", 1}, {"invalid", 1}}));
  ASSERT_EQ(j["files"].size(), 2u);
  const auto& bad = j["files"][0];
  EXPECT_FALSE(bad["valid"].get<bool>());
  ASSERT_EQ(bad["diagnostics"].size(), 2u);
  EXPECT_EQ(bad["diagnostics"][1]["severity"], "error");
  EXPECT_EQ(bad["diagnostics"][1]["line"], 23);
  EXPECT_EQ(bad["diagnostics"][1]["column"], 126);
  EXPECT_EQ(bad["diagnostics"][1]["pointer"], "/map/stop_lines/0/signal_id");
  EXPECT_EQ(bad["diagnostics"][1]["message"], "unknown signal \"tl9\"");
  EXPECT_TRUE(j["files"][1]["valid"].get<bool>());
  EXPECT_EQ(j["files"][1]["id"], "red_light");
  EXPECT_EQ(j["files"][1]["format"], "cfgen.scene");
}

TEST(CfgenValidate, HelpAndUsageErrors) {
  const auto help = run_cfgen("validate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--json"), std::string::npos);
  const auto none = run_cfgen("validate");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("paths is required"), std::string::npos) << none.err;
}
