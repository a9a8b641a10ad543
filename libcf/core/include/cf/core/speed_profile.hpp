#pragma once
// Longitudinal speed profiles for candidates and the fallback: a jerk- and acceleration-limited point-mass
// integrator driven by an acceleration law (speed tracking, stopping at a point, IDM car following, ...).
//
// Units: s (arc length along the candidate's path) in m, v in m/s, a in m/s^2, time in integer
// microseconds from t0. The integrator runs on a fine fixed step and reports every output step.

#include <cstdint>
#include <functional>
#include <vector>

namespace cf::core {

/// Hard bounds every profile respects (the candidate records them).
struct LongitudinalLimits {
  double max_accel_mps2 = 2.0;   ///< largest acceleration (comfortable upper bound; this module's choice)
  double max_decel_mps2 = 6.0;   ///< largest braking magnitude (firm braking; this module's choice)
  double max_jerk_mps3 = 5.0;    ///< largest |da/dt| of the integrator (comfort literature: 2-5 m/s^3)
};

/// Integrator state handed to an acceleration law.
struct LonState {
  std::int64_t t_us = 0;
  double s_m = 0.0;
  double v_mps = 0.0;
  double a_mps2 = 0.0;
};

/// Desired acceleration (m/s^2) at a state. The integrator clamps it to the limits and rate-limits it by
/// the jerk bound.
using AccelLaw = std::function<double(const LonState&)>;

/// A sampled profile: aligned arrays at t = 0, step, ..., horizon (inclusive).
struct SpeedProfile {
  std::vector<std::int64_t> t_us;
  std::vector<double> s_m;     ///< distance travelled from the start (m), non-decreasing
  std::vector<double> v_mps;   ///< >= 0
  std::vector<double> a_mps2;  ///< the integrator's acceleration at the sample

  std::size_t size() const { return t_us.size(); }
  double final_speed() const { return v_mps.empty() ? 0.0 : v_mps.back(); }
  double final_distance() const { return s_m.empty() ? 0.0 : s_m.back(); }
};

struct IntegrationOptions {
  std::int64_t horizon_us = 4'000'000;       ///< paper: 4.0 s
  std::int64_t output_step_us = 100'000;     ///< candidate grid: 0.1 s
  std::int64_t integration_step_us = 10'000; ///< internal step (must divide output_step_us)
  /// Below this speed with a non-positive command the vehicle is held at standstill (v = 0, a = 0).
  /// Small, so that the brake release (see integrate_speed_profile) has brought a close to 0 by then.
  double standstill_mps = 0.001;
  /// Release the brake at the jerk bound before standstill (a comfortable landing). false: the brake is held
  /// until the car stands, as in an emergency stop (the jerk at standstill is then not limited).
  bool jerk_limited_release = true;
};

/// Integrates v' = a, a' = clamp((a_des - a)/dt, +-jerk) from (v0, a0) with a_des = clamp(law(state),
/// -decel_max, accel_max); v never becomes negative. While braking, the brake is released at the jerk bound
/// once v <= a^2 / (2 jerk), so the vehicle comes to rest with a ~ 0 (no jerk spike at standstill; not with
/// `jerk_limited_release` false). Throws std::invalid_argument for non-positive steps
/// or a step that does not divide the output step.
/// a0 (the ego's acceleration at t0, clamped to [-decel_max, accel_max]) keeps the acceleration continuous: an
/// ego already braking at t0 goes on braking instead of starting over from a = 0 at the jerk bound.
SpeedProfile integrate_speed_profile(double v0_mps, const AccelLaw& law, const LongitudinalLimits& limits,
                                     const IntegrationOptions& opt = {}, double a0_mps2 = 0.0);

/// Tracks `v_target_mps` with time constant `tau_s`: a = (v_target - v) / tau, clamped to
/// [-decel_cap, accel_cap] (both magnitudes >= 0).
AccelLaw track_speed_law(double v_target_mps, double tau_s, double accel_cap_mps2, double decel_cap_mps2);

/// Braking to stand still with the vehicle point at or before `s_stop_m` (same arc length as the state):
/// a = -v^2 / (2 (s_stop - reserve - s)), the constant deceleration that stops `reserve_m` before the point
/// (the reserve covers the jerk-limited brake release of the integrator, about a^3 / (6 j^2)). Returns 0 at
/// standstill and a large negative value (the integrator clamps it) at or past the point. The result is
/// <= 0: combine with a cruise law through `min_law`.
AccelLaw stop_at_law(double s_stop_m, double reserve_m = 0.25);

/// Parameters of the Intelligent Driver Model (Treiber, Hennecke, Helbing 2000). Defaults are the usual
/// urban values (this module's choice; the paper gives none).
struct IdmParams {
  double desired_speed_mps = 13.9;  ///< v0 (set per scene: the nominal speed / limit)
  double time_headway_s = 1.5;      ///< T
  double min_gap_m = 2.0;           ///< s0, standstill bumper gap
  double accel_mps2 = 1.5;          ///< a
  double comfort_decel_mps2 = 2.0;  ///< b
  double exponent = 4.0;            ///< delta
};

/// IDM acceleration for own speed v, bumper gap `gap_m` (> 0) and leader speed `v_lead`.
double idm_accel(const IdmParams& p, double v_mps, double gap_m, double v_lead_mps);

/// IDM following a leader given as sampled rear-edge positions (same arc length as the state) and speeds
/// every `sample_step_us` from t = 0 (held constant after the last sample); `front_offset_m` is the distance
/// from the state's point to the own front bumper.
AccelLaw idm_follow_law(const IdmParams& p, std::vector<double> leader_rear_s_m, std::vector<double> leader_speed_mps,
                        std::int64_t sample_step_us, double front_offset_m);

/// The smallest of several laws (the most restrictive wins).
AccelLaw min_law(std::vector<AccelLaw> laws);

/// `before` while t < switch_us, `after` from then on.
AccelLaw switch_law(std::int64_t switch_us, AccelLaw before, AccelLaw after);

}  // namespace cf::core
