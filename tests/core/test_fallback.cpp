#include "cf/core/fallback.hpp"

#include <gtest/gtest.h>

#include "cf/io/native_scene.hpp"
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

}  // namespace
}  // namespace cf::core
