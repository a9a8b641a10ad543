#pragma once
// Geometric vocabulary used at every module boundary.
// Frame: right-handed metric, x forward/east, y left/north, yaw counter-clockwise in radians.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

namespace cf {

/// A planar pose: position in metres and heading in radians, counter-clockwise from +x.
struct Pose2 {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
};

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  // fmod(y, 2 pi) is exact and returns y itself for 0 < y < 2 pi: skip the costly call then (same value).
  const double y = a_rad + kPi;
  if (y > 0.0 && y < 2.0 * kPi) return y - kPi;
  double r = std::fmod(y, 2.0 * kPi);
  if (r <= 0.0) r += 2.0 * kPi;
  return r - kPi;
}

/// A simple polygon. Outer boundaries are counter-clockwise, holes clockwise (CGAL's convention).
/// The ring is implicitly closed: the last vertex is NOT a repeat of the first.
struct Polygon2 {
  std::vector<Eigen::Vector2d> vertices;
};

/// A polygon with holes (e.g. a drivable area with a traffic island).
struct PolygonWithHoles2 {
  Polygon2 outer;
  std::vector<Polygon2> holes;
};

/// An open polyline (lane centreline, marking, stop line).
using Polyline2 = std::vector<Eigen::Vector2d>;

}  // namespace cf
