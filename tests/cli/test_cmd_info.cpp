#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

using cf::cli::testing::repo;
using cf::cli::testing::run_cfgen;

namespace {
bool has_line(const std::vector<std::string>& lines, const std::string& l) {
  return std::find(lines.begin(), lines.end(), l) != lines.end();
}
}  // namespace

TEST(CfgenInfo, TextSummaryOfAScene) {
  const auto r = run_cfgen("info " + repo("examples/scenes/multi_lane_leader.json"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto lines = r.out_lines();
  EXPECT_TRUE(has_line(lines, "scene       multi_lane_leader (source native, t0_us 0)")) << r.out;
  EXPECT_TRUE(has_line(lines, "ego         ego: footprint 4.8 x 2 m (reference 0 m behind centre), speed 12 m/s, "
                              "pose (0, 0, 0 rad)"))
      << r.out;
  EXPECT_TRUE(has_line(lines, "history     4 samples, -1.5 .. 0 s")) << r.out;
  EXPECT_TRUE(has_line(lines, "expert      yes, 8 samples, 0.5 .. 4 s")) << r.out;
  EXPECT_TRUE(has_line(lines, "route       150 m, 1 lanes, commands: follow@0m")) << r.out;
  EXPECT_TRUE(has_line(lines, "lanes       3 (driving 3)")) << r.out;
  EXPECT_TRUE(has_line(lines, "drivable    1 polygons, 4 vertices, 0 holes")) << r.out;
  EXPECT_TRUE(has_line(lines, "agents      2 (vehicle 2)")) << r.out;
  EXPECT_TRUE(has_line(lines, "sensors     1: rgb_front")) << r.out;
}

TEST(CfgenInfo, JsonSummaryCountsByTypeAndSignalStates) {
  const auto r = run_cfgen("info --json " + repo("examples/scenes/red_light.json"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["id"], "red_light");
  EXPECT_EQ(j["lanes"]["total"], 12);
  EXPECT_EQ(j["zones"]["by_kind"]["junction"], 1);
  EXPECT_EQ(j["stop_lines"], 3);
  EXPECT_EQ(j["signals"]["state_at_t0"]["tl_main"], "red");
  EXPECT_EQ(j["signals"]["state_at_t0"]["tl_cross"], "green");
  EXPECT_EQ(j["agents"]["by_class"]["vehicle"], 2);
  EXPECT_EQ(j["ego"]["history_samples"], 4);
  EXPECT_TRUE(j["ego"]["expert_future"].get<bool>());
  EXPECT_DOUBLE_EQ(j["route"]["length_m"].get<double>(), 120.0);
  EXPECT_EQ(j["drivable"]["vertices"], 12);
}

TEST(CfgenInfo, RouteLengthFollowsTheTurn) {
  const auto r = run_cfgen("info --json " + repo("examples/scenes/intersection_turn.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // 19.5 m straight, a quarter circle of radius 12.25 m (sampled: chords slightly shorter), 69.5 m north.
  EXPECT_NEAR(j["route"]["length_m"].get<double>(), 19.5 + 12.25 * 3.14159265358979 / 2 + 69.5, 0.05);
  EXPECT_EQ(j["route"]["commands"][0]["command"], "left");
}

TEST(CfgenInfo, InvalidSceneGivesDiagnosticsOnStderrAndNoOutput) {
  const std::string bad = repo("tests/data/bad/unknown_key.json");
  const auto r = run_cfgen("info " + bad);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, bad + ":18:9: /map/lanes/0/bidirectonal: unknown key \"bidirectonal\" (did you mean "
                         "\"bidirectional\"?)\n");
}

TEST(CfgenInfo, Help) {
  const auto r = run_cfgen("info --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
}
