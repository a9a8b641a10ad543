#pragma once
// Private building blocks shared by planner.cpp and fallback.cpp.

#include <optional>
#include <string>
#include <vector>

#include "cf/core/planner.hpp"

namespace cf::core::detail {

/// One quintic lateral transition from d0 to d1 over [s0, s1] (zero slope and curvature at both ends,
/// except the first transition which may start with a slope).
struct Transition {
  double s0 = 0.0, s1 = 0.0;
  double d0 = 0.0, d1 = 0.0;
  double slope0 = 0.0;  ///< dd/ds at s0
};

/// Lateral offset d(s) from the base path: piecewise quintic transitions, constant between them.
struct LateralPlan {
  double d_initial = 0.0;
  std::vector<Transition> transitions;  ///< sorted, non-overlapping
  double eval(double s) const;
};

/// Length of a lateral transition of |delta| metres at speed v: from the lateral-acceleration bound (and
/// the minimum duration), no shorter than the curvature bound allows.
double transition_length(double delta_m, double v_mps, const PlannerOptions& o);

/// Arc length of the reference point when its front bumper is `margin` before the arc length `s_limit`.
double ref_s_before(const SceneCues& c, double s_limit, double margin_m);

/// Hold point (reference-point arc length on the route path) and why, for stopping classes and the
/// fallback: the nearest of a relevant stop line, a conflict area, a stopped leader / obstacle.
struct HoldPoint {
  double s_m = 0.0;
  double front_limit_s_m = 0.0;  ///< front bumper must not pass this (the limit minus the required margin)
  std::string reason;
  std::optional<std::int64_t> release_us;  ///< when the hold may be released (green light, conflict clear)
};
std::optional<HoldPoint> nearest_hold_point(const SceneCues& c, const PlannerOptions& o);

/// Free-road comfortable stop: distance (m) and deceleration used.
double free_stop_distance(const SceneCues& c, const PlannerOptions& o);

/// Signed curvature (1/m) from chord headings over +-2 m (robust to polyline vertices).
double smoothed_curvature(const geometry::FrenetFrame& path, double s);

/// The path up to just before the first point beyond s_from whose |curvature| exceeds
/// PlannerOptions::lateral_max_base_curvature_inv_m (then straight on), or the path itself (`*cut` false).
geometry::FrenetFrame straight_before_tight_curve(const geometry::FrenetFrame& path, double s_from,
                                                  const PlannerOptions& o, bool* cut);

/// Speed limit imposed by path curvature ahead (braking to each point's lateral-acceleration limit).
AccelLaw curve_speed_law(const geometry::FrenetFrame& path, double s0, const PlannerOptions& o);

/// Samples base path + lateral plan + speed profile into the candidate grid (pose[0] = ego pose).
scene::Trajectory sample_trajectory(const SceneCues& c, const geometry::FrenetFrame& path, double s_start,
                                    const LateralPlan& lat, const SpeedProfile& prof);

IntegrationOptions integration_options(const PlannerOptions& o);

/// Initial lateral plan that brings the ego from its current offset / heading error back onto the path.
LateralPlan settle_plan(const SceneCues& c, double s_start, double d_start, double heading_error_rad,
                        const PlannerOptions& o);

}  // namespace cf::core::detail
