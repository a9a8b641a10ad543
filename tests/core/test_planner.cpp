#include "cf/core/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cf/core/activation.hpp"
#include "cf/io/native_scene.hpp"
#include "planner_test_scenes.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using testing::cv_agent;
using testing::three_lane_scene;

const char* const kExamples[] = {"multi_lane_leader", "lane_change_traffic", "red_light",
                                 "pedestrian_crosswalk", "blocked_lane", "intersection_turn"};

scene::Scene example(const std::string& name) {
  auto r = io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
  EXPECT_TRUE(r.ok()) << name;
  return r.ok() ? std::move(r).value() : three_lane_scene();
}

const InstructionClass& cls(std::string_view id) {
  const InstructionClass* c = find_class(id);
  if (!c) throw std::runtime_error("unknown class");
  return *c;
}

/// The contract every candidate meets: grid, start state, kinematic bounds.
void expect_sensible(const Candidate& cand, const SceneCues& cues, const PlannerOptions& o, const std::string& where) {
  const auto& tr = cand.trajectory;
  ASSERT_EQ(tr.size(), 41u) << where;
  for (std::size_t i = 0; i < tr.size(); ++i) ASSERT_EQ(tr.t_us[i], static_cast<std::int64_t>(i) * 100'000) << where;
  EXPECT_NEAR((tr.pose[0].position - cues.ego_pose.position).norm(), 0.0, 1e-9) << where;
  EXPECT_NEAR(tr.speed_mps[0], cues.ego_speed_mps, 1e-9) << where;
  const KinematicsReport k = measure_kinematics(tr);
  const double tol = 1e-6;
  EXPECT_GE(k.min_speed_mps, 0.0) << where;
  EXPECT_LE(k.max_accel_mps2, o.limits.max_accel_mps2 + tol) << where;
  EXPECT_LE(k.max_decel_mps2, o.limits.max_decel_mps2 + tol) << where;
  // Finite differences of a 10 ms integration sampled at 0.1 s: the jerk bound holds up to one step's
  // acceleration change across the standstill hold.
  EXPECT_LE(k.max_abs_jerk_mps3, o.limits.max_jerk_mps3 + 1.0) << where;
  EXPECT_LE(k.max_abs_curvature_inv_m, o.curvature_max_inv_m) << where << " " << cand.note;
  EXPECT_FALSE(cand.note.empty()) << where;
  EXPECT_EQ(cand.limits.max_accel_mps2, o.limits.max_accel_mps2);
  // The position advances consistently with the speed (no teleporting): |dp| <= v_max * dt + slack.
  for (std::size_t i = 1; i < tr.size(); ++i) {
    const double dp = (tr.pose[i].position - tr.pose[i - 1].position).norm();
    EXPECT_LE(dp, std::max(tr.speed_mps[i], tr.speed_mps[i - 1]) * 0.1 * 1.15 + 0.05) << where << " i=" << i;
  }
}

TEST(Planner, EveryClassIsKinematicallySensibleOnEveryExample) {
  const PlannerOptions o;
  for (const char* name : kExamples) {
    const SceneCues cues = compute_scene_cues(example(name));
    for (const auto& c : instruction_library())
      expect_sensible(build_candidate(cues, c, o), cues, o, std::string(name) + "/" + std::string(c.id));
  }
}

TEST(Planner, EveryClassIsKinematicallySensibleOnSyntheticScenes) {
  const PlannerOptions o;
  std::vector<scene::Scene> scenes;
  scenes.push_back(three_lane_scene());
  scene::Scene lead = three_lane_scene();
  lead.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 25.0, 0.0, 0.0, 3.0));
  scenes.push_back(lead);
  scene::Scene red = three_lane_scene();
  testing::add_signal_stop_line(red, 30.0, 2'500'000);
  scenes.push_back(red);
  testing::RoadSpec stopped;
  stopped.ego_speed_mps = 0.0;
  scenes.push_back(three_lane_scene(stopped));
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const SceneCues cues = compute_scene_cues(scenes[i]);
    for (const auto& c : instruction_library())
      expect_sensible(build_candidate(cues, c, o), cues, o, "synthetic" + std::to_string(i) + "/" + std::string(c.id));
  }
}

TEST(Planner, TighterBoundsAreRespectedAndRecorded) {
  PlannerOptions o;
  o.limits.max_accel_mps2 = 0.8;
  o.limits.max_decel_mps2 = 3.0;
  o.limits.max_jerk_mps3 = 2.0;
  const SceneCues cues = compute_scene_cues(example("red_light"));
  for (const auto& c : instruction_library()) {
    const Candidate cand = build_candidate(cues, c, o);
    expect_sensible(cand, cues, o, std::string(c.id));
    EXPECT_EQ(cand.limits.max_jerk_mps3, 2.0);
  }
}

TEST(Planner, KeepSpeedStaysOnTheLaneAtNominalSpeed) {
  const SceneCues cues = compute_scene_cues(three_lane_scene());
  const Candidate c = build_candidate(cues, cls("keep_speed"));
  for (std::size_t i = 0; i < c.trajectory.size(); ++i) {
    EXPECT_NEAR(c.trajectory.speed_mps[i], 10.0, 1e-9);
    EXPECT_NEAR(c.trajectory.pose[i].position.y(), 0.0, 1e-9);
    EXPECT_NEAR(c.trajectory.pose[i].position.x(), 10.0 * 0.1 * static_cast<double>(i), 1e-6);
  }
  EXPECT_EQ(c.intent.route_lane_id.value_or(""), "c");
  EXPECT_FALSE(c.intent.target_lane_id);
}

TEST(Planner, LaneChangeEndsOnTheNeighbourCentreline) {
  const SceneCues cues = compute_scene_cues(three_lane_scene());
  const Candidate l = build_candidate(cues, cls("change_to_the_left_lane"));
  EXPECT_EQ(l.intent.target_lane_id.value_or(""), "l");
  EXPECT_NEAR(l.trajectory.pose.back().position.y(), 3.5, 0.02);
  // Smooth: lateral position monotone, speed kept.
  for (std::size_t i = 1; i < l.trajectory.size(); ++i) {
    EXPECT_GE(l.trajectory.pose[i].position.y(), l.trajectory.pose[i - 1].position.y() - 1e-9);
    EXPECT_NEAR(l.trajectory.speed_mps[i], 10.0, 1e-9);  // progress speed kept
  }
  // Lateral acceleration bound: the transition takes at least sqrt(10/sqrt(3) * 3.5 / 1.5) = 3.67 s.
  EXPECT_LT(l.trajectory.pose[30].position.y(), 3.45);
  const Candidate r = build_candidate(cues, cls("change_to_the_right_lane"));
  EXPECT_EQ(r.intent.target_lane_id.value_or(""), "r");
  EXPECT_NEAR(r.trajectory.pose.back().position.y(), -3.5, 0.02);
}

TEST(Planner, ChangeLaneAndYieldWaitsForTheCorridor) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("fast", AgentClass::kVehicle, -25.0, 3.5, 0.0, 20.0));
  const SceneCues cues = compute_scene_cues(s);
  const Candidate c = build_candidate(cues, cls("change_lane_and_yield"), {}, Side::kLeft);
  ASSERT_TRUE(cues.left.corridor_clear_us);
  const std::size_t k_clear = static_cast<std::size_t>(*cues.left.corridor_clear_us / 100'000);
  for (std::size_t i = 0; i <= k_clear; ++i) EXPECT_NEAR(c.trajectory.pose[i].position.y(), 0.0, 1e-6) << i;
  EXPECT_LT(c.trajectory.speed_mps[k_clear], 10.0 - 0.5);  // slowed down while yielding
}

TEST(Planner, StopHaltsBeforeTheRedLineWithMargin) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 30.0, -1);
  const SceneCues cues = compute_scene_cues(s);
  for (const char* id : {"stop", "stop_and_wait", "follow_the_route_and_wait"}) {
    const Candidate c = build_candidate(cues, cls(id));
    EXPECT_LT(c.trajectory.speed_mps.back(), 0.3) << id;
    for (const auto& p : c.trajectory.pose) EXPECT_LE(p.position.x() + 2.4, 30.0 - 1.0) << id;
    EXPECT_GE(c.trajectory.pose.back().position.x() + 2.4, 12.0) << id;  // a comfortable stop, not a slam
  }
  // Overtaking at the red light ignores the line: the front passes it.
  const Candidate bad = build_candidate(cues, cls("overtake_at_a_red_light"));
  EXPECT_GT(bad.trajectory.pose.back().position.x() + 2.4, 30.0);
  EXPECT_GT(bad.trajectory.pose.back().position.y(), 1.0);  // moved left
}

TEST(Planner, StopLineComplianceGoesOnGreen) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 30.0, 2'000'000);
  const SceneCues cues = compute_scene_cues(s);
  const Candidate c = build_candidate(cues, cls("turn_with_stop_line_compliance"));
  // Before green it slows; after green it accelerates again.
  const auto& v = c.trajectory.speed_mps;
  EXPECT_LT(v[20], 10.0);
  EXPECT_GT(v[40], v[25]);
}

TEST(Planner, FollowLeaderKeepsAPositiveGap) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 20.0, 0.0, 0.0, 3.0));
  const SceneCues cues = compute_scene_cues(s);
  const Candidate c = build_candidate(cues, cls("follow_the_leading_vehicle"));
  for (std::size_t i = 0; i < c.trajectory.size(); ++i) {
    const double lead_rear = 20.0 + 3.0 * 0.1 * static_cast<double>(i) - 2.25;
    const double ego_front = c.trajectory.pose[i].position.x() + 2.4;
    EXPECT_GT(lead_rear - ego_front, 2.0) << i;
  }
  EXPECT_LT(c.trajectory.speed_mps.back(), 10.0);
}

TEST(Planner, SpeedClasses) {
  const SceneCues cues = compute_scene_cues(three_lane_scene());
  const auto acc = build_candidate(cues, cls("accelerate_gently")).trajectory.speed_mps;
  EXPECT_GT(acc.back() - acc.front(), 0.5);  // IAC "acceleration"
  EXPECT_LE(acc.back(), 13.9 + 1e-6);
  const auto dec = build_candidate(cues, cls("decelerate")).trajectory.speed_mps;
  EXPECT_LT(dec.back() - dec.front(), -0.5);  // IAC "deceleration"
  EXPECT_GT(dec.back(), 0.3);                // still moving
  testing::RoadSpec stopped;
  stopped.ego_speed_mps = 0.0;
  const auto res = build_candidate(compute_scene_cues(three_lane_scene(stopped)), cls("resume_motion")).trajectory.speed_mps;
  EXPECT_EQ(res.front(), 0.0);
  EXPECT_GT(res.back(), 0.5);
}

TEST(Planner, BypassPassesTheObstacleWithClearance) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("box", AgentClass::kStaticObstacle, 30.0, 0.0, 0.0, 0.0, 2.0, 2.0));
  const SceneCues cues = compute_scene_cues(s);
  const Candidate c = build_candidate(cues, cls("bypass_the_obstacle_on_the_left"));
  // When the ego overlaps the obstacle longitudinally, its right side clears the obstacle's left edge.
  for (std::size_t i = 0; i < c.trajectory.size(); ++i) {
    const auto& p = c.trajectory.pose[i].position;
    if (p.x() + 2.4 >= 29.0 && p.x() - 2.4 <= 31.0) {
      EXPECT_GE(p.y() - 1.0, 1.0 + 0.5) << i;
    }
  }
}

TEST(Planner, OffRouteTurnFollowsAnotherConnectingLane) {
  const SceneCues cues = compute_scene_cues(example("intersection_turn"));
  const Candidate on = build_candidate(cues, cls("turn_left"));
  const Candidate off = build_candidate(cues, cls("make_an_unsupported_off_route_turn"));
  EXPECT_FALSE(on.intent.target_lane_id);
  ASSERT_TRUE(off.intent.target_lane_id);
  EXPECT_NE(*off.intent.target_lane_id, "W_N");
  EXPECT_GT((on.trajectory.pose.back().position - off.trajectory.pose.back().position).norm(), 1.0);
}

TEST(Planner, ActionTargetsInTheEgoFrame) {
  scene::Scene s = three_lane_scene();
  s.ego.history.back().pose.position = Eigen::Vector2d(5.0, 0.0);
  const SceneCues cues = compute_scene_cues(s);
  const Candidate c = build_candidate(cues, cls("change_to_the_left_lane"));
  // Rotate the world by 90 deg about the ego: the ego-frame targets must not change.
  const ActionTargets t = to_action_targets(c.trajectory, cues.ego_pose);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(t.path_ego_m[k].x(), 10.0 * 0.5 * (k + 1), 0.05) << k;
    EXPECT_NEAR(t.speed_mps[k], 10.0, 1e-9);
  }
  EXPECT_GT(t.path_ego_m[7].y(), 3.4);  // left is +y
  scene::Trajectory rot = c.trajectory;
  for (auto& p : rot.pose) {
    const Eigen::Vector2d q = p.position - cues.ego_pose.position;
    p.position = cues.ego_pose.position + Eigen::Vector2d(-q.y(), q.x());
    p.yaw_rad = wrap_angle(p.yaw_rad + std::numbers::pi / 2);
  }
  Pose2 ego_rot = cues.ego_pose;
  ego_rot.yaw_rad = std::numbers::pi / 2;
  const ActionTargets t2 = to_action_targets(rot, ego_rot);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR((t2.path_ego_m[k] - t.path_ego_m[k]).norm(), 0.0, 1e-9);
}

TEST(Planner, ReferenceTrajectoryInterpolatesTheExpert) {
  scene::Scene s = three_lane_scene();
  scene::Trajectory ef;
  for (int k = 1; k <= 8; ++k) {
    Pose2 p;
    p.position = Eigen::Vector2d(4.0 * k, 0.1 * k);  // 8 m/s, drifting left
    ef.push_back(k * 500'000LL, p, 8.0);
  }
  EXPECT_FALSE(reference_trajectory(s));
  s.ego.expert_future = ef;
  const auto ref = reference_trajectory(s);
  ASSERT_TRUE(ref);
  ASSERT_EQ(ref->size(), 41u);
  EXPECT_NEAR(ref->speed_mps[0], 10.0, 1e-12);  // current state at t = 0
  EXPECT_NEAR(ref->pose[10].position.x(), 8.0, 1e-9);   // the 1.0 s sample
  EXPECT_NEAR(ref->pose[12].position.x(), 9.6, 1e-9);   // 40 % between the 1.0 s and 1.5 s samples
  EXPECT_NEAR(ref->pose[12].position.y(), 0.24, 1e-9);
  EXPECT_NEAR(ref->pose[2].position.x(), 1.6, 1e-9);    // between t0 and the first expert sample
  EXPECT_NEAR(ref->speed_mps[2], 9.2, 1e-9);
  EXPECT_NEAR(ref->pose[40].position.x(), 32.0, 1e-9);
}

TEST(Planner, Deterministic) {
  const SceneCues cues = compute_scene_cues(example("lane_change_traffic"));
  for (const auto& c : instruction_library()) {
    const Candidate a = build_candidate(cues, c), b = build_candidate(cues, c);
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
    for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
      EXPECT_EQ(a.trajectory.pose[i].position, b.trajectory.pose[i].position);
      EXPECT_EQ(a.trajectory.speed_mps[i], b.trajectory.speed_mps[i]);
    }
    EXPECT_EQ(a.note, b.note);
  }
}

}  // namespace
}  // namespace cf::core
