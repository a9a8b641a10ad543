#include "cf/core/fallback.hpp"

#include <algorithm>

#include "planner_detail.hpp"

namespace cf::core {

Fallback build_fallback(const SceneCues& c, const PlannerOptions& o) {
  using namespace detail;
  Fallback fb;
  Candidate& cand = fb.candidate;
  cand.class_id = "fallback";
  cand.maneuver = ManeuverComponent::kFollowRoute;
  cand.limits = o.limits;
  cand.curvature_max_inv_m = o.curvature_max_inv_m;
  cand.intent.route_lane_id = c.ego_lane ? std::optional<std::string>(c.ego_lane->lane_id) : std::nullopt;

  const double s0 = c.ego_s_m;
  std::vector<AccelLaw> laws{[](const LonState&) { return 0.0; }, curve_speed_law(c.route_path, s0, o)};
  const auto hp = nearest_hold_point(c, o);
  if (hp) {
    fb.stop_reason = hp->reason;
    // The nearest safe stopping position: the hold point, or a comfortable stop short of it.
    fb.stop_s_m = std::min(hp->s_m, s0 + free_stop_distance(c, o));
    fb.limit_s_m = hp->front_limit_s_m;
  } else {
    fb.stop_reason = "free road";
    fb.stop_s_m = s0 + free_stop_distance(c, o);
  }
  laws.push_back(stop_at_law(fb.stop_s_m - s0, o.stop_reserve_m));
  if (c.leader && !c.leader->stopped && !c.leader->s_rear_m_at.empty()) {
    IdmParams p = o.idm;
    p.desired_speed_mps = std::max(c.nominal_speed_mps, 0.5);
    std::vector<double> rs;
    for (double s : c.leader->s_rear_m_at) rs.push_back(s - s0);
    laws.push_back(idm_follow_law(p, rs, c.leader->speed_mps_at, c.options.step_us,
                                  c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m));
  }
  const SpeedProfile prof = integrate_speed_profile(c.ego_speed_mps, min_law(laws), o.limits, integration_options(o));
  const LateralPlan lat = settle_plan(c, s0, c.ego_d_m, c.ego_heading_error_rad, o);
  cand.trajectory = sample_trajectory(c, c.route_path, s0, lat, prof);
  cand.note = "fallback: route lane, stop before " + fb.stop_reason;
  return fb;
}

}  // namespace cf::core
