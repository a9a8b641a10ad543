#pragma once
// The bench_rules scene (50 agents, a 500-vertex drivable polygon, 20 lanes, a signalised stop line and a
// crosswalk) and its two candidates, shared by bench_rules and the Python package's bench_python_batch.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "cf/scene/scene.hpp"

namespace cf::bench {

using cf::scene::Scene;

constexpr int kLanes = 20;
constexpr double kLaneWidth = 3.5;
constexpr double kLength = 400.0;

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

inline Scene make_scene() {
  Scene s;
  s.id = "bench_rules";
  s.ego.footprint = {4.8, 2.0, 1.0};
  for (int i = 0; i < 4; ++i) {
    cf::scene::EgoState e;
    e.t_us = (i - 3) * 500'000;
    e.pose.position = {10.0 * (i - 3) * 0.5, 5 * kLaneWidth + 0.5 * kLaneWidth};
    e.speed_mps = 10.0;
    s.ego.history.push_back(e);
  }
  // 20 parallel lanes, alternating markings; the outermost boundaries are road edges.
  for (int l = 0; l < kLanes; ++l) {
    cf::scene::Lane lane;
    char id[16];
    std::snprintf(id, sizeof id, "lane%02d", l);
    lane.id = id;
    const double y = (l + 0.5) * kLaneWidth;
    const bool forward = l < kLanes / 2;
    const double x0 = forward ? -50.0 : kLength, x1 = forward ? kLength : -50.0;
    const double side = forward ? 1.0 : -1.0;
    for (int k = 0; k <= 20; ++k) {
      const double x = x0 + (x1 - x0) * k / 20.0;
      lane.centerline.emplace_back(x, y);
      lane.left.polyline.emplace_back(x, y + side * 0.5 * kLaneWidth);
      lane.right.polyline.emplace_back(x, y - side * 0.5 * kLaneWidth);
    }
    lane.left.marking = (l == kLanes - 1 || l == kLanes / 2 - 1) ? cf::scene::MarkingType::kDoubleSolid
                                                                  : cf::scene::MarkingType::kDashed;
    lane.right.marking = (l == 0 || l == kLanes - 1) ? cf::scene::MarkingType::kRoadEdge : cf::scene::MarkingType::kDashed;
    s.map.lanes.push_back(lane);
  }
  // 500-vertex drivable polygon: the road rectangle with 125 vertices per side and a slight wiggle.
  cf::PolygonWithHoles2 area;
  const double ymax = kLanes * kLaneWidth;
  auto wig = [](int k) { return 0.05 * ((k % 2) ? 1.0 : -1.0); };
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(-50.0 + (kLength + 50.0) * k / 125.0, wig(k) - 0.1);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(kLength + wig(k) + 0.1, ymax * k / 125.0);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(kLength - (kLength + 50.0) * k / 125.0, ymax + wig(k) + 0.1);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(-50.0 + wig(k) - 0.1, ymax - ymax * k / 125.0);
  s.map.drivable.push_back(area);
  // A signalised stop line across the forward lanes, a crosswalk behind it.
  cf::scene::StopLine sl;
  sl.id = "sl1";
  sl.line = {{120.0, 0.0}, {120.0, ymax / 2}};
  sl.lane_ids = {"lane05"};
  sl.signal_id = "tl1";
  s.map.stop_lines.push_back(sl);
  cf::scene::Signal sig;
  sig.id = "tl1";
  sig.states = {{-1'000'000, cf::scene::SignalState::kGreen}};
  sig.controlled_lanes = {"lane05"};
  s.map.signals.push_back(sig);
  s.map.crosswalks.push_back({"cw1", cf::Polygon2{{{125.0, 0.0}, {129.0, 0.0}, {129.0, ymax}, {125.0, ymax}}}});
  // 50 agents: 44 vehicles in the lanes, 4 pedestrians, 2 cones.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 50; ++i) {
    cf::scene::Agent a;
    char id[16];
    std::snprintf(id, sizeof id, "a%02d", i);
    a.id = id;
    double x, y, yaw, v;
    if (i < 44) {
      const int l = static_cast<int>(uniform(rng, 0, kLanes));
      y = (l + 0.5) * kLaneWidth;
      x = uniform(rng, -40.0, 300.0);
      if (l == 5 && x > -20 && x < 60) x += 80;  // keep the ego lane ahead clear for the candidate
      yaw = l < kLanes / 2 ? 0.0 : M_PI;
      v = uniform(rng, 0.0, 14.0);
    } else if (i < 48) {
      a.cls = cf::scene::AgentClass::kPedestrian;
      a.length_m = a.width_m = 0.6;
      x = uniform(rng, 124.0, 130.0);
      y = uniform(rng, ymax * 0.6, ymax);
      yaw = -M_PI / 2;
      v = 1.3;
    } else {
      a.cls = cf::scene::AgentClass::kStaticObstacle;
      a.length_m = a.width_m = 0.5;
      x = uniform(rng, 150.0, 250.0);
      y = uniform(rng, 0.5, ymax - 0.5);
      yaw = 0.0;
      v = 0.0;
    }
    cf::Pose2 p;
    p.position = {x, y};
    p.yaw_rad = yaw;
    a.trajectory = cf::scene::constant_velocity_prediction(p, v, 4'000'000, 100'000);
    a.predicted = true;
    s.agents.push_back(a);
  }
  cf::scene::sort_by_id(s);
  return s;
}

// Lane change from lane05 into lane06 over 4 s at 10 m/s, sampled at 0.5 s (or, with change = false, keeping
// lane05, whose 40 m ahead are clear: an executable candidate).
inline cf::scene::Trajectory make_candidate(bool change = true) {
  cf::scene::Trajectory t;
  const double y0 = 5.5 * kLaneWidth;
  for (int k = 0; k <= 8; ++k) {
    const double ts = 0.5 * k;
    const double f = std::min(1.0, ts / 3.0);
    const double y = y0 + (change ? kLaneWidth * (3 * f * f - 2 * f * f * f) : 0.0);
    const double dy = change && ts < 3.0 ? kLaneWidth * (6 * f - 6 * f * f) / 3.0 : 0.0;
    cf::Pose2 p;
    p.position = {10.0 * ts, y};
    p.yaw_rad = std::atan2(dy, 10.0);
    t.push_back(static_cast<std::int64_t>(k) * 500'000, p, 10.0);
  }
  return t;
}

}  // namespace cf::bench
