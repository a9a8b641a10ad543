// Time to collision against a moving object's own track (NAVSIM's form of the TTC metric): the ego is
// projected at constant velocity, the other object is where its track puts it. See obstacles.hpp.

#include <cmath>
#include <limits>

#include "cf/geometry/error.hpp"
#include "cf/geometry/obstacles.hpp"
#include "cf/geometry/rollout.hpp"
#include "cf/geometry/tolerance.hpp"
#include "internal.hpp"

namespace cf::geometry {

OrientedBox box_on_track(const BoxTrack& track, std::int64_t t_us, std::int64_t substep_us) {
  if (track.boxes.empty() || track.velocity_mps.size() != track.boxes.size() || substep_us <= 0)
    throw GeometryError("box_on_track: a track needs as many velocities as boxes (at least one) and substep_us > 0");
  if (t_us <= 0) return track.boxes.front();
  const std::size_t last = track.boxes.size() - 1;
  const std::int64_t k = t_us / substep_us, rem = t_us % substep_us;
  if (static_cast<std::uint64_t>(k) >= last) {  // at or beyond the last state: constant velocity from it
    OrientedBox b = track.boxes[last];
    const std::int64_t beyond_us = t_us - static_cast<std::int64_t>(last) * substep_us;
    if (beyond_us > 0) b.center += track.velocity_mps[last] * (static_cast<double>(beyond_us) * 1e-6);
    return b;
  }
  const auto i = static_cast<std::size_t>(k);
  if (rem == 0) return track.boxes[i];
  return interpolate_box(track.boxes[i], track.boxes[i + 1],
                         static_cast<double>(rem) / static_cast<double>(substep_us));
}

std::optional<double> time_to_collision_along(const OrientedBox& ego, const Eigen::Vector2d& ego_velocity_mps,
                                              const BoxTrack& other, std::int64_t t_us, std::int64_t substep_us,
                                              double horizon_s, double step_s, double below_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s) || !std::isfinite(horizon_s))
    throw GeometryError("time_to_collision_along: step_s must be > 0 and finite, got step_s=" +
                        detail::fmt_double(step_s) + " horizon_s=" + detail::fmt_double(horizon_s));
  constexpr double tol = tolerance::kOnBoundary_m;
  const auto kmax = static_cast<long long>(std::floor(horizon_s / step_s + 1e-9));
  const auto step_us = static_cast<std::int64_t>(std::llround(step_s * 1e6));
  detail::BoxFrame e(ego);
  // Circumradii as sqrt(hl^2 + hw^2): within an ulp of hypot (which costs several times as much per step), far
  // inside the disc test's 1e-5 m margin, so no pair is decided differently.
  const double re = std::sqrt(ego.half_length_m * ego.half_length_m + ego.half_width_m * ego.half_width_m);
  for (long long j = 0; j <= kmax; ++j) {
    const double t = static_cast<double>(j) * step_s;
    if (!(t < below_s)) break;
    const OrientedBox b = box_on_track(other, t_us + j * step_us, substep_us);
    e.center = ego.center + ego_velocity_mps * t;
    // Bounding discs first: boxes whose centres are farther apart than the sum of their circumradii (with a
    // margin far above rounding) are separated by more than the tolerance.
    const double reach = re + std::sqrt(b.half_length_m * b.half_length_m + b.half_width_m * b.half_width_m) + 1e-5;
    if ((b.center - e.center).squaredNorm() > reach * reach) continue;
    if (detail::overlaps_within(e, detail::BoxFrame(b), tol)) return t;
  }
  return std::nullopt;
}

}  // namespace cf::geometry
