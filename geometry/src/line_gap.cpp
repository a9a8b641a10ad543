// Front-edge gap to a directed line and its exact minimum between two dense states.
#include "cf/geometry/line_gap.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cf/geometry/error.hpp"
#include "cf/geometry/rollout.hpp"
#include "internal.hpp"

namespace cf::geometry {

EdgeGap front_edge_gap(const OrientedBox& box, const DirectedLine& line) {
  const auto [c, s] = cos_sin(box.yaw_rad);
  const Eigen::Vector2d ax(c, s), ay(-s, c);
  const Eigen::Vector2d front = box.center + box.half_length_m * ax;
  const double mid = (line.point - front).dot(line.normal);
  const double half = box.half_width_m * std::abs(ay.dot(line.normal));
  return EdgeGap{mid - half, mid + half};
}

double min_front_edge_gap(const OrientedBox& a, const OrientedBox& b, double f0, double f1, const DirectedLine& line) {
  if (a.half_length_m != b.half_length_m || a.half_width_m != b.half_width_m)
    throw GeometryError("min_front_edge_gap: boxes of different extents " + detail::fmt_box(a) + " and " +
                        detail::fmt_box(b));
  if (!(f0 >= 0.0 && f0 <= f1 && f1 <= 1.0))
    throw GeometryError("min_front_edge_gap: bad range f0=" + detail::fmt_double(f0) + " f1=" + detail::fmt_double(f1));
  auto gap = [&](double f) { return front_edge_gap(interpolate_box(a, b, f), line).min_m; };
  double best = std::min(gap(f0), gap(f1));
  const double w = wrap_angle(b.yaw_rad - a.yaw_rad);
  if (w == 0.0 || f1 == f0) return best;  // pure translation: the gap is linear in f
  // Corner (hl, s hw) in the box frame: gap(f) = A - B f - R cos(phi(f)), phi(f) = yaw(f) - theta + s beta,
  // theta the normal's angle, R cos(beta) = hl, R sin(beta) = hw. gap'(f) = 0 <=> sin(phi) = B / (R w).
  const double R = detail::half_diagonal(a);
  if (!(R > 0.0)) return best;
  const double B = (b.center - a.center).dot(line.normal);
  const double x = B / (R * w);
  if (!(std::abs(x) <= 1.0)) return best;  // monotone on the range
  const double theta = std::atan2(line.normal.y(), line.normal.x());
  const double beta = std::atan2(a.half_width_m, a.half_length_m);
  const double roots[2] = {std::asin(x), std::numbers::pi - std::asin(x)};
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (const double sgn : {1.0, -1.0}) {
    const double phi0 = a.yaw_rad - theta + sgn * beta;
    const double lo = std::min(phi0 + w * f0, phi0 + w * f1), hi = std::max(phi0 + w * f0, phi0 + w * f1);
    for (const double r : roots) {
      // Every phi = r + 2 pi k inside [lo, hi] (|w| <= pi, so at most one or two per root).
      for (double p = r + kTwoPi * std::ceil((lo - r) / kTwoPi); p <= hi; p += kTwoPi) {
        const double f = std::clamp((p - phi0) / w, f0, f1);
        best = std::min(best, gap(f));
      }
    }
  }
  return best;
}

}  // namespace cf::geometry
