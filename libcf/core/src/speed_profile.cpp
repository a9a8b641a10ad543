#include "cf/core/speed_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cf::core {

SpeedProfile integrate_speed_profile(double v0_mps, const AccelLaw& law, const LongitudinalLimits& lim,
                                     const IntegrationOptions& opt, double a0_mps2) {
  if (opt.integration_step_us <= 0 || opt.output_step_us <= 0 || opt.horizon_us < 0 ||
      opt.output_step_us % opt.integration_step_us != 0)
    throw std::invalid_argument("integrate_speed_profile: steps must be > 0 and divide the output step");
  const double dt = static_cast<double>(opt.integration_step_us) * 1e-6;
  const double da_max = lim.max_jerk_mps3 * dt;
  SpeedProfile out;
  const double v0 = std::max(0.0, v0_mps);
  // A standing ego has no braking to continue (the standstill branch holds it).
  const double a0 = std::isfinite(a0_mps2) && (v0 > 0.0 || a0_mps2 > 0.0)
                        ? std::clamp(a0_mps2, -lim.max_decel_mps2, lim.max_accel_mps2) : 0.0;
  LonState st{0, 0.0, v0, a0};
  auto record = [&]() {
    out.t_us.push_back(st.t_us);
    out.s_m.push_back(st.s_m);
    out.v_mps.push_back(st.v_mps);
    out.a_mps2.push_back(st.a_mps2);
  };
  record();
  bool releasing = false;
  while (st.t_us < opt.horizon_us) {
    double a_des = std::clamp(law(st), -lim.max_decel_mps2, lim.max_accel_mps2);
    // Jerk-limited landing: release the brake so that a reaches 0 as v reaches 0 (the speed lost while
    // releasing from a at the jerk bound is a^2 / (2 j)).
    // Once started, the release continues until standstill (or until the law asks for acceleration).
    if (a_des > 0.0 || st.a_mps2 >= 0.0) releasing = false;
    if (opt.jerk_limited_release && a_des <= 0.0 && st.a_mps2 < 0.0 &&
        (releasing || st.v_mps <= st.a_mps2 * st.a_mps2 / (2.0 * lim.max_jerk_mps3))) {
      a_des = 0.0;
      releasing = true;
    }
    if (st.v_mps <= opt.standstill_mps && a_des <= 0.0 && st.a_mps2 <= 0.0) {
      // Standstill: held by the brakes.
      st.v_mps = 0.0;
      st.a_mps2 = 0.0;
    } else {
      const double a = st.a_mps2 + std::clamp(a_des - st.a_mps2, -da_max, da_max);
      double v = st.v_mps + a * dt;
      if (v < 0.0) v = 0.0;
      st.s_m += 0.5 * (st.v_mps + v) * dt;
      st.v_mps = v;
      st.a_mps2 = v > 0.0 ? a : 0.0;
    }
    st.t_us += opt.integration_step_us;
    if (st.t_us % opt.output_step_us == 0) record();
  }
  return out;
}

AccelLaw track_speed_law(double v_target_mps, double tau_s, double accel_cap_mps2, double decel_cap_mps2) {
  return [=](const LonState& s) {
    return std::clamp((v_target_mps - s.v_mps) / tau_s, -decel_cap_mps2, accel_cap_mps2);
  };
}

AccelLaw stop_at_law(double s_stop_m, double reserve_m) {
  return [=](const LonState& s) {
    const double v = s.v_mps;
    if (v <= 0.0) return 0.0;
    const double g_eff = s_stop_m - reserve_m - s.s_m;
    if (g_eff <= 1e-3) return -std::numeric_limits<double>::max();
    return -v * v / (2.0 * g_eff);
  };
}

double idm_accel(const IdmParams& p, double v, double gap_m, double v_lead) {
  const double v0 = std::max(p.desired_speed_mps, 0.1);
  const double s_star = p.min_gap_m + std::max(0.0, v * p.time_headway_s +
                                                        v * (v - v_lead) / (2.0 * std::sqrt(p.accel_mps2 * p.comfort_decel_mps2)));
  const double gap = std::max(gap_m, 0.1);
  return p.accel_mps2 * (1.0 - std::pow(v / v0, p.exponent) - (s_star / gap) * (s_star / gap));
}

AccelLaw idm_follow_law(const IdmParams& p, std::vector<double> rear_s, std::vector<double> speed,
                        std::int64_t step_us, double front_offset_m) {
  return [=](const LonState& s) {
    if (rear_s.empty()) return idm_accel(p, s.v_mps, std::numeric_limits<double>::infinity(), s.v_mps);
    const double x = static_cast<double>(s.t_us) / static_cast<double>(step_us);
    const std::size_t i = std::min(static_cast<std::size_t>(x), rear_s.size() - 1);
    const std::size_t j = std::min(i + 1, rear_s.size() - 1);
    const double w = std::clamp(x - static_cast<double>(i), 0.0, 1.0);
    const double ls = rear_s[i] + w * (rear_s[j] - rear_s[i]);
    const double lv = speed[i] + w * (speed[j] - speed[i]);
    return idm_accel(p, s.v_mps, ls - (s.s_m + front_offset_m), lv);
  };
}

AccelLaw min_law(std::vector<AccelLaw> laws) {
  return [laws = std::move(laws)](const LonState& s) {
    double a = std::numeric_limits<double>::max();
    for (const auto& l : laws) a = std::min(a, l(s));
    return a;
  };
}

AccelLaw switch_law(std::int64_t switch_us, AccelLaw before, AccelLaw after) {
  return [=](const LonState& s) { return s.t_us < switch_us ? before(s) : after(s); };
}

}  // namespace cf::core
