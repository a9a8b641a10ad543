// Footprint rollout on the dense integer-microsecond grid.
#include "cf/geometry/rollout.hpp"

#include <cmath>
#include <string>

#include "cf/geometry/error.hpp"
#include "internal.hpp"

namespace cf::geometry {

Rollout rollout_footprint(const std::vector<std::int64_t>& t_us, const std::vector<Pose2>& ref_poses,
                          const std::vector<double>& speed_mps, double length_m, double width_m,
                          double ref_to_center_m, const RolloutOptions& opt) {
  static const std::string fn = "rollout_footprint: ";  // once: the prefix is longer than the short-string buffer
  if (t_us.empty()) throw GeometryError(fn + "empty trajectory");
  if (ref_poses.size() != t_us.size() || speed_mps.size() != t_us.size())
    throw GeometryError(fn + "misaligned arrays (t_us " + std::to_string(t_us.size()) + ", poses " +
                        std::to_string(ref_poses.size()) + ", speeds " + std::to_string(speed_mps.size()) + ")");
  for (std::size_t i = 1; i < t_us.size(); ++i)
    if (t_us[i] <= t_us[i - 1])
      throw GeometryError(fn + "times not strictly increasing at index " + std::to_string(i) + " (" +
                          std::to_string(t_us[i - 1]) + " us then " + std::to_string(t_us[i]) + " us)");
  if (opt.substep_us <= 0 || opt.sample_us <= 0 || opt.sample_us % opt.substep_us != 0)
    throw GeometryError(fn + "substep_us " + std::to_string(opt.substep_us) + " must be > 0 and divide sample_us " +
                        std::to_string(opt.sample_us));
  if (opt.horizon_us < 0 || opt.horizon_us % opt.substep_us != 0)
    throw GeometryError(fn + "horizon_us " + std::to_string(opt.horizon_us) + " must be >= 0 and a multiple of substep_us " +
                        std::to_string(opt.substep_us));
  if (!(length_m >= 0.0) || !(width_m >= 0.0) || !std::isfinite(length_m) || !std::isfinite(width_m) ||
      !std::isfinite(ref_to_center_m))
    throw GeometryError(fn + "bad footprint length_m=" + detail::fmt_double(length_m) +
                        " width_m=" + detail::fmt_double(width_m) + " ref_to_center_m=" + detail::fmt_double(ref_to_center_m));

  Rollout r;
  r.substep_us = opt.substep_us;
  const std::int64_t n = opt.horizon_us / opt.substep_us + 1;
  r.states.reserve(static_cast<std::size_t>(n));
  std::size_t seg = 0;  // t_us[seg] <= t < t_us[seg+1] (monotone scan: dense times increase)
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t t = k * opt.substep_us;
    Pose2 p;
    double v;
    if (t <= t_us.front()) {
      p = ref_poses.front();
      v = speed_mps.front();
    } else if (t >= t_us.back()) {
      p = ref_poses.back();
      v = speed_mps.back();
    } else {
      while (t_us[seg + 1] <= t) ++seg;
      const double f = static_cast<double>(t - t_us[seg]) / static_cast<double>(t_us[seg + 1] - t_us[seg]);
      const Pose2& a = ref_poses[seg];
      const Pose2& b = ref_poses[seg + 1];
      p.position = a.position + f * (b.position - a.position);
      p.yaw_rad = a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad);
      v = speed_mps[seg] + f * (speed_mps[seg + 1] - speed_mps[seg]);
    }
    RolloutState s;
    s.t_us = t;
    s.box = footprint_box(p, length_m, width_m, ref_to_center_m);
    s.speed_mps = v;
    s.is_sample = (t % opt.sample_us) == 0;
    r.states.push_back(s);
  }
  return r;
}

OrientedBox interpolate_box(const OrientedBox& a, const OrientedBox& b, double f) {
  if (f <= 0.0) return a;
  if (f >= 1.0) return b;
  return detail::lerp_box(a, b, f);
}

RolloutState state_at(const Rollout& r, std::int64_t t_us) {
  if (r.states.empty()) throw GeometryError("state_at: empty rollout");
  if (t_us <= r.states.front().t_us) return r.states.front();
  if (t_us >= r.states.back().t_us) return r.states.back();
  const auto k = static_cast<std::size_t>((t_us - r.states.front().t_us) / r.substep_us);
  const RolloutState& a = r.states[k];
  if (a.t_us == t_us || k + 1 >= r.states.size()) return a;
  const RolloutState& b = r.states[k + 1];
  const double f = static_cast<double>(t_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
  RolloutState s;
  s.t_us = t_us;
  s.box = interpolate_box(a.box, b.box, f);
  s.speed_mps = a.speed_mps + f * (b.speed_mps - a.speed_mps);
  s.is_sample = false;
  return s;
}

}  // namespace cf::geometry
