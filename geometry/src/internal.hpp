#pragma once
// Private helpers of cf_geometry shared by several translation units (no CGAL, no FCL here).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

#include "cf/geometry/box.hpp"

namespace cf::geometry::detail {

inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// "(x, y)" with max_digits10, for GeometryError messages that paste into a test.
inline std::string fmt_point(const Eigen::Vector2d& p) {
  std::ostringstream os;
  os << std::setprecision(std::numeric_limits<double>::max_digits10) << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}
inline std::string fmt_double(double v) {
  std::ostringstream os;
  os << std::setprecision(std::numeric_limits<double>::max_digits10) << v;
  return os.str();
}
inline std::string fmt_box(const OrientedBox& b) {
  return "OrientedBox{center=" + fmt_point(b.center) + ", yaw_rad=" + fmt_double(b.yaw_rad) +
         ", half_length_m=" + fmt_double(b.half_length_m) + ", half_width_m=" + fmt_double(b.half_width_m) + "}";
}

/// Axis-aligned bounding box.
struct Aabb {
  Eigen::Vector2d lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Eigen::Vector2d hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void add(const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Aabb& o) {
    lo = lo.cwiseMin(o.lo);
    hi = hi.cwiseMax(o.hi);
  }
  void add_disk(const Eigen::Vector2d& c, double r) {
    lo = lo.cwiseMin(c - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(c + Eigen::Vector2d(r, r));
  }
  bool empty() const { return lo.x() > hi.x(); }
  bool overlaps(const Aabb& o) const {
    return lo.x() <= o.hi.x() && o.lo.x() <= hi.x() && lo.y() <= o.hi.y() && o.lo.y() <= hi.y();
  }
  /// Lower bound of the distance between any point of this box and any point of `o` (0 if they overlap).
  double distance(const Aabb& o) const { return std::sqrt(distance2(o)); }
  /// Squared distance from p to this box (0 inside), never above the squared distance to any point of it.
  double distance2_to(const Eigen::Vector2d& p) const {
    const double dx = std::max(0.0, std::max(lo.x() - p.x(), p.x() - hi.x()));
    const double dy = std::max(0.0, std::max(lo.y() - p.y(), p.y() - hi.y()));
    return dx * dx + dy * dy;
  }
  double distance2(const Aabb& o) const {
    const double dx = std::max(0.0, std::max(o.lo.x() - hi.x(), lo.x() - o.hi.x()));
    const double dy = std::max(0.0, std::max(o.lo.y() - hi.y(), lo.y() - o.hi.y()));
    return dx * dx + dy * dy;
  }
};

/// An oriented box with its axes evaluated once (cos / sin of the yaw), for loops that test one box against
/// many others. Every function taking a BoxFrame computes exactly (bit for bit) what its OrientedBox
/// counterpart computes: the axes are the same values OrientedBox::axis_x() / axis_y() return.
struct BoxFrame {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d ax = Eigen::Vector2d::UnitX();
  Eigen::Vector2d ay = Eigen::Vector2d::UnitY();
  double hl = 0.0, hw = 0.0;
  BoxFrame() = default;
  explicit BoxFrame(const OrientedBox& b) : center(b.center), hl(b.half_length_m), hw(b.half_width_m) {
    const auto [c, s] = cos_sin(b.yaw_rad);  // as axis_x() = (c, s), axis_y() = (-s, c)
    ax = Eigen::Vector2d(c, s);
    ay = Eigen::Vector2d(-s, c);
  }
  /// Same as OrientedBox::corners().
  std::array<Eigen::Vector2d, 4> corners() const {
    const Eigen::Vector2d ex = ax * hl;
    const Eigen::Vector2d ey = ay * hw;
    return {center + ex + ey, center - ex + ey, center - ex - ey, center + ex - ey};
  }
};

/// overlaps(a, b) / distance(a, b) of box.hpp on precomputed frames (identical results).
bool overlaps(const BoxFrame& a, const BoxFrame& b);
/// Overlap or a separation of at most tol_m along every separating axis (touching up to rounding).
bool overlaps_within(const BoxFrame& a, const BoxFrame& b, double tol_m);
double distance(const BoxFrame& a, const BoxFrame& b);
/// Rounding margin of distance_below's gap test: far above the rounding of the gap (coordinates of 1e6 m: 1e-10 m).
inline constexpr double kGapSlack_m = 1e-6;
/// distance(a, b) (the same double) when that may be below `limit_m`; otherwise some value >= limit_m: a
/// separating-axis gap that exceeds limit_m by kGapSlack_m, so the distance does too (the corner scans skipped).
double distance_below(const BoxFrame& a, const BoxFrame& b, double limit_m);
/// segment_box_distance on a precomputed frame (identical result).
double segment_box_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const BoxFrame& box);

inline double half_diagonal(const OrientedBox& b) {
  return std::sqrt(b.half_length_m * b.half_length_m + b.half_width_m * b.half_width_m);
}

/// Distance from a point given in a box's local frame to the axis-aligned rectangle [-hl,hl]x[-hw,hw].
inline double local_point_rect_distance(double px, double py, double hl, double hw) {
  const double dx = std::max(std::abs(px) - hl, 0.0);
  const double dy = std::max(std::abs(py) - hw, 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

/// Distance between segment [a,b] and the closed axis-aligned rectangle [-hl,hl]x[-hw,hw] (both local).
double local_segment_rect_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hl, double hw);
/// Its square (no square root; for pruning loops).
double local_segment_rect_distance2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hl, double hw);

/// Squared distance between the local bounding box of segment [a,b] and the rectangle: a cheap lower bound.
inline double local_segment_bbox_rect_distance2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hl,
                                                double hw) {
  const double dx = std::max(0.0, std::max(std::min(a.x(), b.x()) - hl, -hl - std::max(a.x(), b.x())));
  const double dy = std::max(0.0, std::max(std::min(a.y(), b.y()) - hw, -hw - std::max(a.y(), b.y())));
  return dx * dx + dy * dy;
}

/// Distance from a (world) segment to a box: 0 when they touch or cross.
double segment_box_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const OrientedBox& box);

/// Linear interpolation of two boxes (centre linearly, yaw along the shortest arc, extents from `a`).
OrientedBox lerp_box(const OrientedBox& a, const OrientedBox& b, double f);

/// A convex polygon of at most 8 vertices (CCW) inflated by a disk of radius `radius_m`: the conservative
/// region swept by a box moving linearly (centre and yaw) between two poses.
struct SweptHull {
  std::array<Eigen::Vector2d, 8> v;
  int n = 0;
  double radius_m = 0.0;
};

/// Convex hull (CCW, Andrew's monotone chain, collinear points dropped) of 8 points; returns the vertex
/// count (1..8).
int convex_hull8(std::array<Eigen::Vector2d, 8> pts, std::array<Eigen::Vector2d, 8>& hull);

/// Swept region of a box linearly interpolated from `a` to `b` (shortest-arc yaw): hull of both boxes,
/// inflated by the sagitta of the corner arcs so that every intermediate box is contained.
SweptHull swept_hull(const OrientedBox& a, const OrientedBox& b);

/// Conservative intersection test: false only when a separating axis (an edge normal of either hull) proves
/// the inflated hulls disjoint.
bool may_intersect(const SweptHull& p, const SweptHull& q);
/// Same against a segment [a,b] (its normal is also tried).
bool may_intersect(const SweptHull& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

/// True when the closed segments [p1,p2] and [q1,q2] share a point.
bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2);

}  // namespace cf::geometry::detail
