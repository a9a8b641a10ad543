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
#include "planner_test_scenes.hpp"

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

TEST(Generate, RedLightOvertakeFromStandstillIsBuiltAsMotionAndRejectedByTheStopLine) {
  // Ego stopped with its front bumper 2 m before a line that is red for the whole horizon (issue 4): the
  // overtake must be built as the requested motion (pull away, change left) and rejected by the stop line.
  cf::core::testing::RoadSpec spec;
  spec.ego_speed_mps = 0.0;
  auto scene = cf::core::testing::three_lane_scene(spec);
  const double front = 0.5 * scene.ego.footprint.length_m;  // ref point = box centre at x = 0
  cf::core::testing::add_signal_stop_line(scene, front + 2.0, -1);
  const auto gen = make_generator();
  const auto st = gen.run(scene);
  EXPECT_TRUE(st.fallback_executable) << st.fallback_failures;
  const auto m = by_class(st);
  ASSERT_TRUE(m.count("overtake_at_a_red_light"));
  const json& o = m.at("overtake_at_a_red_light");
  EXPECT_FALSE(o["executable"]);
  EXPECT_EQ(verdict_of(o, "traffic.stop_line"), "fail") << failing_rules(o);
  // The candidate moves forward and to the left, within the kinematic bounds.
  EXPECT_GT(o["candidate"]["path"][7][0].get<double>(), 3.0);
  EXPECT_GT(o["candidate"]["path"][7][1].get<double>(), 0.3);
  EXPECT_GT(o["candidate"]["speed"][7].get<double>(), 1.0);
  EXPECT_LE(o["candidate"]["kinematics"]["max_accel_mps2"].get<double>(),
            o["candidate"]["kinematics"]["bounds"]["max_accel_mps2"].get<double>() + 1e-9);
  for (const auto& r : o["rules"])
    if (r["rule"] == "traffic.stop_line") {
      EXPECT_LT(r["measured"].get<double>(), 1.0);  // the bumper gets closer than 1.0 m to the red line
    }
  // "stop and wait" holds the ego where it is: executable, 2 m before the line.
  ASSERT_TRUE(m.count("stop_and_wait"));
  const json& w = m.at("stop_and_wait");
  EXPECT_TRUE(w["executable"]) << failing_rules(w);
  for (double v : w["candidate"]["speed"]) EXPECT_EQ(v, 0.0);
}

TEST(Generate, OffRouteTurnIsRejectedByRouteConsistencyAndTheRouteTurnPasses) {
  const auto gen = make_generator();
  const auto st = gen.run(load("intersection_turn"));
  const auto m = by_class(st);
  ASSERT_TRUE(m.count("make_an_unsupported_off_route_turn"));
  const json& off = m.at("make_an_unsupported_off_route_turn");
  EXPECT_FALSE(off["executable"]);
  EXPECT_EQ(verdict_of(off, "route.consistency"), "fail") << failing_rules(off);
  ASSERT_TRUE(m.count("turn_left"));
  EXPECT_EQ(verdict_of(m.at("turn_left"), "route.consistency"), "pass");
  // The reference (expert) tuple and the fallback keep to the route.
  const json ref = json::parse(st.tuples.front().json);
  ASSERT_EQ(ref["origin"], "reference");
  EXPECT_EQ(verdict_of(ref, "route.consistency"), "pass");
  EXPECT_EQ(verdict_of(off["fallback"], "route.consistency"), "pass");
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
  // car_fast, 25 m behind in the target lane at +8 m/s, closes in while the ego is half-way into lane_l: the
  // constant-velocity TTC drops below 1.5 s (about 1.0 s at the 1.5 s sample, see make_scenes.py).
  EXPECT_EQ(verdict_of(c, "safety.ttc"), "fail") << failing_rules(c);
  for (const auto& r : c["rules"])
    if (r["rule"] == "safety.ttc") {
      ASSERT_TRUE(r["measured"].is_number()) << r.dump();
      EXPECT_LT(r["measured"].get<double>(), 1.5) << r.dump();
      EXPECT_GE(r["measured"].get<double>(), 0.0) << r.dump();
      ASSERT_FALSE(r["ids"].empty());
      EXPECT_EQ(r["ids"][0], "car_fast") << r.dump();
      // Already while the ego is moving into lane_l (half-way at about 1.8 s), not only at contact.
      ASSERT_TRUE(r["first_violation_us"].is_number()) << r.dump();
      EXPECT_LE(r["first_violation_us"].get<std::int64_t>(), 2'000'000) << r.dump();
    }
  // Staying in the lane is unaffected by the car behind in the other lane.
  ASSERT_TRUE(m.count("keep_speed"));
  EXPECT_EQ(verdict_of(m.at("keep_speed"), "safety.ttc"), "pass") << failing_rules(m.at("keep_speed"));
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

// all_classes: every scene gets all 30 counterfactual classes. Those the cues activate are the same tuples
// as without the option (up to their running tuple index); the others say "forced: inactive: <why>" and are
// counted as forced; every tuple is still labelled by the rules (forced ones too), with the fallback target
// when rejected.
TEST(Generate, AllClassesAddsForcedTuplesAndKeepsTheActivatedOnes) {
  cf::core::GeneratorOptions o;
  o.tool_version = "cfgen test";
  const cf::core::Generator plain(o);
  o.all_classes = true;
  const cf::core::Generator all(o);
  int forced_total = 0, forced_executable = 0;
  for (const auto& name : kScenes) {
    const auto sc = load(name);
    const auto a = all.run(sc), p = plain.run(sc);
    EXPECT_EQ(a.activated, 30) << name;
    const auto ma = by_class(a), mp = by_class(p);
    EXPECT_EQ(ma.size(), 30u) << name;
    cf::core::GenerateSummary sum;
    sum.add(a);
    int forced = 0;
    for (const auto& t : a.tuples) forced += t.forced;
    json fallback_path;
    EXPECT_EQ(sum.forced_tuples, forced);
    EXPECT_EQ(forced, 30 - static_cast<int>(mp.size())) << name;
    for (const auto& [cls, j] : ma) {
      const std::string act = j["activation"];
      if (mp.count(cls)) {
        json x = j, y = mp.at(cls);
        x.erase("tuple_id");
        y.erase("tuple_id");
        EXPECT_EQ(x, y) << name << " " << cls;
      } else {
        ++forced_total;
        EXPECT_EQ(act.rfind("forced: inactive: ", 0), 0u) << name << " " << cls << ": " << act;
        if (j["executable"]) ++forced_executable;
      }
      // Rejected (forced or not): the scene's one fallback target.
      if (!j["executable"]) {
        EXPECT_TRUE(j["fallback_used"]);
        if (fallback_path.is_null()) fallback_path = j["path"];
        EXPECT_EQ(j["path"], fallback_path) << name << " " << cls;
      }
    }
    // The reference tuple is unchanged.
    ASSERT_FALSE(a.tuples.empty());
    EXPECT_EQ(a.tuples.front().json, p.tuples.front().json) << name;
  }
  EXPECT_GT(forced_total, 60);
  EXPECT_GT(forced_executable, 0);                // e.g. "stop" on a free road is still executable
  EXPECT_LT(forced_executable, forced_total / 2);  // most forced requests are rejected
}
