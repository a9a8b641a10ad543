// The embedded tracker: reference on the tick grid, nuPlan's one-step lateral LQR, a longitudinal PI with
// feed-forward, the bicycle plant; errors at the requested samples. See tracker.hpp for the control laws.
#include "cf/track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace cf::track {
namespace {

/// The requested motion at one tick, with what the controller needs from the interval it lies in.
struct RefPoint {
  Pose2 pose;
  double cos_yaw = 1.0, sin_yaw = 0.0;  ///< of pose.yaw_rad (the curve's unit tangent: no trigonometry per tick)
  double speed_mps = 0.0;       ///< reference speed (the interval's speed profile)
  double accel_mps2 = 0.0;      ///< its derivative (feed-forward)
  double path_speed_mps = 0.0;  ///< signed speed along the reference curve (the linearisation speed)
  double curvature_1pm = 0.0;   ///< curvature of the reference curve, within the bicycle's maximum
};

/// Indices of the valid samples in [0, horizon].
std::vector<std::size_t> used_samples(const cf::scene::Trajectory& tr, std::int64_t horizon_us) {
  std::vector<std::size_t> idx;
  idx.reserve(tr.size());
  for (std::size_t i = 0; i < tr.size(); ++i)
    if (tr.is_valid(i) && tr.t_us[i] >= 0 && tr.t_us[i] <= horizon_us) idx.push_back(i);
  return idx;
}

/// The car's inputs at t0: the first interval's mean curvature (kinematics.feasibility's heading change /
/// max(chord, min_step)) and mean acceleration, so that a car already turning or braking as requested starts so,
/// while a requested jump gets no head start (the scene records no steering angle).
std::pair<double, double> first_interval_motion(const cf::scene::Trajectory& tr, std::size_t i, std::size_t j,
                                                const TrackerConfig& cfg) {
  const double dpsi = wrap_angle(tr.pose[j].yaw_rad - tr.pose[i].yaw_rad);
  const double ds = (tr.pose[j].position - tr.pose[i].position).norm();
  const double dt = static_cast<double>(tr.t_us[j] - tr.t_us[i]) * 1e-6;
  const double sg = tr.speed_mps[i] + tr.speed_mps[j] < 0.0 ? -1.0 : 1.0;
  return {sg * dpsi / std::max(ds, cfg.min_step_m), (tr.speed_mps[j] - tr.speed_mps[i]) / dt};
}

/// One interval of the requested motion as the controller sees it: the cubic Hermite curve through both
/// samples with their headings as tangents (tangent length = chord length, C1 across samples), traversed with
/// the speed profile of linearly varying acceleration that matches both (scaled) requested speeds and covers the
/// chord length on time (constant acceleration when the samples agree with one).
struct Interval {
  Eigen::Vector2d p0, p1, m0, m1;  ///< Hermite end points and tangents
  double yaw0 = 0.0, dpsi_rad = 0.0;
  double v0 = 0.0, v1 = 0.0;       ///< requested speeds at both ends
  double length_m = 0.0;           ///< path length (the arc with the chord and heading change)
  double dt_s = 0.0;
  bool backward = false;           ///< the chord points against the mean heading (reversing)
  bool standing = false;           ///< the chord is below kStandingChordM: the car stands, the heading turns
  double max_curvature = 0.0;      ///< the bicycle's, tan(max_steer) / L
};

/// A chord shorter than this is a standing car, not a direction: the samples of a standing ego differ only by
/// rounding (1e-9 m at UTM-size coordinates), whose direction is noise. A real creep moves 1e-4 m or more per
/// 0.5 s sample (0.2 mm/s), so this changes no driven interval.
constexpr double kStandingChordM = 1e-6;

/// Length of the circular arc with this chord and heading change (the interval's path length).
double arc_length(double chord_m, double dpsi_rad) {
  const double x = 0.5 * std::min(std::abs(dpsi_rad), 3.0);
  return x < 1e-4 ? chord_m : chord_m * x / std::sin(x);
}

/// Path length over the distance the requested speeds cover (linear between the samples) in each interval; 1
/// when the car stands. Above 1 when the requested speed is a longitudinal speed that ignores a lateral shift (as
/// cfgen's planner's is), 1 when speeds and positions agree.
std::vector<double> interval_speed_scales(const cf::scene::Trajectory& tr, const std::vector<std::size_t>& idx) {
  std::vector<double> k(idx.size() - 1, 1.0);
  for (std::size_t n = 0; n + 1 < idx.size(); ++n) {
    const std::size_t i = idx[n], j = idx[n + 1];
    const double covered = 0.5 * (std::abs(tr.speed_mps[i]) + std::abs(tr.speed_mps[j])) *
                           static_cast<double>(tr.t_us[j] - tr.t_us[i]) * 1e-6;
    const double length = arc_length((tr.pose[j].position - tr.pose[i].position).norm(),
                                     wrap_angle(tr.pose[j].yaw_rad - tr.pose[i].yaw_rad));
    if (covered > 1e-6 && length > 1e-6) k[n] = length / covered;
  }
  return k;
}

/// The requested speed at sample idx[n] scaled by the mean scale of its intervals, so that the reference speed
/// stays continuous across samples.
double scaled_speed(const cf::scene::Trajectory& tr, const std::vector<std::size_t>& idx,
                    const std::vector<double>& k, std::size_t n) {
  if (k.empty()) return tr.speed_mps[idx[n]];  // one sample, no interval (track() rejects that before)
  const double before = n > 0 ? k[n - 1] : k[n], after = n < k.size() ? k[n] : k[n - 1];
  return tr.speed_mps[idx[n]] * 0.5 * (before + after);
}

/// cos and sin of the heading of every used sample (idx order): each is read by the two intervals it ends and
/// by its sample error, computed once (the same doubles as std::cos / std::sin at each use).
struct SampleHeadings {
  std::vector<double> c, s;
  SampleHeadings(const cf::scene::Trajectory& tr, const std::vector<std::size_t>& idx) : c(idx.size()), s(idx.size()) {
    for (std::size_t n = 0; n < idx.size(); ++n) {
      c[n] = std::cos(tr.pose[idx[n]].yaw_rad);
      s[n] = std::sin(tr.pose[idx[n]].yaw_rad);
    }
  }
};

/// Interval idx[n] .. idx[n + 1]; `max_curvature` = tan(max_steer) / L (the same for every interval).
Interval make_interval(const cf::scene::Trajectory& tr, const std::vector<std::size_t>& idx,
                       const SampleHeadings& heading, std::size_t n, double max_curvature) {
  const std::size_t i = idx[n], j = idx[n + 1];
  Interval iv;
  iv.p0 = tr.pose[i].position;
  iv.p1 = tr.pose[j].position;
  iv.yaw0 = tr.pose[i].yaw_rad;
  iv.dpsi_rad = wrap_angle(tr.pose[j].yaw_rad - tr.pose[i].yaw_rad);
  const Eigen::Vector2d d = iv.p1 - iv.p0;
  const double psi_m = iv.yaw0 + 0.5 * iv.dpsi_rad;
  iv.backward = d.x() * std::cos(psi_m) + d.y() * std::sin(psi_m) < 0.0;
  const double chord = d.norm();
  iv.standing = chord < kStandingChordM;
  if (iv.standing) iv.backward = false;
  iv.length_m = iv.standing ? 0.0 : arc_length(chord, iv.dpsi_rad);
  const double c = iv.standing ? 0.0 : iv.backward ? -chord : chord;
  iv.m0 = c * Eigen::Vector2d(heading.c[n], heading.s[n]);
  iv.m1 = c * Eigen::Vector2d(heading.c[n + 1], heading.s[n + 1]);
  iv.v0 = tr.speed_mps[i];
  iv.v1 = tr.speed_mps[j];
  iv.dt_s = static_cast<double>(tr.t_us[j] - tr.t_us[i]) * 1e-6;
  iv.max_curvature = max_curvature;
  return iv;
}

/// The reference at fraction f in [0, 1] of the interval's duration.
RefPoint interval_at(const Interval& iv, double f) {
  // Timing: curve parameter sigma(t) = distance covered / path length, from the speed profile.
  double sigma = f, dsigma = 1.0 / iv.dt_s, speed = iv.v0 + f * (iv.v1 - iv.v0), accel = (iv.v1 - iv.v0) / iv.dt_s;
  if (iv.length_m > 1e-6 && iv.v0 * iv.v1 >= 0.0) {
    const double sg = iv.v0 + iv.v1 < 0.0 ? -1.0 : 1.0;
    const double u0 = sg * iv.v0, du = sg * (iv.v1 - iv.v0), T = iv.dt_s, tau = f * T;
    const double jerk = (6.0 * du * T - 12.0 * (iv.length_m - u0 * T)) / (T * T * T);
    const double a0 = (du - 0.5 * jerk * T * T) / T;
    const double u = u0 + a0 * tau + 0.5 * jerk * tau * tau;
    sigma = std::clamp((u0 * tau + 0.5 * a0 * tau * tau + jerk * tau * tau * tau / 6.0) / iv.length_m, 0.0, 1.0);
    dsigma = u / iv.length_m;
    speed = sg * u;
    accel = sg * (a0 + jerk * tau);
  }
  const double t = sigma, t2 = t * t, t3 = t2 * t;
  const Eigen::Vector2d p = (2 * t3 - 3 * t2 + 1) * iv.p0 + (t3 - 2 * t2 + t) * iv.m0 + (3 * t2 - 2 * t3) * iv.p1 + (t3 - t2) * iv.m1;
  const Eigen::Vector2d d1 =
      (6 * t2 - 6 * t) * (iv.p0 - iv.p1) + (3 * t2 - 4 * t + 1) * iv.m0 + (3 * t2 - 2 * t) * iv.m1;
  const Eigen::Vector2d d2 = (12 * t - 6) * (iv.p0 - iv.p1) + (6 * t - 4) * iv.m0 + (6 * t - 2) * iv.m1;
  const double n = d1.norm(), sg = iv.backward ? -1.0 : 1.0;
  RefPoint r;
  r.pose.position = p;
  if (!iv.standing && n > 1e-9) {
    r.pose.yaw_rad = std::atan2(sg * d1.y(), sg * d1.x());
    r.cos_yaw = sg * d1.x() / n;
    r.sin_yaw = sg * d1.y() / n;
  } else {
    r.pose.yaw_rad = wrap_angle(iv.yaw0 + sigma * iv.dpsi_rad);
    r.cos_yaw = std::cos(r.pose.yaw_rad);
    r.sin_yaw = std::sin(r.pose.yaw_rad);
  }
  r.speed_mps = speed;
  r.accel_mps2 = accel;
  r.path_speed_mps = iv.standing ? 0.0 : sg * n * dsigma;
  // Signed curvature per signed arc length (the sign of the cross product flips with the direction of travel
  // and so does the arc length); 0 on a degenerate (standing) interval.
  const double kappa = !iv.standing && n > 1e-3 ? (d1.x() * d2.y() - d1.y() * d2.x()) / (n * n * n) : 0.0;
  r.curvature_1pm = std::clamp(kappa, -iv.max_curvature, iv.max_curvature);
  return r;
}

/// The reference at every tick time, then `lookahead_steps` more ticks continuing the last interval.
std::vector<RefPoint> reference_on_ticks(const cf::scene::Trajectory& tr, const std::vector<std::size_t>& idx,
                                         const SampleHeadings& heading, const std::vector<std::int64_t>& ticks,
                                         const TrackerConfig& cfg) {
  std::vector<RefPoint> ref;
  ref.reserve(ticks.size() + static_cast<std::size_t>(cfg.lookahead_steps));
  std::size_t seg = 0;  // interval idx[seg] .. idx[seg + 1]
  const std::vector<double> k = interval_speed_scales(tr, idx);
  const double max_curvature = std::tan(cfg.limits.max_steer_rad) / cfg.limits.wheelbase_m;
  auto interval = [&](std::size_t n) {
    Interval iv = make_interval(tr, idx, heading, n, max_curvature);
    iv.v0 = scaled_speed(tr, idx, k, n);
    iv.v1 = scaled_speed(tr, idx, k, n + 1);
    return iv;
  };
  Interval iv = interval(0);
  for (const std::int64_t t : ticks) {
    while (seg + 2 < idx.size() && t > tr.t_us[idx[seg + 1]]) {
      ++seg;
      iv = interval(seg);
    }
    const std::int64_t t0 = tr.t_us[idx[seg]], t1 = tr.t_us[idx[seg + 1]];
    ref.push_back(interval_at(iv, static_cast<double>(t - t0) / static_cast<double>(t1 - t0)));
  }
  for (int k = 0; k < cfg.lookahead_steps; ++k) ref.push_back(ref.back());
  return ref;
}

/// Longitudinal PI with feed-forward, handing over to nuPlan's stopping controller near a standstill.
/// nuPlan switches when both speeds are below stopping_speed; cfgen blends the two commands linearly while the
/// larger speed magnitude m falls from 2 stopping_speed to stopping_speed (pure stopping below), so that the command
/// is continuous: a car that tracks a stop exactly has both speeds at the switching speed together, and a switch
/// there made the result (1 cm at the end of a stop) depend on rounding, i.e. on where the scene lies.
double accel_command(const BicycleState& s, const RefPoint& r, double station_error_m, const TrackerConfig& cfg) {
  const double m = std::max(std::abs(r.speed_mps), std::abs(s.speed_mps));
  const double pi_weight = std::clamp((m - cfg.stopping_speed_mps) / cfg.stopping_speed_mps, 0.0, 1.0);
  const double stopping = -cfg.stopping_gain_1ps * (s.speed_mps - r.speed_mps);
  if (pi_weight == 0.0) return stopping;
  const double pi = r.accel_mps2 + cfg.speed_gain_1ps * (r.speed_mps - s.speed_mps) + cfg.station_gain_1ps2 * station_error_m;
  return pi_weight * pi + (1.0 - pi_weight) * stopping;
}

/// nuPlan's one-step lateral LQR: the steering rate, constant over the lookahead, minimising the weighted
/// squared error state at its end plus r (rate)^2, on the linearised error model of `ref[k ...]`.
double steer_rate_command(const BicycleState& s, double lateral_m, double heading_rad, const RefPoint* ref,
                          const TrackerConfig& cfg, double h) {
  const double L = cfg.limits.wheelbase_m;
  const double cs = std::cos(s.steer_rad), sn = std::sin(s.steer_rad);  // one sincos for tan and cos
  double zy = lateral_m, zpsi = heading_rad, zk = sn / cs / L;  // zero-input response
  double by = 0.0, bpsi = 0.0, bk = 0.0;                                      // unit curvature-rate response
  for (int i = 0; i < cfg.lookahead_steps; ++i) {
    const double vh = ref[i].path_speed_mps * h;
    zy += vh * zpsi;
    zpsi += vh * (zk - ref[i].curvature_1pm);
    by += vh * bpsi;
    bpsi += vh * bk;
    bk += h;
  }
  const double c = 1.0 / (L * cs * cs);  // d curvature / d steer
  by *= c;
  bpsi *= c;
  bk *= c;
  const double num = cfg.q_lateral * by * zy + cfg.q_heading * bpsi * zpsi + cfg.q_curvature * bk * zk;
  const double den = cfg.q_lateral * by * by + cfg.q_heading * bpsi * bpsi + cfg.q_curvature * bk * bk + cfg.r_steer_rate;
  return -num / den;
}

cf::Diagnostic problem(const std::string& field, const std::string& message) {
  cf::Diagnostic d;
  d.field = field;
  d.message = message;
  return d;
}

}  // namespace

std::vector<cf::Diagnostic> tracking_input_problems(const cf::scene::Trajectory& tr, std::int64_t horizon_us) {
  std::vector<cf::Diagnostic> out;
  const auto k = [](std::size_t i) { return "/" + std::to_string(i); };
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const auto& p = tr.pose[i];
    if (!std::isfinite(p.position.x()) || !std::isfinite(p.position.y()) || !std::isfinite(p.yaw_rad))
      out.push_back(problem("/poses" + k(i), "non-finite pose"));
    if (!std::isfinite(tr.speed_mps[i])) out.push_back(problem("/speed_mps" + k(i), "non-finite speed"));
    if (i > 0 && tr.t_us[i] <= tr.t_us[i - 1])
      out.push_back(problem("/t_us" + k(i), "timestamps must increase: t_us " + std::to_string(tr.t_us[i]) +
                                                 " follows " + std::to_string(tr.t_us[i - 1])));
  }
  if (!out.empty()) return out;
  const auto idx = used_samples(tr, horizon_us);
  if (idx.size() < 2) {
    out.push_back(problem("/t_us", "tracking needs at least two valid samples in [0, " + std::to_string(horizon_us) +
                                       "] us, got " + std::to_string(idx.size())));
  } else if (tr.t_us[idx[0]] != 0) {
    out.push_back(problem("/t_us" + k(idx[0]), "tracking starts at t0: the first valid sample must be at t_us 0, got " +
                                                   std::to_string(tr.t_us[idx[0]])));
  }
  return out;
}

cf::Result<TrackResult> track(const cf::scene::Trajectory& world, const TrackerConfig& cfg) {
  if (auto problems = tracking_input_problems(world, cfg.horizon_us); !problems.empty()) return problems;
  // Track in the frame of the t0 pose, so that the result does not depend on where the scene lies (rigid-motion
  // invariance of the labels, docs/reliability.md); states are moved back to the world frame at the end.
  // The samples used (their validity and times are those of the frame-moved copy below too).
  const auto idx = used_samples(world, cfg.horizon_us);
  const Pose2 origin = world.pose[idx.front()];
  const double oc = std::cos(origin.yaw_rad), os = std::sin(origin.yaw_rad);
  cf::scene::Trajectory tr = world;
  for (auto& p : tr.pose) {
    const Eigen::Vector2d d = p.position - origin.position;
    p.position = Eigen::Vector2d(oc * d.x() + os * d.y(), -os * d.x() + oc * d.y());
    p.yaw_rad = wrap_angle(p.yaw_rad - origin.yaw_rad);
  }
  const std::int64_t t_end = tr.t_us[idx.back()];
  TrackResult out;
  out.t_us.reserve(static_cast<std::size_t>(t_end / std::max<std::int64_t>(cfg.step_us, 1)) + 2);
  out.errors.reserve(idx.size());
  for (std::int64_t t = 0;; t += cfg.step_us) {
    out.t_us.push_back(std::min(t, t_end));
    if (t >= t_end) break;
  }
  const SampleHeadings heading(tr, idx);
  const std::vector<RefPoint> ref = reference_on_ticks(tr, idx, heading, out.t_us, cfg);

  BicycleState s;
  s.pose = tr.pose[idx[0]];
  s.speed_mps = tr.speed_mps[idx[0]];
  const auto [curvature0, accel0] = first_interval_motion(tr, idx[0], idx[1], cfg);
  s.steer_rad = std::clamp(std::atan(curvature0 * cfg.limits.wheelbase_m), -cfg.limits.max_steer_rad,
                           cfg.limits.max_steer_rad);
  s.accel_mps2 = std::clamp(accel0, -cfg.limits.max_decel_mps2, cfg.limits.max_accel_mps2);
  out.states.reserve(out.t_us.size());
  out.states.push_back(s);
  for (std::size_t k = 0; k + 1 < out.t_us.size(); ++k) {
    const double h = static_cast<double>(out.t_us[k + 1] - out.t_us[k]) * 1e-6;
    const RefPoint& r = ref[k];
    const Eigen::Vector2d d = s.pose.position - r.pose.position;
    const double c = r.cos_yaw, sn = r.sin_yaw;
    const double lateral = -sn * d.x() + c * d.y(), station = -(c * d.x() + sn * d.y());
    const double heading = wrap_angle(s.pose.yaw_rad - r.pose.yaw_rad);
    BicycleInput cmd;
    cmd.accel_mps2 = accel_command(s, r, station, cfg);
    cmd.steer_rad = s.steer_rad + h * steer_rate_command(s, lateral, heading, &ref[k], cfg, h);
    s = step(s, limit_input(s, cmd, cfg.limits, h), cfg.limits.wheelbase_m, h);
    out.states.push_back(s);
  }

  for (std::size_t n = 1; n < idx.size(); ++n) {
    const std::size_t i = idx[n];
    const BicycleState got = out.state_at(tr.t_us[i]);
    const Eigen::Vector2d d = got.pose.position - tr.pose[i].position;
    const double c = heading.c[n], sn = heading.s[n];
    SampleError e;
    e.t_us = tr.t_us[i];
    e.longitudinal_m = c * d.x() + sn * d.y();
    e.lateral_m = -sn * d.x() + c * d.y();
    e.heading_rad = wrap_angle(got.pose.yaw_rad - tr.pose[i].yaw_rad);
    out.max_lateral_error_m = std::max(out.max_lateral_error_m, std::abs(e.lateral_m));
    out.max_longitudinal_error_m = std::max(out.max_longitudinal_error_m, std::abs(e.longitudinal_m));
    out.max_heading_error_rad = std::max(out.max_heading_error_rad, std::abs(e.heading_rad));
    out.errors.push_back(e);
  }
  for (auto& st : out.states) {
    const Eigen::Vector2d q = st.pose.position;
    st.pose.position = origin.position + Eigen::Vector2d(oc * q.x() - os * q.y(), os * q.x() + oc * q.y());
    st.pose.yaw_rad = wrap_angle(st.pose.yaw_rad + origin.yaw_rad);
  }
  return out;
}

BicycleState TrackResult::state_at(std::int64_t t) const {
  if (t <= t_us.front()) return states.front();
  if (t >= t_us.back()) return states.back();
  const auto it = std::upper_bound(t_us.begin(), t_us.end(), t);
  const std::size_t j = static_cast<std::size_t>(it - t_us.begin()), i = j - 1;
  if (t_us[i] == t) return states[i];
  const double f = static_cast<double>(t - t_us[i]) / static_cast<double>(t_us[j] - t_us[i]);
  BicycleState s = states[j];  // inputs of the step that contains t
  s.pose.position = states[i].pose.position + f * (states[j].pose.position - states[i].pose.position);
  s.pose.yaw_rad = wrap_angle(states[i].pose.yaw_rad + f * wrap_angle(states[j].pose.yaw_rad - states[i].pose.yaw_rad));
  s.speed_mps = states[i].speed_mps + f * (states[j].speed_mps - states[i].speed_mps);
  return s;
}

cf::scene::Trajectory TrackResult::resampled(std::int64_t sample_us) const {
  cf::scene::Trajectory out;
  const std::int64_t t_end = t_us.back();
  for (std::int64_t t = 0; t <= t_end; t += sample_us) {
    const BicycleState s = state_at(t);
    out.push_back(t, s.pose, s.speed_mps);
  }
  if (out.t_us.back() != t_end) out.push_back(t_end, states.back().pose, states.back().speed_mps);
  return out;
}

}  // namespace cf::track
