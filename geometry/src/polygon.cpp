// Polygon utilities without CGAL (simplicity lives in cgal_polygon.cpp).
#include "cf/geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "internal.hpp"

namespace cf::geometry {

double signed_area(const Polygon2& p) {
  const auto& v = p.vertices;
  const std::size_t n = v.size();
  if (n < 3) return 0.0;
  double a = 0.0;
  // Shoelace relative to the first vertex, for accuracy far from the origin.
  for (std::size_t i = 1; i + 1 < n; ++i) a += detail::cross2(v[i] - v[0], v[i + 1] - v[0]);
  return 0.5 * a;
}

Polygon2 oriented(const Polygon2& p, bool ccw) {
  Polygon2 r = p;
  const double a = signed_area(p);
  if ((ccw && a < 0.0) || (!ccw && a > 0.0)) std::reverse(r.vertices.begin(), r.vertices.end());
  return r;
}

bool contains(const Polygon2& p, const Eigen::Vector2d& q) {
  const auto& v = p.vertices;
  const std::size_t n = v.size();
  if (n == 0) return false;
  bool in = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = v[j];
    const Eigen::Vector2d& b = v[i];
    if (point_segment_distance(q, a, b) == 0.0) return true;  // boundary counts as inside
    if ((a.y() > q.y()) != (b.y() > q.y())) {
      const double x = a.x() + (q.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (q.x() < x) in = !in;
    }
  }
  return in;
}

bool contains(const PolygonWithHoles2& p, const Eigen::Vector2d& q) {
  if (!contains(p.outer, q)) return false;
  for (const auto& h : p.holes) {
    if (!contains(h, q)) continue;
    // On the hole's boundary: still part of the closed region.
    const auto& v = h.vertices;
    for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
      if (point_segment_distance(q, v[j], v[i]) == 0.0) return true;
    return false;
  }
  return true;
}

namespace {
bool box_contains_point(const OrientedBox& b, const Eigen::Vector2d& q) {
  const Eigen::Vector2d r = q - b.center;
  return std::abs(r.dot(b.axis_x())) <= b.half_length_m && std::abs(r.dot(b.axis_y())) <= b.half_width_m;
}
}  // namespace

bool intersects(const OrientedBox& b, const Polygon2& p) {
  const auto& v = p.vertices;
  if (v.empty()) return false;
  if (contains(p, b.center)) return true;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    if (detail::segment_box_distance(v[j], v[i], b) == 0.0) return true;
  return box_contains_point(b, v[0]);
}

double distance(const OrientedBox& b, const Polygon2& p) {
  const auto& v = p.vertices;
  if (v.empty()) return std::numeric_limits<double>::infinity();
  if (intersects(b, p)) return 0.0;
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    m = std::min(m, detail::segment_box_distance(v[j], v[i], b));
  return m;
}

double point_segment_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return (q - a).norm();
  const double t = std::clamp((q - a).dot(d) / len2, 0.0, 1.0);
  return (a + t * d - q).norm();
}

double point_polyline_distance(const Eigen::Vector2d& q, const Polyline2& line) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return (q - line[0]).norm();
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) m = std::min(m, point_segment_distance(q, line[i], line[i + 1]));
  return m;
}

double distance(const OrientedBox& b, const Polyline2& line) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return detail::segment_box_distance(line[0], line[0], b);
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size() && m > 0.0; ++i)
    m = std::min(m, detail::segment_box_distance(line[i], line[i + 1], b));
  return m;
}

}  // namespace cf::geometry
