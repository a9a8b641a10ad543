#pragma once
// Private helpers shared by the rule files and the engine: rule names, the verdict decisions (one function
// per rule, used both by the fresh check and by `rederive`, so the two agree by construction), and small
// geometric helpers.

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "cf/geometry/rollout.hpp"
#include "cf/geometry/tolerance.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/scene_context.hpp"
#include "cf/rules/thresholds.hpp"

namespace cf::rules::detail {

inline constexpr std::string_view kClearance = "safety.clearance";
inline constexpr std::string_view kTtc = "safety.ttc";
inline constexpr std::string_view kDrivableArea = "map.drivable_area";
inline constexpr std::string_view kSolidBoundary = "map.solid_boundary";
inline constexpr std::string_view kWrongWay = "traffic.wrong_way";
inline constexpr std::string_view kStopLine = "traffic.stop_line";
inline constexpr std::string_view kBlockedLane = "traffic.blocked_lane";
inline constexpr std::string_view kPedestrianConflict = "vru.pedestrian_conflict";
inline constexpr std::string_view kRouteConsistency = "route.consistency";
inline constexpr std::string_view kFollowerBraking = "safety.follower_braking";
inline constexpr std::string_view kKinematicsFeasibility = "kinematics.feasibility";
inline constexpr std::string_view kComfort = "comfort.nuplan";
inline constexpr std::string_view kTracking = "kinematics.tracking";

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// How far (lane length) the ego's own lane is followed along successors and predecessors when rules ask
/// whether something is "in the ego's lane" (safety.ttc's exclusion, traffic.blocked_lane's target lane):
/// 100 m covers 4 s at 25 m/s. Not in the paper.
inline constexpr double kOwnLaneChain_m = 100.0;

// Verdicts of applicable rules from their measured value (see docs/rules.md for the comparators).
inline bool clearance_fails(double measured_m, const Thresholds& t) { return measured_m < t.clearance.min_clearance_m; }
inline bool ttc_fails(double measured_s, const Thresholds& t) { return measured_s < t.ttc.min_ttc_s; }
inline bool drivable_fails(double measured_m, const Thresholds& t) { return measured_m < t.drivable_area.margin_m; }
inline bool solid_boundary_fails(double measured_m, const Thresholds& t) {
  return measured_m <= t.solid_boundary.min_distance_m;
}
inline bool wrong_way_fails(double measured_m, const Thresholds& t) { return measured_m > t.wrong_way.max_distance_m; }
inline bool stop_line_fails(double measured_m, const Thresholds& t) {
  return measured_m < t.stop_line.min_stop_distance_m;
}
/// traffic.stop_line from its evidence: one (keepable_gap_m, min_gap_m) pair per maximal interval of time in
/// which a stop is required at a line on the approach (the front-edge gap the ego can still keep when the
/// requirement begins: the gap less its stopping distance at stop_line.stopping_decel_mps2, not below 0; and
/// the gap's minimum over the interval). An interval fails when the gap fell more than
/// tolerance::kStopLineForward_m below the keepable gap, to less than the margin; an ego that stands within the
/// margin passes, one that could not stop before the margin may stop between it and the line.
inline bool stop_interval_fails(const std::pair<double, double>& e, const Thresholds& t) {
  return stop_line_fails(e.second, t) && e.second < e.first - cf::geometry::tolerance::kStopLineForward_m;
}
/// The verdict of an applicable traffic.stop_line result. Results written before the evidence was recorded
/// (a finite measured value, no evidence) fall back to the measured value alone.
inline Verdict stop_line_decide(double measured_m, const std::vector<std::pair<double, double>>& evidence,
                                const Thresholds& t) {
  if (evidence.empty()) return std::isfinite(measured_m) && stop_line_fails(measured_m, t) ? Verdict::kFail : Verdict::kPass;
  for (const auto& e : evidence)
    if (stop_interval_fails(e, t)) return Verdict::kFail;
  return Verdict::kPass;
}
inline bool pedestrian_fails(double measured_mps, const Thresholds& t) {
  return measured_mps > t.pedestrian_conflict.max_speed_mps;
}
inline bool follower_braking_fails(double measured_mps2, const Thresholds& t) {
  return measured_mps2 > t.reactive.max_follower_decel_mps2;
}
inline bool route_fails(double measured_rad, const Thresholds& t) {
  return measured_rad > t.route.max_heading_deviation_rad;
}

/// kinematics.feasibility (kinematics_feasibility_rule.cpp): the quantities it bounds, in evidence-index order
/// (accel, decel, lateral accel, curvature, sideslip, speed mismatch, reverse distance), their limits and the
/// decision from the recorded per-quantity maxima.
inline constexpr std::size_t kKinematicsQuantities = 7;
const char* kinematics_quantity_name(std::size_t q);
double kinematics_limit(std::size_t q, const Thresholds& t);
/// The decision of a ratio rule (kinematics.feasibility, comfort.nuplan).
struct RatioDecision {
  Verdict verdict = Verdict::kNotApplicable;
  double ratio = 0.0;  ///< largest value / limit
  int quantity = -1;   ///< index of that quantity
};
/// The largest value / limit over (quantity index, value) evidence pairs, limit = limit_of(quantity, t); the
/// verdict is left for the rule to set (quantity < 0: no evidence).
inline RatioDecision largest_ratio(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t,
                                   double (*limit_of)(std::size_t, const Thresholds&)) {
  RatioDecision d;
  for (const auto& [qd, value] : evidence) {
    const auto q = static_cast<std::size_t>(qd);
    const double ratio = value / limit_of(q, t);
    if (d.quantity < 0 || ratio > d.ratio) {
      d.ratio = ratio;
      d.quantity = static_cast<int>(q);
    }
  }
  return d;
}
RatioDecision kinematics_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t);
/// Per-quantity maxima of a trajectory's valid samples in [0, horizon_us] (see the rule file for the model).
/// Throws std::invalid_argument on a non-finite sample or non-increasing times.
struct KinematicsMeasure {
  double max[kKinematicsQuantities] = {0, 0, 0, 0, 0, 0, 0};
  std::optional<std::int64_t> first_violation_us;  ///< end of the first interval exceeding a limit
  std::size_t samples = 0;
};
KinematicsMeasure measure_kinematics(const cf::scene::Trajectory& tr, std::int64_t horizon_us, bool reverse_allowed,
                                     const Thresholds& t);

/// comfort.nuplan (comfort_rule.cpp): lon accel, lon decel, lat accel, |jerk|, |lon jerk|, |yaw rate|,
/// |yaw accel| in evidence-index order.
inline constexpr std::size_t kComfortQuantities = 7;
const char* comfort_quantity_name(std::size_t q);
double comfort_limit(std::size_t q, const Thresholds& t);
RatioDecision comfort_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t);
struct ComfortMeasure {
  double max[kComfortQuantities] = {0, 0, 0, 0, 0, 0, 0};
  std::size_t samples = 0;
};
ComfortMeasure measure_comfort(const cf::scene::Trajectory& tr, std::int64_t horizon_us);

/// kinematics.tracking (kinematics_tracking_rule.cpp): max |lateral| and max |longitudinal| tracking error at the
/// samples, in evidence-index order, their limits and the decision from the recorded maxima.
inline constexpr std::size_t kTrackingQuantities = 2;
const char* tracking_quantity_name(std::size_t q);
double tracking_limit(std::size_t q, const Thresholds& t);
RatioDecision tracking_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t);

/// traffic.blocked_lane from its evidence (distance_ahead_m, lateral_clearance_m) per blocker: the verdict,
/// the measured value (minimum lateral clearance of the blockers in range) and the index of that blocker.
struct BlockedDecision {
  Verdict verdict = Verdict::kNotApplicable;
  double measured = 0.0;
  int blocker = -1;
};
inline BlockedDecision blocked_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t) {
  BlockedDecision d;
  for (std::size_t i = 0; i < evidence.size(); ++i) {
    if (!(evidence[i].first <= t.blocked_lane.range_m)) continue;
    if (d.blocker < 0 || evidence[i].second < d.measured) {
      d.measured = evidence[i].second;
      d.blocker = static_cast<int>(i);
    }
  }
  if (d.blocker >= 0)
    d.verdict = d.measured < t.blocked_lane.min_lateral_clearance_m ? Verdict::kFail : Verdict::kPass;
  return d;
}

/// Front-bumper midpoint of a box.
inline Eigen::Vector2d front_point(const cf::geometry::OrientedBox& b) {
  const auto [c, s] = cf::geometry::cos_sin(b.yaw_rad);
  return b.center + b.half_length_m * Eigen::Vector2d(c, s);
}

/// Bounding box of the whole rollout.
inline Aabb rollout_aabb(const cf::geometry::Rollout& r) {
  Aabb a;
  for (const auto& s : r.states) {
    const Aabb b = aabb_of(s.box);
    a.expand(b.min);
    a.expand(b.max);
  }
  return a;
}

/// Index of the dense state of an agent track at rollout time t_us.
inline std::size_t track_index(std::int64_t t_us, std::int64_t substep_us) {
  return static_cast<std::size_t>(t_us / substep_us);
}

/// Lanes containing the centre of dense state k (SceneContext::lanes_at), from the check's memo when there
/// is one, else computed into `tmp`.
inline const std::vector<std::size_t>& state_lanes(const CheckContext& ctx, std::size_t k, std::vector<std::size_t>& tmp) {
  if (ctx.state_lanes) return ctx.state_lanes->at(k);
  ctx.geo.lanes_at(ctx.rollout.states[k].box.center, tmp);
  return tmp;
}

/// A result pre-filled with name, threshold and unit.
inline RuleResult make_result(std::string_view name, double threshold, const char* unit) {
  RuleResult r;
  r.rule.assign(name.data(), name.size());
  r.threshold = threshold;
  r.unit.assign(unit);
  return r;
}

/// `subject` (any simple polygon) intersected with the counter-clockwise convex polygon `clip`
/// (Sutherland-Hodgman; a concave subject may keep zero-width connecting edges, harmless for overlap tests).
std::vector<Eigen::Vector2d> clip_to_convex(const std::vector<Eigen::Vector2d>& subject,
                                            const std::vector<Eigen::Vector2d>& clip);

}  // namespace cf::rules::detail
