#pragma once
// Gap of a footprint's front edge to a directed line (stop lines), at one pose and exactly in continuous
// time between two dense states.

#include "cf/geometry/box.hpp"

namespace cf::geometry {

/// The line through `point` perpendicular to `normal` (unit), crossed in the direction of `normal`: a point q
/// lies (point - q).normal before the line (negative once across).
struct DirectedLine {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
};

/// Gaps of the box's front edge (the edge at +half_length along the heading, both front corners included)
/// to the line: `min_m` of its point nearest to (or farthest across) the line, `max_m` of the point farthest
/// back. The gap is linear along the edge, so these are the gaps of the two front corners.
struct EdgeGap {
  double min_m = 0.0;
  double max_m = 0.0;
};
EdgeGap front_edge_gap(const OrientedBox& box, const DirectedLine& line);

/// The exact minimum over f in [f0, f1] (0 <= f0 <= f1 <= 1) of front_edge_gap(interpolate_box(a, b, f)).min_m:
/// each front corner's gap is A - B f - R cos(phi0 + w f) (centre linear, yaw linear), so the minimum is at
/// an end of the range or at a closed-form critical point, and those are evaluated. Precondition: equal
/// extents (a rollout's boxes; throws GeometryError otherwise).
double min_front_edge_gap(const OrientedBox& a, const OrientedBox& b, double f0, double f1, const DirectedLine& line);

}  // namespace cf::geometry
