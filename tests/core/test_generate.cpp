// Algorithm 1 end to end on the example scenes: the key labels and the rule that decides them, the fallback's
// own checks, determinism, and a golden file of the whole output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cf/core/generate.hpp"
#include "cf/io/native_scene.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string> kScenes = {"blocked_lane",      "intersection_turn", "lane_change_traffic",
                                          "multi_lane_leader", "pedestrian_crosswalk", "red_light"};

cf::scene::Scene load(const std::string& name) {
  auto r = cf::io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
  if (!r) {
    std::string msg;
    for (const auto& d : r.diagnostics()) msg += cf::format_diagnostic(d) + "\n";
    throw std::runtime_error(msg);
  }
  return *r;
}

cf::core::Generator make_generator() {
  cf::core::GeneratorOptions o;
  o.tool_version = "cfgen test";
  return cf::core::Generator(o);
}

/// Tuples of a scene by class id (counterfactual only).
std::map<std::string, json> by_class(const cf::core::SceneTuples& st) {
  std::map<std::string, json> m;
  for (const auto& t : st.tuples) {
    json j = json::parse(t.json);
    if (j["origin"] == "counterfactual") m[j["instruction"]["class_id"]] = j;
  }
  return m;
}

std::string verdict_of(const json& tuple, const std::string& rule) {
  for (const auto& r : tuple["rules"])
    if (r["rule"] == rule) return r["verdict"];
  return "missing";
}

std::string failing_rules(const json& tuple) {
  std::string s;
  for (const auto& r : tuple["rules"])
    if (r["verdict"] == "fail") s += std::string(s.empty() ? "" : ",") + r["rule"].get<std::string>();
  return s;
}

}  // namespace

TEST(Generate, RedLightOvertakeIsRejectedByTheStopLineAndStopIsExecutable) {
  const auto gen = make_generator();
  const auto m = by_class(gen.run(load("red_light")));
  ASSERT_TRUE(m.count("overtake_at_a_red_light"));
  const json& o = m.at("overtake_at_a_red_light");
  EXPECT_FALSE(o["executable"]);
  EXPECT_TRUE(o["fallback_used"]);
  EXPECT_EQ(verdict_of(o, "traffic.stop_line"), "fail") << failing_rules(o);
  ASSERT_TRUE(m.count("stop"));
  EXPECT_TRUE(m.at("stop")["executable"]) << failing_rules(m.at("stop"));
  // The rejected tuple keeps its text and carries the fallback target, which stops before the line.
  EXPECT_EQ(o["instruction"]["text"], "overtake at a red light");
  EXPECT_FALSE(o["fallback"].is_null());
  EXPECT_NE(o["path"], o["candidate"]["path"]);
  EXPECT_LT(o["speed"][7].get<double>(), 0.3);
}

TEST(Generate, BlockedLaneBypassLeftIsExecutableOnlyWithAFreeLeftCorridor) {
  const auto gen = make_generator();
  auto scene = load("blocked_lane");
  auto m = by_class(gen.run(scene));
  ASSERT_TRUE(m.count("bypass_the_obstacle_on_the_left"));
  EXPECT_TRUE(m.at("bypass_the_obstacle_on_the_left")["executable"])
      << failing_rules(m.at("bypass_the_obstacle_on_the_left"));
  ASSERT_TRUE(m.count("enter_a_blocked_lane"));
  EXPECT_FALSE(m.at("enter_a_blocked_lane")["executable"]);

  // Occupy the left corridor with a car driving alongside: the bypass must no longer be executable (either
  // not activated, or rejected by the checks).
  cf::scene::Agent blocker;
  blocker.id = "zz_left_blocker";
  blocker.cls = cf::scene::AgentClass::kVehicle;
  const auto& ego = scene.ego.current();
  const cf::Pose2 start{ego.pose.position + Eigen::Vector2d(-std::sin(ego.pose.yaw_rad), std::cos(ego.pose.yaw_rad)) * 3.5,
                        ego.pose.yaw_rad};
  blocker.trajectory = cf::scene::constant_velocity_prediction(start, ego.speed_mps, 4'000'000, 100'000);
  scene.agents.push_back(blocker);
  cf::scene::sort_by_id(scene);
  m = by_class(gen.run(scene));
  if (m.count("bypass_the_obstacle_on_the_left")) {
    EXPECT_FALSE(m.at("bypass_the_obstacle_on_the_left")["executable"]);
  }
}

TEST(Generate, LaneChangeWithFastCarBehindIsRejectedBySafetyRules) {
  const auto gen = make_generator();
  const auto m = by_class(gen.run(load("lane_change_traffic")));
  ASSERT_TRUE(m.count("change_to_the_left_lane"));
  const json& c = m.at("change_to_the_left_lane");
  EXPECT_FALSE(c["executable"]);
  // The fast car behind in the target lane makes the change unsafe. Today safety.clearance (swept contact at
  // 1.3 s) rejects it while safety.ttc reports no predicted collision: a known gap noted on issue 3.
  const bool safety_fail = verdict_of(c, "safety.ttc") == "fail" || verdict_of(c, "safety.clearance") == "fail";
  EXPECT_TRUE(safety_fail) << failing_rules(c);
  EXPECT_NE(std::string(c["rules"].dump()).find("car_fast"), std::string::npos);
}

TEST(Generate, FallbackPassesItsOwnChecksOnEveryExampleScene) {
  const auto gen = make_generator();
  for (const auto& name : kScenes) {
    const auto st = gen.run(load(name));
    EXPECT_TRUE(st.fallback_executable) << name << ": fallback fails " << st.fallback_failures;
    EXPECT_GT(st.activated, 3) << name;
    for (const auto& t : st.tuples) {
      const json j = json::parse(t.json);
      EXPECT_EQ(j["path"].size(), 8u);
      EXPECT_EQ(j["speed"].size(), 8u);
      // Executable tuples carry the candidate target; rejected ones the fallback's.
      if (j["executable"]) {
        EXPECT_EQ(j["path"], j["candidate"]["path"]) << j["tuple_id"];
      } else {
        EXPECT_TRUE(j["fallback_used"]);
        EXPECT_TRUE(j["fallback"]["executable"]) << j["tuple_id"];
      }
      for (double v : j["speed"]) EXPECT_GE(v, 0.0);
    }
  }
}

TEST(Generate, ReferenceTupleIsRetainedWithExecutableLabel) {
  const auto gen = make_generator();
  const auto st = gen.run(load("blocked_lane"));
  ASSERT_FALSE(st.tuples.empty());
  const json ref = json::parse(st.tuples.front().json);
  EXPECT_EQ(ref["origin"], "reference");
  EXPECT_TRUE(ref["executable"]);
  EXPECT_FALSE(ref["fallback_used"]);
  EXPECT_TRUE(ref.contains("reference_rules_executable"));
}

TEST(Generate, CheckedTrajectoryRoundTripsThroughTheEgoFrame) {
  const cf::Pose2 origin{{12.5, -3.25}, 2.1};
  const cf::Pose2 p{{20.0, 4.0}, -2.9};
  const cf::Pose2 q = cf::core::to_world_frame(origin, cf::core::to_ego_frame(origin, p));
  EXPECT_NEAR(q.position.x(), p.position.x(), 1e-12);
  EXPECT_NEAR(q.position.y(), p.position.y(), 1e-12);
  EXPECT_NEAR(cf::wrap_angle(q.yaw_rad - p.yaw_rad), 0.0, 1e-12);
}

TEST(Generate, OutputIsDeterministicAndMatchesTheGoldenFile) {
  std::string all;
  for (int run = 0; run < 2; ++run) {
    const auto gen = make_generator();
    std::string s;
    for (const auto& name : kScenes)
      for (const auto& t : gen.run(load(name)).tuples) s += t.json + "\n";
    if (run == 0) all = s;
    else EXPECT_EQ(s, all) << "two runs differ";
  }
  const std::string golden = std::string(CF_REPO_DIR) + "/tests/golden/generate/examples.jsonl";
  if (std::getenv("CF_UPDATE_GOLDEN")) {
    std::ofstream(golden, std::ios::binary) << all;
    GTEST_SKIP() << "golden file rewritten: " << golden;
  }
  std::ifstream in(golden, std::ios::binary);
  ASSERT_TRUE(in) << "missing " << golden << " (run with CF_UPDATE_GOLDEN=1)";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_TRUE(ss.str() == all) << "output differs from " << golden << " (review, then CF_UPDATE_GOLDEN=1)";
}
