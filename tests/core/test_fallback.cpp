#include "cf/core/fallback.hpp"

#include <gtest/gtest.h>

#include "cf/core/generate.hpp"
#include "cf/io/native_scene.hpp"
#include <nlohmann/json.hpp>
#include "planner_test_scenes.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using testing::cv_agent;
using testing::three_lane_scene;

void expect_monotone_stop_profile(const Fallback& fb, const std::string& where) {
  const auto& v = fb.candidate.trajectory.speed_mps;
  ASSERT_EQ(v.size(), 41u) << where;
  for (std::size_t i = 1; i < v.size(); ++i) {
    EXPECT_LE(v[i], v[i - 1] + 1e-12) << where << " i=" << i;
    EXPECT_GE(v[i], 0.0) << where;
  }
  EXPECT_EQ(fb.candidate.class_id, "fallback");
  EXPECT_FALSE(fb.candidate.intent.target_lane_id);
}

TEST(Fallback, StopsBeforeARedLineWithTheMargin) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 22.0, -1);
  const Fallback fb = build_fallback(compute_scene_cues(s));
  expect_monotone_stop_profile(fb, "red");
  EXPECT_EQ(fb.stop_reason, "stop line s1");
  const auto& tr = fb.candidate.trajectory;
  EXPECT_LT(tr.speed_mps.back(), 0.3);
  for (const auto& p : tr.pose) EXPECT_LE(p.position.x() + 2.4, 22.0 - 1.0);  // front bumper >= 1 m before
  EXPECT_GE(tr.pose.back().position.x() + 2.4, 22.0 - 2.5);  // the line is reachable comfortably: stop at it
  for (const auto& p : tr.pose) EXPECT_NEAR(p.position.y(), 0.0, 1e-9);     // route-aligned lane
}

TEST(Fallback, StopsBehindAStoppedLeaderWithAGap) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("stopped", AgentClass::kVehicle, 30.0, 0.0, 0.0, 0.0));
  const Fallback fb = build_fallback(compute_scene_cues(s));
  expect_monotone_stop_profile(fb, "leader");
  const double rear = 30.0 - 2.25;
  for (const auto& p : fb.candidate.trajectory.pose) EXPECT_GE(rear - (p.position.x() + 2.4), 4.0 - 1e-6);
  EXPECT_LT(fb.candidate.trajectory.speed_mps.back(), 0.3);
}

TEST(Fallback, NearestConstraintWins) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 45.0, -1);
  s.agents.push_back(cv_agent("stopped", AgentClass::kVehicle, 30.0, 0.0, 0.0, 0.0));
  const Fallback fb = build_fallback(compute_scene_cues(s));
  EXPECT_EQ(fb.stop_reason, "obstacle stopped");
  EXPECT_LE(fb.candidate.trajectory.pose.back().position.x() + 2.4, 30.0 - 2.25 - 4.0 + 1e-6);
}

TEST(Fallback, StopsBeforeAPedestrianConflict) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("ped", AgentClass::kPedestrian, 30.0, -6.0, std::numbers::pi / 2, 1.5, 0.5, 0.5));
  const Fallback fb = build_fallback(compute_scene_cues(s));
  expect_monotone_stop_profile(fb, "ped");
  EXPECT_NE(fb.stop_reason.find("ped"), std::string::npos);
  for (const auto& p : fb.candidate.trajectory.pose) EXPECT_LE(p.position.x() + 2.4, 29.75 - 2.0 + 1e-6);
}

TEST(Fallback, FreeRoadComfortableStopWithinTheHorizon) {
  for (double v0 : {3.0, 8.0, 12.0}) {
    testing::RoadSpec spec;
    spec.ego_speed_mps = v0;
    const PlannerOptions o;
    const Fallback fb = build_fallback(compute_scene_cues(three_lane_scene(spec)), o);
    expect_monotone_stop_profile(fb, "free");
    EXPECT_EQ(fb.stop_reason, "free road");
    EXPECT_FALSE(fb.limit_s_m);
    EXPECT_LT(fb.candidate.trajectory.speed_mps.back(), 0.3) << v0;
    const KinematicsReport k = measure_kinematics(fb.candidate.trajectory);
    EXPECT_LE(k.max_decel_mps2, std::max(o.free_stop_min_decel_mps2, v0 / o.free_stop_time_s) * 1.6) << v0;
    EXPECT_LE(k.max_accel_mps2, 1e-12);
  }
}

TEST(Fallback, MovingLeaderIsNotRearEnded) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("slow", AgentClass::kVehicle, 15.0, 0.0, 0.0, 2.0));
  const Fallback fb = build_fallback(compute_scene_cues(s));
  expect_monotone_stop_profile(fb, "moving");
  const auto& tr = fb.candidate.trajectory;
  for (std::size_t i = 0; i < tr.size(); ++i)
    EXPECT_GT(15.0 + 0.2 * static_cast<double>(i) - 2.25 - (tr.pose[i].position.x() + 2.4), 0.25) << i;
}

TEST(FallbackExamples, MonotoneOnEveryExample) {
  for (const char* name : {"multi_lane_leader", "lane_change_traffic", "red_light", "pedestrian_crosswalk",
                           "blocked_lane", "intersection_turn"}) {
    auto r = io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
    ASSERT_TRUE(r.ok()) << name;
    const SceneCues cues = compute_scene_cues(r.value());
    const Fallback fb = build_fallback(cues);
    expect_monotone_stop_profile(fb, name);
    if (fb.limit_s_m) {
      // The front bumper never passes the limit of the stop it aims at.
      for (const auto& p : fb.candidate.trajectory.pose) {
        const double front_s = cues.route_path.project(p.position).s_m + cues.footprint.ref_to_center_m +
                               0.5 * cues.footprint.length_m;
        EXPECT_LE(front_s, *fb.limit_s_m + 1e-6) << name;
      }
    }
  }
}

TEST(FallbackSearch, EveryOptionKeepsTheRouteLaneAndNeverAccelerates) {
  for (const char* name : {"multi_lane_leader", "lane_change_traffic", "red_light", "pedestrian_crosswalk",
                           "blocked_lane", "intersection_turn"}) {
    auto r = io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
    ASSERT_TRUE(r.ok()) << name;
    const auto options = fallback_options(compute_scene_cues(r.value()));
    ASSERT_FALSE(options.empty());
    EXPECT_EQ(options.front().option, FallbackOption::kNearestSafeStop) << name;
    for (std::size_t i = 0; i < options.size(); ++i) {
      expect_monotone_stop_profile(options[i], std::string(name) + "/" + to_string(options[i].option));
      if (i) {
        EXPECT_LT(static_cast<int>(options[i - 1].option), static_cast<int>(options[i].option)) << name;
      }
    }
  }
}

TEST(FallbackSearch, OptionsExistOnlyWhereTheyMakeSense) {
  scene::Scene free_road = three_lane_scene();
  const auto a = fallback_options(compute_scene_cues(free_road));
  // Free road, no leader: nearest safe stop, firm stop, max braking stop.
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[1].option, FallbackOption::kFirmStop);
  EXPECT_EQ(a[2].option, FallbackOption::kMaxBrakingStop);
  // Harder braking stops sooner.
  EXPECT_LT(*a[1].stop_s_m, *a[0].stop_s_m);
  EXPECT_LT(*a[2].stop_s_m, *a[1].stop_s_m);
  scene::Scene with_leader = three_lane_scene();
  with_leader.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 40.0, 0.0, 0.0, 10.0));
  const auto b = fallback_options(compute_scene_cues(with_leader));
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[1].option, FallbackOption::kKeepBehindLeader);
  EXPECT_FALSE(b[1].stop_s_m);
  scene::Scene red = three_lane_scene();
  testing::add_signal_stop_line(red, 60.0, -1);
  const auto c = fallback_options(compute_scene_cues(red));
  ASSERT_GE(c.size(), 2u);
  EXPECT_EQ(c[1].option, FallbackOption::kHoldAtLine);
  EXPECT_EQ(c[1].stop_reason, "stop line s1");
}

/// The fallback block and fallback_safe of the first rejected tuple of `s`.
nlohmann::json first_rejected(const scene::Scene& s, const GeneratorOptions& o = {}) {
  const SceneTuples out = Generator(o).run(s);
  for (const auto& t : out.tuples)
    if (t.fallback_used) return nlohmann::json::parse(t.json);
  return nullptr;
}

TEST(FallbackSearch, KeepsTheFirstOptionThatPassesEveryRule) {
  // 15 m/s with a follower 8 m behind and a leader 40 m ahead at the same speed, a solid line on the left (so
  // "change to the left lane" is rejected): the comfortable stop (4.3 m/s^2) asks more of the follower than
  // 4.05 m/s^2; keeping behind the leader is safe.
  scene::Scene s = three_lane_scene({.marking_left = scene::MarkingType::kSolid, .ego_speed_mps = 15.0});
  for (auto& h : s.ego.history) h.pose.position.x() = 15.0 * static_cast<double>(h.t_us) * 1e-6;
  s.agents.push_back(cv_agent("follower", AgentClass::kVehicle, -2.4 - 8.0 - 2.25, 0.0, 0.0, 15.0));
  s.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 2.4 + 40.0 + 2.25, 0.0, 0.0, 15.0));
  scene::sort_by_id(s);
  GeneratorOptions o;
  o.all_classes = true;  // dense counterfactuals: some are rejected (e.g. "stop": the follower)
  const auto t = first_rejected(s, o);
  ASSERT_FALSE(t.is_null());
  EXPECT_TRUE(t["fallback_safe"].get<bool>()) << t["fallback"].dump();
  EXPECT_EQ(t["fallback"]["option"], "keep_behind_leader") << t["fallback"].dump();
  EXPECT_EQ(t["fallback"]["options_tried"], 2);
  EXPECT_TRUE(t["fallback"]["failing_rules"].empty());
}

TEST(FallbackSearch, NoSafeOptionIsRecordedAndCounted) {
  // The ego starts half off the road: every option leaves the drivable area.
  scene::Scene s = three_lane_scene();
  for (auto& h : s.ego.history) h.pose.position.y() = -4.8;
  const auto t = first_rejected(s);
  ASSERT_FALSE(t.is_null());
  EXPECT_FALSE(t["fallback_safe"].get<bool>());
  EXPECT_EQ(t["fallback"]["option"], "nearest_safe_stop");
  EXPECT_EQ(t["fallback"]["options_tried"], 3);
  const auto& fr = t["fallback"]["failing_rules"];
  EXPECT_NE(std::find(fr.begin(), fr.end(), "map.drivable_area"), fr.end()) << fr.dump();
  GenerateSummary sum;
  sum.add(Generator({}).run(s));
  EXPECT_GT(sum.rejected_tuples, 0);
  EXPECT_EQ(sum.unsafe_fallback_tuples, sum.rejected_tuples);
  EXPECT_EQ(sum.unsafe_fallback_rules.at("map.drivable_area"), sum.unsafe_fallback_tuples);
  EXPECT_EQ(sum.fallback_options_kept.at("nearest_safe_stop"), 1);
  const auto js = nlohmann::json::parse(sum.to_json());
  EXPECT_EQ(js["unsafe_fallback_tuples"], sum.unsafe_fallback_tuples);
}

TEST(FallbackSearch, TheEmergencyStopHoldsALineTheJerkLimitedStopsOverrun) {
  // 4.58 m/s with a red line 3.45 m ahead of the front bumper (the SUMO ego of spider_s4_t000400_veh31, label
  // corpus seed 4 with 8 seeds): the stop-line rule lets the ego use v^2 / (2 * 4.05) = 2.59 m of the margin,
  // so its bumper must stay 0.86 m before the line. Building the braking at 5 m/s^3, every stop overruns it;
  // the emergency stop (6 m/s^2 reached at 20 m/s^3, held to standstill) stops 1.04 m before it.
  const double line_x = 2.4 + 3.45;
  scene::Scene s = three_lane_scene({.ego_speed_mps = 4.58});
  testing::add_signal_stop_line(s, line_x, -1);
  const auto options = fallback_options(compute_scene_cues(s));
  auto front_max = [](const Fallback& fb) {
    double x = -1e9;
    for (const auto& p : fb.candidate.trajectory.pose) x = std::max(x, p.position.x() + 2.4);
    return x;
  };
  const double keepable_gap = 3.45 - 4.58 * 4.58 / (2.0 * 4.05);
  const Fallback* emergency = nullptr;
  for (const auto& fb : options) {
    expect_monotone_stop_profile(fb, to_string(fb.option));
    if (fb.option == FallbackOption::kMaxBrakingStop) {
      emergency = &fb;
      continue;
    }
    EXPECT_GT(front_max(fb), line_x - keepable_gap) << to_string(fb.option);  // jerk-limited: overruns
    EXPECT_EQ(fb.candidate.limits.max_jerk_mps3, PlannerOptions{}.limits.max_jerk_mps3);
  }
  ASSERT_NE(emergency, nullptr);
  EXPECT_EQ(emergency->candidate.limits.max_jerk_mps3, PlannerOptions{}.emergency_jerk_mps3);  // recorded
  EXPECT_LE(front_max(*emergency), line_x - keepable_gap);
  EXPECT_NEAR(line_x - front_max(*emergency), 1.04, 0.05);
  // The search keeps it, and the fallback is safe.
  const auto t = first_rejected(s);
  ASSERT_FALSE(t.is_null());
  EXPECT_EQ(t["fallback"]["option"], "max_braking_stop") << t["fallback"].dump();
  EXPECT_TRUE(t["fallback_safe"].get<bool>()) << t["fallback"].dump();
}

}  // namespace
}  // namespace cf::core
