#pragma once
// Field-by-field scene comparison for the cf_io tests (exact: the native format round-trips bit for bit).

#include <gtest/gtest.h>

#include <string>

#include "cf/scene/scene.hpp"

namespace cf::io::testing {

inline ::testing::AssertionResult same_pose(const Pose2& a, const Pose2& b) {
  if (a.position == b.position && a.yaw_rad == b.yaw_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "(" << a.position.x() << ", " << a.position.y() << ", " << a.yaw_rad
                                       << ") vs (" << b.position.x() << ", " << b.position.y() << ", " << b.yaw_rad
                                       << ")";
}

inline void expect_same_trajectory(const cf::scene::Trajectory& a, const cf::scene::Trajectory& b,
                                   const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.t_us, b.t_us);
  EXPECT_EQ(a.speed_mps, b.speed_mps);
  EXPECT_EQ(a.valid, b.valid);
  ASSERT_EQ(a.pose.size(), b.pose.size());
  for (std::size_t k = 0; k < a.pose.size(); ++k) EXPECT_TRUE(same_pose(a.pose[k], b.pose[k])) << "sample " << k;
}

inline void expect_same_points(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                               const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << what << " point " << k;
}

/// Expects every field of two scenes to be equal.
inline void expect_same_scene(const cf::scene::Scene& a, const cf::scene::Scene& b) {
  namespace sc = cf::scene;
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.t0_us, b.t0_us);
  EXPECT_EQ(a.meta, b.meta);
  EXPECT_EQ(a.ego.id, b.ego.id);
  EXPECT_EQ(a.ego.footprint.length_m, b.ego.footprint.length_m);
  EXPECT_EQ(a.ego.footprint.width_m, b.ego.footprint.width_m);
  EXPECT_EQ(a.ego.footprint.ref_to_center_m, b.ego.footprint.ref_to_center_m);
  ASSERT_EQ(a.ego.history.size(), b.ego.history.size());
  for (std::size_t k = 0; k < a.ego.history.size(); ++k) {
    const auto &x = a.ego.history[k], &y = b.ego.history[k];
    EXPECT_EQ(x.t_us, y.t_us);
    EXPECT_TRUE(same_pose(x.pose, y.pose));
    EXPECT_EQ(x.speed_mps, y.speed_mps);
    EXPECT_EQ(x.accel_mps2, y.accel_mps2);
    EXPECT_EQ(x.yaw_rate_radps, y.yaw_rate_radps);
  }
  ASSERT_EQ(a.ego.expert_future.has_value(), b.ego.expert_future.has_value());
  if (a.ego.expert_future) expect_same_trajectory(*a.ego.expert_future, *b.ego.expert_future, "expert_future");
  expect_same_points(a.route.polyline, b.route.polyline, "route");
  EXPECT_EQ(a.route.lane_ids, b.route.lane_ids);
  ASSERT_EQ(a.route.commands.size(), b.route.commands.size());
  for (std::size_t k = 0; k < a.route.commands.size(); ++k) {
    EXPECT_EQ(a.route.commands[k].s_m, b.route.commands[k].s_m);
    EXPECT_EQ(a.route.commands[k].command, b.route.commands[k].command);
  }
  EXPECT_EQ(a.map.name, b.map.name);
  ASSERT_EQ(a.map.lanes.size(), b.map.lanes.size());
  for (std::size_t k = 0; k < a.map.lanes.size(); ++k) {
    const auto &x = a.map.lanes[k], &y = b.map.lanes[k];
    SCOPED_TRACE("lane " + x.id);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.type, y.type);
    expect_same_points(x.centerline, y.centerline, "centerline");
    expect_same_points(x.left.polyline, y.left.polyline, "left");
    expect_same_points(x.right.polyline, y.right.polyline, "right");
    EXPECT_EQ(x.left.marking, y.left.marking);
    EXPECT_EQ(x.right.marking, y.right.marking);
    EXPECT_EQ(x.bidirectional, y.bidirectional);
    EXPECT_EQ(x.speed_limit_mps, y.speed_limit_mps);
    EXPECT_EQ(x.successors, y.successors);
    EXPECT_EQ(x.predecessors, y.predecessors);
    ASSERT_EQ(x.left_neighbor.has_value(), y.left_neighbor.has_value());
    if (x.left_neighbor) {
      EXPECT_EQ(x.left_neighbor->lane_id, y.left_neighbor->lane_id);
      EXPECT_EQ(x.left_neighbor->same_direction, y.left_neighbor->same_direction);
    }
    ASSERT_EQ(x.right_neighbor.has_value(), y.right_neighbor.has_value());
    if (x.right_neighbor) {
      EXPECT_EQ(x.right_neighbor->lane_id, y.right_neighbor->lane_id);
      EXPECT_EQ(x.right_neighbor->same_direction, y.right_neighbor->same_direction);
    }
    EXPECT_EQ(x.junction_id, y.junction_id);
    EXPECT_EQ(x.turn, y.turn);
  }
  ASSERT_EQ(a.map.drivable.size(), b.map.drivable.size());
  for (std::size_t k = 0; k < a.map.drivable.size(); ++k) {
    expect_same_points(a.map.drivable[k].outer.vertices, b.map.drivable[k].outer.vertices, "drivable outer");
    ASSERT_EQ(a.map.drivable[k].holes.size(), b.map.drivable[k].holes.size());
    for (std::size_t h = 0; h < a.map.drivable[k].holes.size(); ++h)
      expect_same_points(a.map.drivable[k].holes[h].vertices, b.map.drivable[k].holes[h].vertices, "hole");
  }
  ASSERT_EQ(a.map.zones.size(), b.map.zones.size());
  for (std::size_t k = 0; k < a.map.zones.size(); ++k) {
    EXPECT_EQ(a.map.zones[k].id, b.map.zones[k].id);
    EXPECT_EQ(a.map.zones[k].kind, b.map.zones[k].kind);
    expect_same_points(a.map.zones[k].polygon.vertices, b.map.zones[k].polygon.vertices, "zone");
  }
  ASSERT_EQ(a.map.crosswalks.size(), b.map.crosswalks.size());
  for (std::size_t k = 0; k < a.map.crosswalks.size(); ++k) {
    EXPECT_EQ(a.map.crosswalks[k].id, b.map.crosswalks[k].id);
    expect_same_points(a.map.crosswalks[k].polygon.vertices, b.map.crosswalks[k].polygon.vertices, "crosswalk");
  }
  ASSERT_EQ(a.map.stop_lines.size(), b.map.stop_lines.size());
  for (std::size_t k = 0; k < a.map.stop_lines.size(); ++k) {
    const auto &x = a.map.stop_lines[k], &y = b.map.stop_lines[k];
    EXPECT_EQ(x.id, y.id);
    expect_same_points(x.line, y.line, "stop line");
    EXPECT_EQ(x.lane_ids, y.lane_ids);
    EXPECT_EQ(x.control, y.control);
    EXPECT_EQ(x.signal_id, y.signal_id);
  }
  ASSERT_EQ(a.map.signals.size(), b.map.signals.size());
  for (std::size_t k = 0; k < a.map.signals.size(); ++k) {
    const auto &x = a.map.signals[k], &y = b.map.signals[k];
    EXPECT_EQ(x.id, y.id);
    ASSERT_EQ(x.states.size(), y.states.size());
    for (std::size_t p = 0; p < x.states.size(); ++p) {
      EXPECT_EQ(x.states[p].t_us, y.states[p].t_us);
      EXPECT_EQ(x.states[p].state, y.states[p].state);
    }
    EXPECT_EQ(x.controlled_lanes, y.controlled_lanes);
    ASSERT_EQ(x.position.has_value(), y.position.has_value());
    if (x.position) {
      EXPECT_TRUE(same_pose(*x.position, *y.position));
    }
  }
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t k = 0; k < a.agents.size(); ++k) {
    const auto &x = a.agents[k], &y = b.agents[k];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.cls, y.cls);
    EXPECT_EQ(x.length_m, y.length_m);
    EXPECT_EQ(x.width_m, y.width_m);
    EXPECT_EQ(x.predicted, y.predicted);
    expect_same_trajectory(x.trajectory, y.trajectory, "agent " + x.id);
  }
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t k = 0; k < a.sensors.size(); ++k) {
    EXPECT_EQ(a.sensors[k].channel, b.sensors[k].channel);
    EXPECT_EQ(a.sensors[k].t_us, b.sensors[k].t_us);
    EXPECT_EQ(a.sensors[k].path, b.sensors[k].path);
  }
}

}  // namespace cf::io::testing
