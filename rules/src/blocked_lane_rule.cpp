// traffic.blocked_lane (Algorithm 1 line 22, "the target lane is blocked within 15.0 m and lateral
// clearance is below 0.60 m"). It judges candidates that MOVE INTO ANOTHER LANE: the target lane is
// intent.target_lane_id, else the lane the rollout ends in (SceneContext::best_lane_at of the last state); the
// rule applies only when that lane is not the ego's own lane at t0 (the lanes containing the ego centre at t0,
// continued along successors and predecessors for detail::kOwnLaneChain_m). Obstacles in the ego's own lane are
// the business of safety.clearance and safety.ttc: standing in a queue behind a stopped car is not "entering a
// blocked lane". Reference point: the ego's front-bumper midpoint at the first dense state whose centre is in
// the target lane (the last state when the centre never gets there), in the target lane's Frenet frame.
// Blockers: static obstacles, and vehicles / cyclists whose speed at t0 is <= blocked_lane.stopped_speed_mps,
// whose t0 box overlaps the target lane and extends ahead of the reference point.
//   distance_ahead = max(0, s_min(blocker) - s_front)
//   lateral clearance = widest free gap in the lane beside the blocker (left or right, between the blocker's
//                       lateral extent and the lane boundary at the blocker's station) - ego width
// Evidence records (distance_ahead, lateral clearance) per blocker; blockers with distance_ahead <= range_m
// are in range. Measured: the minimum lateral clearance in range; fails when < min_lateral_clearance_m.
// Not applicable when no blocker is in range, when there is no target lane or it is the ego's own lane, or
// when a candidate without an explicit target lane that is moving at t0 comes to a stop short of the nearest
// blocker (the fallback settling onto a route lane behind a parked car).

#include <algorithm>
#include <cmath>
#include <tuple>

#include "cf/geometry/polygon.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

using cf::scene::AgentClass;

class BlockedLaneRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kBlockedLane; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& bc = ctx.thresholds.blocked_lane;
    RuleResult r = detail::make_result(name(), bc.min_lateral_clearance_m, "m");
    const auto& geo = ctx.geo;
    const auto& states = ctx.rollout.states;
    std::optional<std::size_t> target;
    if (ctx.intent.target_lane_id) {
      target = geo.lane_by_id(*ctx.intent.target_lane_id);
      if (!target) {
        r.detail = "target lane " + *ctx.intent.target_lane_id + " not in the map";
        return r;
      }
    } else {
      target = geo.best_lane_at(states.back().box.center, states.back().box.yaw_rad);
    }
    if (!target || !geo.lanes()[*target].frame) {
      r.detail = "no target lane";
      return r;
    }
    {
      std::vector<std::size_t> tmp0;
      const auto own = geo.lane_chain(detail::state_lanes(ctx, 0, tmp0), detail::kOwnLaneChain_m);
      if (std::binary_search(own.begin(), own.end(), *target)) {
        r.ids.push_back(geo.lanes()[*target].id);
        r.detail = "stays in its own lane " + geo.lanes()[*target].id + " (obstacles there: clearance and TTC)";
        return r;
      }
    }
    const LaneGeo& lg = geo.lanes()[*target];
    const auto& frame = *lg.frame;
    const auto& lane = ctx.scene.map.lanes[lg.lane_index];
    // Reference: front bumper when the rollout first has its centre in the target lane (else the last state).
    std::size_t k_ref = states.size() - 1;
    std::vector<std::size_t> tmp;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const auto& in = detail::state_lanes(ctx, k, tmp);
      if (std::find(in.begin(), in.end(), *target) != in.end()) {
        k_ref = k;
        break;
      }
    }
    const double s_front = frame.project(detail::front_point(states[k_ref].box)).s_m;
    const double ego_width = ctx.scene.ego.footprint.width_m;

    std::vector<std::tuple<double, double, std::string>> blockers;
    for (const auto& a : geo.agents()) {
      const bool stopped_vehicle = (a.cls == AgentClass::kVehicle || a.cls == AgentClass::kCyclist) &&
                                   std::abs(a.speed_t0_mps) <= bc.stopped_speed_mps;
      if (a.cls != AgentClass::kStaticObstacle && !stopped_vehicle) continue;
      double s_min = detail::kInf, s_max = -detail::kInf, d_min = detail::kInf, d_max = -detail::kInf;
      for (const auto& p : a.box_t0.corners()) {
        const auto fp = frame.project(p);
        s_min = std::min(s_min, fp.s_m);
        s_max = std::max(s_max, fp.s_m);
        d_min = std::min(d_min, fp.d_m);
        d_max = std::max(d_max, fp.d_m);
      }
      if (!(s_max > s_front) || s_max < 0 || s_min > frame.length_m()) continue;
      const double s_mid = std::clamp(0.5 * (s_min + s_max), 0.0, frame.length_m());
      const Eigen::Vector2d c = frame.point_at(s_mid);
      const double w_left = cf::geometry::point_polyline_distance(c, lane.left.polyline);
      const double w_right = cf::geometry::point_polyline_distance(c, lane.right.polyline);
      if (!(d_max > -w_right && d_min < w_left)) continue;  // not in the lane
      const double gap = std::max(w_left - d_max, d_min + w_right);
      blockers.emplace_back(std::max(0.0, s_min - s_front), gap - ego_width, a.id);
    }
    std::sort(blockers.begin(), blockers.end());
    r.ids.push_back(lg.id);
    // A rollout that comes to a stop short of the nearest blocker does not drive into the blocked section
    // (e.g. "stop" or the fallback behind a parked car): the rule does not apply to it (collisions are
    // clearance's business). Nothing is recorded as evidence, so re-thresholding keeps "not applicable".
    // Only a stopping manoeuvre qualifies: no explicit target lane, moving at t0, standing at the end.
    if (!blockers.empty() && !ctx.intent.target_lane_id && std::abs(states.front().speed_mps) > bc.stopped_speed_mps &&
        std::abs(states.back().speed_mps) <= bc.stopped_speed_mps) {
      const double s_last_front = frame.project(detail::front_point(states.back().box)).s_m;
      const double s_blocker = s_front + std::get<0>(blockers.front());
      if (std::get<0>(blockers.front()) > 0.0 && s_last_front < s_blocker) {
        r.ids.insert(r.ids.begin(), std::get<2>(blockers.front()));
        r.detail = "stops " + format_number(s_blocker - s_last_front) + " m before blocker " + r.ids.front() + " in " + lg.id;
        return r;
      }
    }
    for (const auto& [dist, clr, id] : blockers) r.evidence.emplace_back(dist, clr);
    const auto dec = detail::blocked_decide(r.evidence, ctx.thresholds);
    if (dec.verdict == Verdict::kNotApplicable) {
      r.detail = "no blocker within range in " + lg.id;
      return r;
    }
    r.verdict = dec.verdict;
    r.measured = dec.measured;
    r.ids.insert(r.ids.begin(), std::get<2>(blockers[static_cast<std::size_t>(dec.blocker)]));
    if (dec.verdict == Verdict::kFail) {
      r.first_violation_us = 0;  // the lane is blocked at the decision time
      r.detail = "lane " + lg.id + " blocked by " + r.ids.front();
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_blocked_lane_rule(const BlockedLaneConfig&) {
  return std::make_shared<BlockedLaneRule>();
}

}  // namespace cf::rules
