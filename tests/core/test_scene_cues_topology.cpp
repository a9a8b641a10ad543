// Own-lane cues follow lane topology (successors, predecessors, neighbours), not a single lane id: a leader
// or obstacle on the successor of the ego lane is in the ego lane, measured with that lane's own width; a
// neighbour is found across a lane seam; a join on a successor of the ego lane is a join ahead.
#include <gtest/gtest.h>

#include "cf/core/scene_cues.hpp"
#include "planner_test_scenes.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using testing::cv_agent;

/// A straight lane along +x at lateral position y, half width hw, from x0 to x1, dashed boundaries.
scene::Lane lane(const std::string& id, double y, double hw, double x0, double x1) {
  scene::Lane l;
  l.id = id;
  l.centerline = {Eigen::Vector2d(x0, y), Eigen::Vector2d(x1, y)};
  l.left.polyline = {Eigen::Vector2d(x0, y + hw), Eigen::Vector2d(x1, y + hw)};
  l.right.polyline = {Eigen::Vector2d(x0, y - hw), Eigen::Vector2d(x1, y - hw)};
  l.left.marking = scene::MarkingType::kDashed;
  l.right.marking = scene::MarkingType::kDashed;
  l.speed_limit_mps = 13.9;
  return l;
}

void link(scene::Lane& from, scene::Lane& to) {
  from.successors.push_back(to.id);
  to.predecessors.push_back(from.id);
}

/// The ego (reference point = footprint centre, 4.8 m x 2.0 m) at the origin heading +x at 10 m/s, on a
/// route along y = 0; `lanes` make up the map (the caller links them).
scene::Scene scene_with(std::vector<scene::Lane> lanes, std::vector<std::string> route_lanes) {
  scene::Scene s;
  s.id = "topology";
  s.map.lanes = std::move(lanes);
  s.route.polyline = {Eigen::Vector2d(-50, 0), Eigen::Vector2d(250, 0)};
  s.route.lane_ids = std::move(route_lanes);
  for (int k = -3; k <= 0; ++k) {
    scene::EgoState st;
    st.t_us = k * 500'000LL;
    st.pose.position = Eigen::Vector2d(5.0 * k, 0.0);
    st.speed_mps = 10.0;
    s.ego.history.push_back(st);
  }
  scene::sort_by_id(s);
  return s;
}

/// Ego lane "c1" (x -50..30) continued by "c2" (x 30..250, half width `hw2`), with "r2" beside c2 on the
/// right (same half width, touching it).
scene::Scene successor_scene(double hw2) {
  scene::Lane c1 = lane("c1", 0.0, 1.75, -50, 30), c2 = lane("c2", 0.0, hw2, 30, 250);
  scene::Lane r2 = lane("r2", -2.0 * hw2, hw2, 30, 250);
  link(c1, c2);
  c2.right_neighbor = scene::Neighbor{"r2", true};
  r2.left_neighbor = scene::Neighbor{"c2", true};
  return scene_with({c1, c2, r2}, {"c1", "c2"});
}

TEST(SceneCuesTopology, LeaderAndObstacleOnTheSuccessorLaneAreInTheEgoLane) {
  scene::Scene s = successor_scene(1.75);
  s.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 60.0, 0.3, 0.0, 8.0));
  s.agents.push_back(cv_agent("box", AgentClass::kStaticObstacle, 40.0, 0.0, 0.0, 0.0, 2.0, 2.0));
  const SceneCues c = compute_scene_cues(s);
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "c1");
  ASSERT_EQ(c.path_lanes.size(), 2u);
  ASSERT_TRUE(c.leader);
  EXPECT_EQ(c.leader->agent_id, "lead");
  EXPECT_NEAR(c.leader->gap_m, 60.0 - 2.25 - 2.4, 1e-9);  // rear edge 57.75, ego front bumper 2.4
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0].agent_id, "box");
  EXPECT_NEAR(c.obstacles[0].gap_m, 39.0 - 2.4, 1e-9);
}

TEST(SceneCuesTopology, OwnLaneBandIsTheWidthOfTheSuccessorLane) {
  // A narrower successor (2.8 m): a car in the lane beside it (its left edge 0.3 m outside c2) is not in
  // the ego lane, though it would overlap a band of the ego lane's own width (1.75 m half width).
  scene::Scene narrow = successor_scene(1.4);
  narrow.agents.push_back(cv_agent("beside", AgentClass::kVehicle, 60.0, -2.6, 0.0, 8.0));
  EXPECT_FALSE(compute_scene_cues(narrow).leader);
  // A wider successor (6 m): a cyclist riding on its left side is in the ego lane (it would be outside a
  // band of the ego lane's width).
  scene::Scene wide = successor_scene(3.0);
  wide.agents.push_back(cv_agent("bike", AgentClass::kCyclist, 60.0, 2.4, 0.0, 4.0, 1.8, 0.8));
  const SceneCues c = compute_scene_cues(wide);
  ASSERT_TRUE(c.leader);
  EXPECT_EQ(c.leader->agent_id, "bike");
  // The same cyclist beside the ego lane itself (no successor involved) stays outside the band.
  scene::Scene near = successor_scene(3.0);
  near.agents.push_back(cv_agent("bike", AgentClass::kCyclist, 20.0, 2.4, 0.0, 0.0, 1.8, 0.8));
  EXPECT_FALSE(compute_scene_cues(near).leader);
}

TEST(SceneCuesTopology, NeighbourOfTheSuccessorIsFoundAcrossTheSeam) {
  // c1 ends 2 m ahead of the ego centre (the front bumper, 2.4 m ahead, is already on c2); only c2 records
  // a left neighbour.
  scene::Lane c1 = lane("c1", 0.0, 1.75, -50, 2), c2 = lane("c2", 0.0, 1.75, 2, 250), l2 = lane("l2", 3.5, 1.75, 2, 250);
  link(c1, c2);
  c2.left_neighbor = scene::Neighbor{"l2", true};
  l2.right_neighbor = scene::Neighbor{"c2", true};
  c1.left.marking = scene::MarkingType::kSolid;  // c1's own boundary does not matter: c2's is crossed
  const SceneCues c = compute_scene_cues(scene_with({c1, c2, l2}, {"c1", "c2"}));
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "c1");
  EXPECT_TRUE(c.left.exists);
  EXPECT_EQ(c.left.lane_id, "l2");
  EXPECT_TRUE(c.left.reachable);
  EXPECT_NEAR(c.left.offset_m, 3.5, 1e-9);
  EXPECT_FALSE(c.right.exists);

  // With the ego 5 m further back (front bumper before the seam) c1 is all the ego is on: no left lane.
  scene::Scene back = scene_with({c1, c2, l2}, {"c1", "c2"});
  for (auto& st : back.ego.history) st.pose.position.x() -= 5.0;
  EXPECT_FALSE(compute_scene_cues(back).left.exists);
}

TEST(SceneCuesTopology, NeighbourOfThePredecessorIsFoundWhileTheRearIsOnIt) {
  // The ego centre is 2 m into c2 (so c2 is the ego lane), its rear bumper still on c1; only c1 records a
  // right neighbour, r1, which continues into r2 beside the ego.
  scene::Lane c1 = lane("c1", 0.0, 1.75, -50, -2), c2 = lane("c2", 0.0, 1.75, -2, 250);
  scene::Lane r1 = lane("r1", -3.5, 1.75, -50, -2), r2 = lane("r2", -3.5, 1.75, -2, 250);
  link(c1, c2);
  link(r1, r2);
  c1.right_neighbor = scene::Neighbor{"r1", true};
  const SceneCues c = compute_scene_cues(scene_with({c1, c2, r1, r2}, {"c1", "c2"}));
  ASSERT_TRUE(c.ego_lane);
  EXPECT_EQ(c.ego_lane->lane_id, "c2");
  EXPECT_TRUE(c.right.exists);
  EXPECT_EQ(c.right.lane_id, "r2");  // the lane of r1's chain beside the ego
  EXPECT_NEAR(c.right.offset_m, -3.5, 1e-9);
}

TEST(SceneCuesTopology, NeighbourThatEndedBehindTheEgoIsFollowedToItsSuccessor) {
  // The ego lane c runs through; its recorded left neighbour l1 ended 10 m behind the ego, continued by l2.
  scene::Lane c = lane("c", 0.0, 1.75, -50, 250), l1 = lane("l1", 3.5, 1.75, -50, -10), l2 = lane("l2", 3.5, 1.75, -10, 250);
  link(l1, l2);
  c.left_neighbor = scene::Neighbor{"l1", true};
  scene::Scene s = scene_with({c, l1, l2}, {"c"});
  s.agents.push_back(cv_agent("parked", AgentClass::kVehicle, 30.0, 3.5, 0.0, 0.0));
  const SceneCues cues = compute_scene_cues(s);
  EXPECT_EQ(cues.left.lane_id, "l2");
  EXPECT_NEAR(cues.left.offset_m, 3.5, 1e-9);
  EXPECT_EQ(cues.left.blocked_by.value_or(""), "parked");
  ASSERT_GE(cues.left.path.size(), 2u);
  EXPECT_NEAR(cues.left.path.front().x(), -10.0, 1e-9);  // the path starts on l2, not behind on l1
}

TEST(SceneCuesTopology, JoinOnTheSuccessorLaneIsALaneEndAhead) {
  // c1 -> c2 -> m and r2 -> m: c2 and its right neighbour join 60 m ahead of the ego.
  scene::Lane c1 = lane("c1", 0.0, 1.75, -50, 30), c2 = lane("c2", 0.0, 1.75, 30, 60), m = lane("m", 0.0, 1.75, 60, 250);
  scene::Lane r2 = lane("r2", -3.5, 1.75, 30, 60);
  link(c1, c2);
  link(c2, m);
  link(r2, m);
  c2.right_neighbor = scene::Neighbor{"r2", true};
  const SceneCues c = compute_scene_cues(scene_with({c1, c2, m, r2}, {"c1", "c2", "m"}));
  ASSERT_TRUE(c.lane_end_distance_m);
  EXPECT_NEAR(*c.lane_end_distance_m, 60.0, 1e-9);
  // Beyond the lookahead (80 m) a join on a later lane is not a cue.
  scene::Lane c2f = lane("c2", 0.0, 1.75, 30, 90), mf = lane("m", 0.0, 1.75, 90, 250), r2f = lane("r2", -3.5, 1.75, 30, 90);
  scene::Lane c1f = lane("c1", 0.0, 1.75, -50, 30);
  link(c1f, c2f);
  link(c2f, mf);
  link(r2f, mf);
  c2f.right_neighbor = scene::Neighbor{"r2", true};
  EXPECT_FALSE(compute_scene_cues(scene_with({c1f, c2f, mf, r2f}, {"c1", "c2", "m"})).lane_end_distance_m);
}

}  // namespace
}  // namespace cf::core
