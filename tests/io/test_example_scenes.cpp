// The hand-built example scenes (examples/scenes/) are valid, round-trip, have consistent geometry and show
// the situation each is named after.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "cf/io/native_scene.hpp"
#include "scene_compare.hpp"

namespace sc = cf::scene;

namespace {

std::string example(const std::string& id) { return std::string(CF_REPO_DIR) + "/examples/scenes/" + id + ".json"; }

const std::vector<std::string> kExamples{"multi_lane_leader",    "lane_change_traffic", "red_light",
                                         "pedestrian_crosswalk", "blocked_lane",        "intersection_turn"};

sc::Scene load(const std::string& id) {
  auto r = cf::io::read_scene_file(example(id));
  if (!r) {
    ADD_FAILURE() << cf::format_diagnostic(r.diagnostics().front());
    return {};
  }
  return std::move(r).value();
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double u = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + u * ab)).norm();
}

double distance_to_polyline(const Eigen::Vector2d& p, const cf::Polyline2& line) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < line.size(); ++k) d = std::min(d, distance_to_segment(p, line[k - 1], line[k]));
  return d;
}

// Inside or on the boundary (within 1 mm) of a ring.
bool covers(const cf::Polygon2& poly, const Eigen::Vector2d& p) {
  const auto& v = poly.vertices;
  bool inside = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if (distance_to_segment(p, v[j], v[i]) < 1e-3) return true;
    if ((v[i].y() > p.y()) != (v[j].y() > p.y()) &&
        p.x() < (v[j].x() - v[i].x()) * (p.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x())
      inside = !inside;
  }
  return inside;
}

bool drivable_covers(const sc::Map& m, const Eigen::Vector2d& p) {
  for (const auto& d : m.drivable)
    if (covers(d.outer, p)) return true;
  return false;
}

const sc::Agent& agent(const sc::Scene& s, const std::string& id) {
  const sc::Agent* a = s.find_agent(id);
  if (!a) throw std::runtime_error("no agent " + id);
  return *a;
}

// Lane whose centreline is within half a lane width of p, travelling along `yaw_rad` (within 0.3 rad).
const sc::Lane* lane_at(const sc::Map& m, const Eigen::Vector2d& p, double yaw_rad) {
  for (const auto& l : m.lanes) {
    if (l.type != sc::LaneType::kDriving || distance_to_polyline(p, l.centerline) > 1.75) continue;
    for (std::size_t k = 1; k < l.centerline.size(); ++k) {
      const Eigen::Vector2d d = l.centerline[k] - l.centerline[k - 1];
      if (distance_to_segment(p, l.centerline[k - 1], l.centerline[k]) <= 1.75 &&
          std::abs(cf::wrap_angle(std::atan2(d.y(), d.x()) - yaw_rad)) < 0.3)
        return &l;
    }
  }
  return nullptr;
}

}  // namespace

class ExampleScene : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleScene, IsValidAndRoundTrips) {
  const sc::Scene s = load(GetParam());
  EXPECT_EQ(s.id, GetParam());
  const auto again = cf::io::read_scene_json(cf::io::write_scene_json(s), "written.json");
  ASSERT_TRUE(again.ok());
  cf::io::testing::expect_same_scene(s, *again);
}

TEST_P(ExampleScene, HasTheExpectedSampling) {
  const sc::Scene s = load(GetParam());
  ASSERT_EQ(s.ego.history.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(s.ego.history[k].t_us, -1'500'000 + 500'000 * static_cast<int>(k));
  ASSERT_TRUE(s.ego.expert_future.has_value());
  EXPECT_EQ(s.ego.expert_future->t_us.front(), 500'000);
  EXPECT_EQ(s.ego.expert_future->t_us.back(), 4'000'000);
  for (const auto& a : s.agents) {
    SCOPED_TRACE(a.id);
    EXPECT_LE(a.trajectory.t_us.front(), 0);
    EXPECT_GE(a.trajectory.t_us.back(), 4'000'000);
    for (std::size_t k = 1; k < a.trajectory.size(); ++k)
      EXPECT_LE(a.trajectory.t_us[k] - a.trajectory.t_us[k - 1], 500'000);
  }
}

TEST_P(ExampleScene, LanesAreThreeAndAHalfMetresWideAndDrivable) {
  const sc::Scene s = load(GetParam());
  ASSERT_FALSE(s.map.drivable.empty());
  for (const auto& l : s.map.lanes) {
    if (l.type != sc::LaneType::kDriving) continue;
    SCOPED_TRACE(l.id);
    // Boundaries 1.75 m either side (arcs are sampled: allow the chord sagitta, < 2 cm).
    for (const auto* b : {&l.left.polyline, &l.right.polyline})
      for (const auto& p : *b) EXPECT_NEAR(distance_to_polyline(p, l.centerline), 1.75, 0.02);
    for (const auto& p : l.centerline) {
      EXPECT_NEAR(distance_to_polyline(p, l.left.polyline), 1.75, 0.02);
      EXPECT_NEAR(distance_to_polyline(p, l.right.polyline), 1.75, 0.02);
    }
    // The left boundary is on the left of the travel direction.
    const Eigen::Vector2d d = l.centerline[1] - l.centerline[0];
    const Eigen::Vector2d to_left = l.left.polyline[0] - l.centerline[0];
    EXPECT_GT(d.x() * to_left.y() - d.y() * to_left.x(), 0.0);
    // Centreline (vertices and segment midpoints) and boundaries inside the drivable area.
    for (std::size_t k = 0; k < l.centerline.size(); ++k) {
      EXPECT_TRUE(drivable_covers(s.map, l.centerline[k])) << "centreline vertex " << k;
      if (k > 0) {
        EXPECT_TRUE(drivable_covers(s.map, 0.5 * (l.centerline[k] + l.centerline[k - 1])));
      }
    }
    for (const auto* b : {&l.left.polyline, &l.right.polyline})
      for (const auto& p : *b) EXPECT_TRUE(drivable_covers(s.map, p));
  }
  const auto& ego = s.ego.current().pose;
  EXPECT_NE(lane_at(s.map, ego.position, ego.yaw_rad), nullptr) << "the ego is in a driving lane";
  EXPECT_TRUE(drivable_covers(s.map, s.ego.expert_future->pose.back().position));
}

INSTANTIATE_TEST_SUITE_P(All, ExampleScene, ::testing::ValuesIn(kExamples),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(ExampleScenes, EveryJsonInTheDirectoryIsListed) {
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CF_REPO_DIR) + "/examples/scenes"))
    if (e.path().extension() == ".json") found.push_back(e.path().stem().string());
  std::sort(found.begin(), found.end());
  std::vector<std::string> listed = kExamples;
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(found, listed);
}

TEST(ExampleScenes, MultiLaneLeaderHasASlowerLeaderAndAFreeRightLane) {
  const sc::Scene s = load("multi_lane_leader");
  const auto& ego = s.ego.current();
  const sc::Agent& lead = agent(s, "car_lead");
  const Eigen::Vector2d lead0 = sc::interpolate_pose(lead.trajectory, 0).position;
  EXPECT_NEAR((lead0 - ego.pose.position).x(), 25.0, 1e-9);
  EXPECT_EQ(lane_at(s.map, lead0, 0.0), lane_at(s.map, ego.pose.position, 0.0));
  EXPECT_LT(sc::interpolate_speed(lead.trajectory, 0), ego.speed_mps);
  EXPECT_EQ(s.map.lanes.size(), 3u);
  const sc::Lane* right = s.map.find_lane("lane_r");
  ASSERT_NE(right, nullptr);
  for (const auto& a : s.agents)
    for (std::size_t k = 0; k < a.trajectory.size(); ++k)
      EXPECT_GT(distance_to_polyline(a.trajectory.pose[k].position, right->centerline), 1.75) << a.id;
  EXPECT_EQ(s.map.find_lane("lane_c")->left.marking, sc::MarkingType::kDashed);
  EXPECT_EQ(s.map.find_lane("lane_c")->right.marking, sc::MarkingType::kDashed);
  EXPECT_EQ(right->right.marking, sc::MarkingType::kRoadEdge);
}

TEST(ExampleScenes, LaneChangeTrafficHasAFastCarBehindOnTheLeft) {
  const sc::Scene s = load("lane_change_traffic");
  const auto& ego = s.ego.current();
  const sc::Agent& fast = agent(s, "car_fast");
  const Eigen::Vector2d rel = sc::interpolate_pose(fast.trajectory, 0).position - ego.pose.position;
  EXPECT_NEAR(rel.x(), -25.0, 1e-9);
  EXPECT_NEAR(rel.y(), 3.5, 1e-9);
  EXPECT_NEAR(sc::interpolate_speed(fast.trajectory, 0) - ego.speed_mps, 8.0, 1e-9);
  EXPECT_EQ(lane_at(s.map, ego.pose.position, 0.0)->id, "lane_r");
}

TEST(ExampleScenes, RedLineIsRedForTheWholeHorizonWithAJunctionBeyond) {
  const sc::Scene s = load("red_light");
  const auto& ego = s.ego.current();
  ASSERT_EQ(s.map.stop_lines.size(), 3u);
  const sc::StopLine& line = s.map.stop_lines[0];
  EXPECT_EQ(line.id, "sl_main");
  EXPECT_NEAR(line.line[0].x() - ego.pose.position.x(), 20.0, 1e-9);
  EXPECT_EQ(ego.speed_mps, 8.0);
  const sc::Signal* tl = s.map.find_signal(*line.signal_id);
  ASSERT_NE(tl, nullptr);
  for (std::int64_t t = -1'500'000; t <= 4'000'000; t += 100'000) EXPECT_EQ(tl->state_at(t), sc::SignalState::kRed);
  ASSERT_EQ(s.map.zones.size(), 1u);
  EXPECT_TRUE(covers(s.map.zones[0].polygon, Eigen::Vector2d(line.line[0].x() + 3.0, 0.0)));
  EXPECT_FALSE(covers(s.map.zones[0].polygon, Eigen::Vector2d(line.line[0].x() - 1.0, 0.0)));
  EXPECT_NE(s.map.find_lane("in_l"), nullptr);
  // The expert stops before the line.
  EXPECT_LT(s.ego.expert_future->pose.back().position.x() + s.ego.footprint.length_m / 2, line.line[0].x());
  EXPECT_EQ(s.ego.expert_future->speed_mps.back(), 0.0);
}

TEST(ExampleScenes, PedestrianIsOnTheCrosswalkInTheEgoLane) {
  const sc::Scene s = load("pedestrian_crosswalk");
  const auto& ego = s.ego.current();
  ASSERT_EQ(s.map.crosswalks.size(), 1u);
  const auto& cw = s.map.crosswalks[0].polygon;
  double x_min = 1e9;
  for (const auto& v : cw.vertices) x_min = std::min(x_min, v.x());
  EXPECT_NEAR(x_min - ego.pose.position.x(), 15.0, 1e-9);
  const sc::Agent& ped = agent(s, "ped1");
  EXPECT_EQ(ped.cls, sc::AgentClass::kPedestrian);
  const Eigen::Vector2d p0 = sc::interpolate_pose(ped.trajectory, 0).position;
  EXPECT_TRUE(covers(cw, p0));
  EXPECT_EQ(lane_at(s.map, p0, 0.0), lane_at(s.map, ego.pose.position, 0.0));
  EXPECT_NEAR(sc::interpolate_speed(ped.trajectory, 0), 1.4, 1e-9);
  EXPECT_NEAR(sc::interpolate_pose(ped.trajectory, 0).yaw_rad, std::numbers::pi / 2, 1e-6);
}

TEST(ExampleScenes, BlockedLaneHasAParkedCarAndAFreeLeftLane) {
  const sc::Scene s = load("blocked_lane");
  const auto& ego = s.ego.current();
  const sc::Agent& parked = agent(s, "car_parked");
  EXPECT_TRUE(parked.predicted);
  for (double v : parked.trajectory.speed_mps) EXPECT_EQ(v, 0.0);
  const double gap = parked.trajectory.pose[0].position.x() - parked.length_m / 2 -
                     (ego.pose.position.x() + s.ego.footprint.length_m / 2);
  EXPECT_NEAR(gap, 12.0, 0.5);
  EXPECT_EQ(lane_at(s.map, parked.trajectory.pose[0].position, 0.0)->id, "lane_r");
  const sc::Lane* left = s.map.find_lane("lane_l");
  EXPECT_EQ(left->right.marking, sc::MarkingType::kDashed);
  EXPECT_EQ(s.map.find_lane("lane_r")->left.marking, sc::MarkingType::kDashed);
  for (const auto& a : s.agents) EXPECT_GT(distance_to_polyline(a.trajectory.pose[0].position, left->centerline), 1.75);
  // The expert passes in the left lane.
  EXPECT_NEAR(s.ego.expert_future->pose.back().position.y(), 3.5, 1e-3);
}

TEST(ExampleScenes, IntersectionTurnGoesLeftOnGreenThroughAConnectingLane) {
  const sc::Scene s = load("intersection_turn");
  ASSERT_EQ(s.route.lane_ids.size(), 3u);
  const sc::Lane* conn = s.map.find_lane(s.route.lane_ids[1]);
  ASSERT_NE(conn, nullptr);
  EXPECT_EQ(conn->junction_id, "J");
  EXPECT_EQ(conn->turn, "left");
  ASSERT_EQ(s.route.commands.size(), 1u);
  EXPECT_EQ(s.route.commands[0].command, "left");
  const sc::Lane* in = s.map.find_lane(s.route.lane_ids[0]);
  bool green = false;
  for (const auto& sig : s.map.signals)
    for (const auto& id : sig.controlled_lanes)
      if (id == in->id) green = sig.state_at(0) == sc::SignalState::kGreen;
  EXPECT_TRUE(green);
  // 4 arms x (in, out, 3 connectors).
  EXPECT_EQ(s.map.lanes.size(), 20u);
  const sc::Agent& oncoming = agent(s, "car_oncoming");
  for (std::size_t k = 0; k < oncoming.trajectory.size(); ++k)
    EXPECT_GT(oncoming.trajectory.pose[k].position.x(), 10.5 + 5.0) << "stays out of the junction box";
  // The expert future ends heading north-east, partway through the turn.
  const double yaw = s.ego.expert_future->pose.back().yaw_rad;
  EXPECT_GT(yaw, 0.0);
  EXPECT_LT(yaw, std::numbers::pi / 2);
}
