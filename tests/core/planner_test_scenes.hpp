#pragma once
// Small synthetic scenes for the planner tests (scene cues, activation, candidates, fallback).
//
//   y = +7  ----------- road edge / boundary -----------
//           lane "l"  (left neighbour of "c")      ->
//   y = +1.75 - - - - - - marking_left - - - - - - - -
//           lane "c"  ego at (0, 0), heading +x    ->
//   y = -1.75 - - - - - - marking_right - - - - - - -
//           lane "r"  (right neighbour of "c")     ->
//   y = -5.25 ========= road edge =====================
//
// Straight lanes from x = -50 to x = 250, 3.5 m wide, speed limit 13.9 m/s.

#include <string>

#include "cf/scene/scene.hpp"

namespace cf::core::testing {

inline scene::Lane straight_lane(const std::string& id, double y, double x0 = -50.0, double x1 = 250.0) {
  scene::Lane l;
  l.id = id;
  l.centerline = {Eigen::Vector2d(x0, y), Eigen::Vector2d(x1, y)};
  l.left.polyline = {Eigen::Vector2d(x0, y + 1.75), Eigen::Vector2d(x1, y + 1.75)};
  l.right.polyline = {Eigen::Vector2d(x0, y - 1.75), Eigen::Vector2d(x1, y - 1.75)};
  l.left.marking = scene::MarkingType::kDashed;
  l.right.marking = scene::MarkingType::kDashed;
  l.speed_limit_mps = 13.9;
  return l;
}

struct RoadSpec {
  bool left_lane = true;
  bool left_same_direction = true;
  bool right_lane = true;
  scene::MarkingType marking_left = scene::MarkingType::kDashed;
  scene::MarkingType marking_right = scene::MarkingType::kDashed;
  double ego_speed_mps = 10.0;
};

inline scene::Scene three_lane_scene(const RoadSpec& spec = {}) {
  scene::Scene s;
  s.id = "synthetic";
  scene::Lane c = straight_lane("c", 0.0);
  c.left.marking = spec.marking_left;
  c.right.marking = spec.marking_right;
  if (spec.left_lane) {
    scene::Lane l = straight_lane("l", 3.5);
    if (!spec.left_same_direction) {
      std::swap(l.centerline[0], l.centerline[1]);
      l.left.polyline = {Eigen::Vector2d(250, 1.75), Eigen::Vector2d(-50, 1.75)};
      l.right.polyline = {Eigen::Vector2d(250, 5.25), Eigen::Vector2d(-50, 5.25)};
    }
    l.right_neighbor = scene::Neighbor{"c", spec.left_same_direction};
    if (!spec.left_same_direction) l.left_neighbor = scene::Neighbor{"c", false}, l.right_neighbor.reset();
    c.left_neighbor = scene::Neighbor{"l", spec.left_same_direction};
    s.map.lanes.push_back(l);
  }
  if (spec.right_lane) {
    scene::Lane r = straight_lane("r", -3.5);
    r.left_neighbor = scene::Neighbor{"c", true};
    c.right_neighbor = scene::Neighbor{"r", true};
    s.map.lanes.push_back(r);
  }
  s.map.lanes.push_back(c);
  PolygonWithHoles2 road;
  road.outer.vertices = {Eigen::Vector2d(-50, -5.25), Eigen::Vector2d(250, -5.25), Eigen::Vector2d(250, 5.25),
                         Eigen::Vector2d(-50, 5.25)};
  s.map.drivable.push_back(road);
  s.route.polyline = {Eigen::Vector2d(-50, 0), Eigen::Vector2d(250, 0)};
  s.route.lane_ids = {"c"};
  for (int k = -3; k <= 0; ++k) {
    scene::EgoState st;
    st.t_us = k * 500'000LL;
    st.pose.position = Eigen::Vector2d(spec.ego_speed_mps * 0.5 * k, 0.0);
    st.speed_mps = spec.ego_speed_mps;
    s.ego.history.push_back(st);
  }
  scene::sort_by_id(s);
  return s;
}

/// An agent moving at constant velocity (box-centre trajectory 0..4 s at 0.1 s).
inline scene::Agent cv_agent(const std::string& id, scene::AgentClass cls, double x, double y, double yaw,
                             double speed, double length = 4.5, double width = 1.8) {
  scene::Agent a;
  a.id = id;
  a.cls = cls;
  a.length_m = length;
  a.width_m = width;
  Pose2 p;
  p.position = Eigen::Vector2d(x, y);
  p.yaw_rad = yaw;
  a.trajectory = scene::constant_velocity_prediction(p, speed, 4'000'000, 100'000);
  a.predicted = true;
  return a;
}

/// Adds a red signal (green from `green_at_us`, when >= 0) with a stop line across lane "c" at x.
inline void add_signal_stop_line(scene::Scene& s, double x, std::int64_t green_at_us) {
  scene::Signal sig;
  sig.id = "tl1";
  sig.states.push_back({-1'000'000, scene::SignalState::kRed});
  if (green_at_us >= 0) sig.states.push_back({green_at_us, scene::SignalState::kGreen});
  sig.controlled_lanes = {"c"};
  s.map.signals.push_back(sig);
  scene::StopLine sl;
  sl.id = "s1";
  sl.line = {Eigen::Vector2d(x, -1.75), Eigen::Vector2d(x, 1.75)};
  sl.lane_ids = {"c"};
  sl.control = scene::StopControl::kSignal;
  sl.signal_id = "tl1";
  s.map.stop_lines.push_back(sl);
}

}  // namespace cf::core::testing
