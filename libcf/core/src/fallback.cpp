#include "cf/core/fallback.hpp"

#include <algorithm>

#include "planner_detail.hpp"

namespace cf::core {

namespace {

using namespace detail;

/// Firm braking of kFirmStop (m/s^2): between the comfortable free-road stop and the planner's limit.
constexpr double kFirmDecel_mps2 = 4.0;

/// Stopping distance of the reference point at constant deceleration `decel` after a jerk-limited brake
/// application, plus the release reserve (as free_stop_distance computes it).
double stop_distance(const SceneCues& c, const PlannerOptions& o, double decel, double jerk) {
  const double v = c.ego_speed_mps;
  return v * v / (2.0 * decel) + v * decel / (2.0 * jerk) + o.stop_reserve_m;
}

/// The longitudinal limits an option brakes with: the emergency stop builds its braking at the emergency jerk.
LongitudinalLimits option_limits(FallbackOption option, const PlannerOptions& o) {
  LongitudinalLimits lim = o.limits;
  if (option == FallbackOption::kMaxBrakingStop) lim.max_jerk_mps3 = std::max(lim.max_jerk_mps3, o.emergency_jerk_mps3);
  return lim;
}

/// Where the option aims to stand still (reference-point arc length), with the reason and bumper limit.
struct StopTarget {
  std::optional<double> s_m;
  std::string reason;
  std::optional<double> limit_s_m;
};

std::optional<StopTarget> stop_target(const SceneCues& c, FallbackOption option, const PlannerOptions& o) {
  const double s0 = c.ego_s_m;
  const auto hp = nearest_hold_point(c, o);
  StopTarget st;
  if (hp) {
    st.reason = hp->reason;
    st.limit_s_m = hp->front_limit_s_m;
  }
  switch (option) {
    case FallbackOption::kNearestSafeStop:
      // The nearest safe stopping position: the hold point, or a comfortable stop short of it.
      st.s_m = s0 + free_stop_distance(c, o);
      if (hp) st.s_m = std::min(hp->s_m, *st.s_m);
      else st.reason = "free road";
      return st;
    case FallbackOption::kHoldAtLine:
      if (!hp) return std::nullopt;
      st.s_m = hp->s_m;
      return st;
    case FallbackOption::kKeepBehindLeader:
      // With a hold point this is kHoldAtLine (which also keeps behind the leader): only on the free road.
      if (hp || !c.leader || c.leader->stopped || c.leader->s_rear_m_at.empty()) return std::nullopt;
      st.reason = "leader " + c.leader->agent_id;
      return st;
    case FallbackOption::kFirmStop:
    case FallbackOption::kMaxBrakingStop: {
      const double decel = option == FallbackOption::kFirmStop ? std::min(kFirmDecel_mps2, o.limits.max_decel_mps2)
                                                               : o.limits.max_decel_mps2;
      st.s_m = s0 + stop_distance(c, o, decel, option_limits(option, o).max_jerk_mps3);
      if (hp) st.s_m = std::min(hp->s_m, *st.s_m);
      else st.reason = "free road";
      return st;
    }
  }
  return std::nullopt;
}

}  // namespace

const char* to_string(FallbackOption o) {
  switch (o) {
    case FallbackOption::kNearestSafeStop: return "nearest_safe_stop";
    case FallbackOption::kHoldAtLine: return "hold_at_line";
    case FallbackOption::kKeepBehindLeader: return "keep_behind_leader";
    case FallbackOption::kFirmStop: return "firm_stop";
    case FallbackOption::kMaxBrakingStop: return "max_braking_stop";
  }
  return "nearest_safe_stop";
}

std::optional<Fallback> build_fallback_option(const SceneCues& c, FallbackOption option, const PlannerOptions& o) {
  const auto target = stop_target(c, option, o);
  if (!target) return std::nullopt;
  Fallback fb;
  fb.option = option;
  Candidate& cand = fb.candidate;
  cand.class_id = "fallback";
  cand.maneuver = ManeuverComponent::kFollowRoute;
  cand.limits = option_limits(option, o);
  cand.curvature_max_inv_m = o.curvature_max_inv_m;
  cand.intent.route_lane_id = c.ego_lane ? std::optional<std::string>(c.ego_lane->lane_id) : std::nullopt;
  fb.stop_reason = target->reason;
  fb.stop_s_m = target->s_m;
  fb.limit_s_m = target->limit_s_m;

  const double s0 = c.ego_s_m;
  std::vector<AccelLaw> laws{[](const LonState&) { return 0.0; }, curve_speed_law(c.route_path, s0, o)};
  if (fb.stop_s_m) laws.push_back(stop_at_law(*fb.stop_s_m - s0, o.stop_reserve_m));
  if (c.leader && !c.leader->stopped && !c.leader->s_rear_m_at.empty()) {
    IdmParams p = o.idm;
    p.desired_speed_mps = std::max(c.nominal_speed_mps, 0.5);
    std::vector<double> rs;
    for (double s : c.leader->s_rear_m_at) rs.push_back(s - s0);
    laws.push_back(idm_follow_law(p, rs, c.leader->speed_mps_at, c.options.step_us,
                                  c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m));
  }
  // From the ego's braking at t0 if it brakes (never from an acceleration: the speed must not increase).
  // The strongest option is an emergency stop: the brake builds up at the emergency jerk and is held to
  // standstill (no comfortable release, which at 6 m/s^2 and 5 m/s^3 gives away 3.6 m/s of speed to a falling
  // deceleration).
  IntegrationOptions io = integration_options(o);
  if (option == FallbackOption::kMaxBrakingStop) io.jerk_limited_release = false;
  const SpeedProfile prof =
      integrate_speed_profile(c.ego_speed_mps, min_law(laws), cand.limits, io, std::min(0.0, c.ego_accel_mps2));
  const LateralPlan lat = settle_plan(c, s0, c.ego_d_m, c.ego_heading_error_rad, o);
  cand.trajectory = sample_trajectory(c, c.route_path, s0, lat, prof);
  cand.note = option == FallbackOption::kNearestSafeStop
                  ? "fallback: route lane, stop before " + fb.stop_reason
                  : std::string("fallback (") + to_string(option) + "): route lane, " +
                        (fb.stop_s_m ? "stop before " : "keep behind ") + fb.stop_reason;
  return fb;
}

std::vector<Fallback> fallback_options(const SceneCues& c, const PlannerOptions& o) {
  std::vector<Fallback> out;
  for (const FallbackOption opt : {FallbackOption::kNearestSafeStop, FallbackOption::kHoldAtLine, FallbackOption::kKeepBehindLeader,
                                   FallbackOption::kFirmStop, FallbackOption::kMaxBrakingStop})
    if (auto fb = build_fallback_option(c, opt, o)) out.push_back(std::move(*fb));
  return out;
}

Fallback build_fallback(const SceneCues& c, const PlannerOptions& o) {
  return *build_fallback_option(c, FallbackOption::kNearestSafeStop, o);
}

}  // namespace cf::core
