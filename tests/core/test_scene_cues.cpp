#include "cf/core/scene_cues.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cf/io/native_scene.hpp"
#include "planner_test_scenes.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using testing::cv_agent;
using testing::RoadSpec;
using testing::three_lane_scene;

scene::Scene example(const std::string& name) {
  auto r = io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
  if (!r.ok()) {
    std::string msg;
    for (const auto& d : r.diagnostics()) msg += format_diagnostic(d) + "\n";
    ADD_FAILURE() << msg;
    return three_lane_scene();
  }
  return std::move(r).value();
}

TEST(SceneCues, EgoLaneIsTheNearestHeadingConsistentLane) {
  scene::Scene s = three_lane_scene();
  s.ego.history.back().pose.position = Eigen::Vector2d(0.0, 3.2);  // inside lane "l"
  const SceneCues c = compute_scene_cues(s);
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "l");
  EXPECT_NEAR(c.ego_lane->d_m, -0.3, 1e-9);
  EXPECT_NEAR(c.ego_lane->half_width_m, 1.75, 1e-9);
  EXPECT_EQ(c.route_path_source, "lanes");
}

TEST(SceneCues, NoEgoLaneWhenHeadingIsReversed) {
  scene::Scene s = three_lane_scene();
  s.ego.history.back().pose.yaw_rad = std::numbers::pi;
  const SceneCues c = compute_scene_cues(s);
  EXPECT_FALSE(c.ego_lane);
  EXPECT_EQ(c.route_path_source, "route_polyline");
}

TEST(SceneCues, FootprintCentreDecidesTheLane) {
  // Reference point on the c/l boundary side of "c", but the footprint centre 2 m ahead and pointing left.
  scene::Scene s = three_lane_scene();
  s.ego.footprint.ref_to_center_m = 1.5;
  s.ego.history.back().pose.position = Eigen::Vector2d(0.0, 1.5);
  s.ego.history.back().pose.yaw_rad = 0.3;  // centre at y = 1.5 + 1.5 sin(0.3) = 1.94 -> lane "l"
  const SceneCues c = compute_scene_cues(s);
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "l");
}

TEST(SceneCues, AdjacentLanesReachabilityAndMarkings) {
  RoadSpec spec;
  spec.marking_right = scene::MarkingType::kSolid;
  const SceneCues c = compute_scene_cues(three_lane_scene(spec));
  EXPECT_TRUE(c.left.exists);
  EXPECT_EQ(c.left.lane_id, "l");
  EXPECT_TRUE(c.left.marking_crossable);
  EXPECT_TRUE(c.left.reachable);
  EXPECT_NEAR(c.left.offset_m, 3.5, 1e-9);
  EXPECT_TRUE(c.left.corridor_free);
  EXPECT_TRUE(c.right.exists);
  EXPECT_FALSE(c.right.marking_crossable);
  EXPECT_FALSE(c.right.reachable);
  EXPECT_NEAR(c.right.offset_m, -3.5, 1e-9);
}

TEST(SceneCues, SolidDashedIsCrossableOnlyFromTheDashedSide) {
  // The ego lane's left boundary: the ego is on its RIGHT side. solid_dashed = solid on the left of the
  // polyline, dashed on the right (the ego's side) -> crossable; dashed_solid -> forbidden.
  RoadSpec a;
  a.marking_left = scene::MarkingType::kSolidDashed;
  EXPECT_TRUE(compute_scene_cues(three_lane_scene(a)).left.reachable);
  RoadSpec b;
  b.marking_left = scene::MarkingType::kDashedSolid;
  EXPECT_FALSE(compute_scene_cues(three_lane_scene(b)).left.reachable);
}

TEST(SceneCues, OppositeDirectionNeighbourIsNotReachable) {
  RoadSpec spec;
  spec.left_same_direction = false;
  const SceneCues c = compute_scene_cues(three_lane_scene(spec));
  EXPECT_TRUE(c.left.exists);
  EXPECT_FALSE(c.left.same_direction);
  EXPECT_FALSE(c.left.reachable);
  // Its path runs with the ego (reversed centreline): the first point is behind, the last ahead.
  ASSERT_GE(c.left.path.size(), 2u);
  EXPECT_LT(c.left.path.front().x(), c.left.path.back().x());
}

TEST(SceneCues, CorridorOccupiedByAgentBesideTheEgo) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("beside", AgentClass::kVehicle, 3.0, 3.5, 0.0, 10.0));
  const SceneCues c = compute_scene_cues(s);
  EXPECT_FALSE(c.left.corridor_free);
  EXPECT_EQ(c.left.corridor_blocker.value_or(""), "beside");
  EXPECT_TRUE(c.right.corridor_free);
}

TEST(SceneCues, FasterCarBehindClearsTheCorridorLater) {
  // 25 m behind at 20 m/s vs ego 10 m/s: it passes; the corridor clears before the horizon.
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("fast", AgentClass::kVehicle, -25.0, 3.5, 0.0, 20.0));
  const SceneCues c = compute_scene_cues(s);
  EXPECT_FALSE(c.left.corridor_free);
  EXPECT_EQ(c.left.approaching_from_behind.value_or(""), "fast");
  ASSERT_TRUE(c.left.corridor_clear_us);
  EXPECT_GT(*c.left.corridor_clear_us, 0);
  EXPECT_LE(*c.left.corridor_clear_us, 4'000'000);
}

TEST(SceneCues, LeaderGapIsBumperToBumper) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 30.0, 0.2, 0.0, 6.0));
  const SceneCues c = compute_scene_cues(s);
  ASSERT_TRUE(c.leader);
  EXPECT_EQ(c.leader->agent_id, "lead");
  EXPECT_NEAR(c.leader->gap_m, 30.0 - 2.25 - 2.4, 1e-6);  // ego 4.8 m long, ref = centre
  EXPECT_NEAR(c.leader->speed_mps, 6.0, 1e-9);
  EXPECT_FALSE(c.leader->stopped);
  EXPECT_NEAR(c.front_gap_m, c.leader->gap_m, 1e-9);
  ASSERT_EQ(c.leader->s_rear_m_at.size(), 41u);
  EXPECT_NEAR(c.leader->s_rear_m_at.back() - c.leader->s_rear_m_at.front(), 24.0, 1e-6);
  EXPECT_TRUE(c.obstacles.empty());
}

TEST(SceneCues, StaticObstacleAndBypassBands) {
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("box", AgentClass::kStaticObstacle, 25.0, 0.0, 0.0, 0.0, 2.0, 2.0));
  // Something in the right lane next to the obstacle: only the left bypass is free.
  s.agents.push_back(cv_agent("parked_r", AgentClass::kVehicle, 25.0, -3.5, 0.0, 0.0));
  const SceneCues c = compute_scene_cues(s);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0].agent_id, "box");
  EXPECT_NEAR(c.obstacles[0].gap_m, 24.0 - 2.4, 1e-6);
  EXPECT_NEAR(c.obstacles[0].d_left_m, 1.0, 1e-9);
  EXPECT_TRUE(c.obstacles[0].left_bypass_free);
  EXPECT_FALSE(c.obstacles[0].right_bypass_free);
  EXPECT_EQ(c.right.blocked_by.value_or(""), "parked_r");
}

TEST(SceneCues, RedLightStopLineWithGreenLater) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 40.0, 2'000'000);
  const SceneCues c = compute_scene_cues(s);
  ASSERT_TRUE(c.stop_line);
  EXPECT_EQ(c.stop_line->stop_line_id, "s1");
  EXPECT_NEAR(c.stop_line->distance_m, 40.0 - 2.4, 1e-6);
  EXPECT_TRUE(c.stop_line->red_now);
  EXPECT_TRUE(c.stop_line->requires_stop);
  EXPECT_EQ(c.stop_line->green_at_us.value_or(-1), 2'000'000);
  ASSERT_EQ(c.stop_line->states.size(), 41u);
  EXPECT_EQ(c.stop_line->states[19], scene::SignalState::kRed);
  EXPECT_EQ(c.stop_line->states[20], scene::SignalState::kGreen);
  EXPECT_TRUE(c.stop_line_relevant());
}

TEST(SceneCues, PedestrianCrossingThePathIsAConflict) {
  scene::Scene s = three_lane_scene();
  // Walks north across the ego lane at x = 30 from y = -6 at 1.5 m/s (reaches y = 0 at 4 s).
  s.agents.push_back(cv_agent("ped", AgentClass::kPedestrian, 30.0, -6.0, std::numbers::pi / 2, 1.5, 0.5, 0.5));
  const SceneCues c = compute_scene_cues(s);
  ASSERT_EQ(c.conflicts.size(), 1u);
  EXPECT_EQ(c.conflicts[0].kind, ConflictKind::kVruPath);
  EXPECT_EQ(c.conflicts[0].agent_id, "ped");
  EXPECT_NEAR(c.conflicts[0].s_begin_m - 50.0, 29.75, 1e-6);  // path starts at x = -50
  EXPECT_TRUE(c.has_pedestrian_conflict());
  // A pedestrian walking away on the sidewalk is not a conflict.
  scene::Scene s2 = three_lane_scene();
  s2.agents.push_back(cv_agent("ped", AgentClass::kPedestrian, 30.0, -8.0, -std::numbers::pi / 2, 1.5, 0.5, 0.5));
  EXPECT_TRUE(compute_scene_cues(s2).conflicts.empty());
}

TEST(SceneCues, NominalSpeedIsBoundedByTheLimit) {
  RoadSpec spec;
  spec.ego_speed_mps = 16.0;
  const SceneCues c = compute_scene_cues(three_lane_scene(spec));
  ASSERT_TRUE(c.speed_limit_mps);
  EXPECT_NEAR(c.nominal_speed_mps, 13.9, 1e-12);
  RoadSpec slow;
  slow.ego_speed_mps = 5.0;
  EXPECT_NEAR(compute_scene_cues(three_lane_scene(slow)).nominal_speed_mps, 5.0, 1e-12);
}

TEST(SceneCuesExamples, MultiLaneLeader) {
  const SceneCues c = compute_scene_cues(example("multi_lane_leader"));
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "lane_c");
  ASSERT_TRUE(c.leader);
  EXPECT_EQ(c.leader->agent_id, "car_lead");
  EXPECT_TRUE(c.left.reachable);
  EXPECT_TRUE(c.right.reachable);
}

TEST(SceneCuesExamples, RedLight) {
  const SceneCues c = compute_scene_cues(example("red_light"));
  ASSERT_TRUE(c.stop_line);
  EXPECT_TRUE(c.stop_line->red_now);
  EXPECT_GT(c.stop_line->distance_m, 0.0);
}

TEST(SceneCuesExamples, PedestrianCrosswalk) {
  const SceneCues c = compute_scene_cues(example("pedestrian_crosswalk"));
  EXPECT_TRUE(c.has_pedestrian_conflict());
  EXPECT_TRUE(c.left.exists);
  EXPECT_FALSE(c.left.same_direction);
}

TEST(SceneCuesExamples, BlockedLane) {
  const SceneCues c = compute_scene_cues(example("blocked_lane"));
  ASSERT_FALSE(c.obstacles.empty());
  EXPECT_EQ(c.obstacles[0].agent_id, "car_parked");
  EXPECT_TRUE(c.obstacles[0].left_bypass_free);
}

TEST(SceneCuesExamples, IntersectionTurn) {
  const SceneCues c = compute_scene_cues(example("intersection_turn"));
  ASSERT_FALSE(c.turns.empty());
  EXPECT_EQ(c.turns[0].direction, "left");
  EXPECT_EQ(c.turns[0].lane_id.value_or(""), "W_N");
  ASSERT_EQ(c.junction_options.size(), 3u);
  int on_route = 0;
  for (const auto& jo : c.junction_options) on_route += jo.on_route ? 1 : 0;
  EXPECT_EQ(on_route, 1);
}

}  // namespace
}  // namespace cf::core
