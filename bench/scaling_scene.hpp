#pragma once
// The scene family of bench_scaling (issue 17): a straight multi-lane road whose size grows along one axis at a
// time, the others fixed.
//
//   y ^   row r-1   | p0 | p1 | ... | p9 |      rows of 4 m lanes, 10 pieces of 20 m per row (x = -50 .. 150),
//     |   ...       |    |    |     |    |      chained by successor / predecessor, neighbours left / right;
//     |   row 0     |    | ego ->   |    |      L lanes fill ceil(L / 10) rows (the last one may be partial)
//     +--------------------------------------> x
//
// The drivable area is one polygon around the rows: the 200 m x 4 r m strip, its boundary sampled with V
// evenly spaced vertices (the "finely sampled map edge"), or with `circle` a disk of radius 100 m with
// V vertices. A agents (90 % vehicles in random lanes moving along them, 10 % pedestrians crossing) are placed by
// a seeded engine (own uniform mapping, the same scenes everywhere). The ego drives at 10 m/s in the middle row.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "cf/scene/scene.hpp"

namespace cf::bench {

struct ScalingSize {
  int vertices = 500;  ///< of the drivable boundary
  int lanes = 100;
  int agents = 20;
  bool circle = false;  ///< drivable area: a 100 m disk instead of the strip
};

namespace scaling_detail {
constexpr double kPieceLength_m = 20.0;
constexpr double kLaneWidth_m = 4.0;
constexpr int kPiecesPerRow = 10;
constexpr double kX0_m = -50.0;

inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

inline std::string lane_id(int row, int piece) {
  char id[32];
  std::snprintf(id, sizeof id, "r%04d_p%02d", row, piece);
  return id;
}

/// `n` vertices evenly spaced (by arc length) along the rectangle [x0, x1] x [y0, y1], counter-clockwise.
inline Polygon2 sampled_rectangle(int n, double x0, double y0, double x1, double y1) {
  const double w = x1 - x0, h = y1 - y0, per = 2.0 * (w + h);
  Polygon2 p;
  for (int k = 0; k < n; ++k) {
    const double s = per * k / n;
    if (s < w) p.vertices.emplace_back(x0 + s, y0);
    else if (s < w + h) p.vertices.emplace_back(x1, y0 + (s - w));
    else if (s < 2 * w + h) p.vertices.emplace_back(x1 - (s - w - h), y1);
    else p.vertices.emplace_back(x0, y1 - (s - 2 * w - h));
  }
  return p;
}

inline Polygon2 sampled_circle(int n, double cx, double cy, double r) {
  Polygon2 p;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    p.vertices.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return p;
}
}  // namespace scaling_detail

inline cf::scene::Scene make_scaling_scene(const ScalingSize& z) {
  using namespace scaling_detail;
  cf::scene::Scene s;
  char id[64];
  std::snprintf(id, sizeof id, "scaling_v%d_l%d_a%d%s", z.vertices, z.lanes, z.agents, z.circle ? "_circle" : "");
  s.id = id;
  const int rows = std::max(1, (z.lanes + kPiecesPerRow - 1) / kPiecesPerRow);
  const int ego_row = rows / 2;
  auto row_y = [](int row) { return kLaneWidth_m * row; };
  auto pieces_in = [&](int row) { return std::min(kPiecesPerRow, z.lanes - row * kPiecesPerRow); };
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < pieces_in(r); ++k) {
      cf::scene::Lane lane;
      lane.id = lane_id(r, k);
      const double y = row_y(r);
      for (int q = 0; q <= 10; ++q) {
        const double x = kX0_m + kPieceLength_m * (k + q / 10.0);
        lane.centerline.emplace_back(x, y);
        lane.left.polyline.emplace_back(x, y + 0.5 * kLaneWidth_m);
        lane.right.polyline.emplace_back(x, y - 0.5 * kLaneWidth_m);
      }
      const bool top = r + 1 >= rows || k >= pieces_in(r + 1);
      lane.left.marking = top ? cf::scene::MarkingType::kRoadEdge : cf::scene::MarkingType::kDashed;
      lane.right.marking = r == 0 ? cf::scene::MarkingType::kRoadEdge : cf::scene::MarkingType::kDashed;
      lane.speed_limit_mps = 16.7;
      if (k + 1 < pieces_in(r)) lane.successors.push_back(lane_id(r, k + 1));
      if (k > 0) lane.predecessors.push_back(lane_id(r, k - 1));
      if (!top) lane.left_neighbor = cf::scene::Neighbor{lane_id(r + 1, k), true};
      if (r > 0) lane.right_neighbor = cf::scene::Neighbor{lane_id(r - 1, k), true};
      s.map.lanes.push_back(std::move(lane));
    }
  cf::PolygonWithHoles2 area;
  const double y_lo = -0.5 * kLaneWidth_m, y_hi = row_y(rows - 1) + 0.5 * kLaneWidth_m;
  area.outer = z.circle ? sampled_circle(z.vertices, 50.0, row_y(ego_row), 100.0)
                        : sampled_rectangle(z.vertices, kX0_m, y_lo, kX0_m + kPiecesPerRow * kPieceLength_m, y_hi);
  s.map.drivable.push_back(std::move(area));

  const double ey = row_y(ego_row);
  s.ego.footprint = {4.8, 2.0, 0.0};
  for (int i = 0; i < 4; ++i) {
    cf::scene::EgoState e;
    e.t_us = (i - 3) * 500'000;
    e.pose.position = {5.0 * (i - 3), ey};
    e.speed_mps = 10.0;
    s.ego.history.push_back(e);
  }
  cf::scene::Trajectory future;
  for (int k = 1; k <= 8; ++k) {
    cf::Pose2 p;
    p.position = {5.0 * k, ey};
    future.push_back(static_cast<std::int64_t>(k) * 500'000, p, 10.0);
  }
  s.ego.expert_future = future;
  s.route.polyline = {{0.0, ey}, {kX0_m + kPiecesPerRow * kPieceLength_m, ey}};
  for (int k = 2; k < pieces_in(ego_row); ++k) s.route.lane_ids.push_back(lane_id(ego_row, k));
  s.route.commands.push_back({0.0, "follow"});

  std::mt19937_64 rng(17);
  for (int i = 0; i < z.agents; ++i) {
    cf::scene::Agent a;
    std::snprintf(id, sizeof id, "a%05d", i);
    a.id = id;
    const int row = std::min(rows - 1, static_cast<int>(uniform01(rng) * rows));
    double x = kX0_m + uniform01(rng) * kPiecesPerRow * kPieceLength_m;
    double y = row_y(row), yaw = 0.0, v = 14.0 * uniform01(rng);
    if (i % 10 == 9) {  // a pedestrian crossing the road
      a.cls = cf::scene::AgentClass::kPedestrian;
      a.length_m = a.width_m = 0.6;
      y += (uniform01(rng) - 0.5) * kLaneWidth_m;
      yaw = std::numbers::pi / 2;
      v = 1.3;
    }
    if (row == ego_row && std::abs(x) < 8.0) x += 30.0;  // not on the ego at t0
    cf::Pose2 p;
    p.position = {x, y};
    p.yaw_rad = yaw;
    a.trajectory = cf::scene::constant_velocity_prediction(p, v, 4'000'000, 100'000);
    a.predicted = true;
    s.agents.push_back(std::move(a));
  }
  cf::scene::sort_by_id(s);
  return s;
}

}  // namespace cf::bench
