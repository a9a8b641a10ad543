#pragma once
// Polygon utilities on cf::Polygon2 / cf::PolygonWithHoles2 (outer CCW, holes CW).

#include <optional>
#include <string>

#include "cf/base/pose.hpp"
#include "cf/geometry/box.hpp"

namespace cf::geometry {

/// Signed area (m^2): positive for counter-clockwise rings.
double signed_area(const Polygon2& p);
/// True when the ring has >= 3 vertices, no repeated consecutive vertices and no self-intersection (CGAL).
bool is_simple(const Polygon2& p);
/// Why a ring is not simple ("fewer than 3 vertices", "self-intersecting at (x, y)", ...), or nullopt.
std::optional<std::string> simplicity_problem(const Polygon2& p);
/// Returns the ring with the requested orientation (idempotent).
Polygon2 oriented(const Polygon2& p, bool ccw);
/// Point-in-polygon (boundary counts as inside).
bool contains(const Polygon2& p, const Eigen::Vector2d& q);
bool contains(const PolygonWithHoles2& p, const Eigen::Vector2d& q);
/// True when the box and the polygon (closed regions) share a point.
bool intersects(const OrientedBox& b, const Polygon2& p);
/// Distance from the box to the closed polygon region (0 when they intersect).
double distance(const OrientedBox& b, const Polygon2& p);

/// Distance from a point to a segment / polyline.
double point_segment_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
double point_polyline_distance(const Eigen::Vector2d& q, const Polyline2& line);
/// Distance from the box to a polyline (0 when they touch or cross).
double distance(const OrientedBox& b, const Polyline2& line);

}  // namespace cf::geometry
