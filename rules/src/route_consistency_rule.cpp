// route.consistency (cfgen's addition for the paper's "route topology" check, Sec. 3.4: "If the intended action
// violates traffic rules, route topology, ..."; Algorithm 1 lists no number for it): the rollout must keep to
// the direction of the route. At every dense state the ego's progress along the route is the route arc length
// of the box centre at t0 plus the distance the centre has travelled; the route direction there is the chord
// from s - w to s + w (w = route.direction_half_window_m, which smooths coarse polylines), and the deviation is
// |wrap(ego heading - route direction)|. measured = the largest increase of that deviation over its value at
// t0 (0 when it never increases), so a stationary candidate and a candidate that returns to the route always
// pass. Lane changes, merges, bypasses and turns along the route stay below the 40 deg default; a junction
// turn the route does not take and a U-turn exceed it. Fails when measured > route.max_heading_deviation_rad.
// Not applicable when the scene has no route (fewer than two distinct route points) or the ego box centre at
// t0 is farther than route.max_route_distance_m from it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "cf/base/format.hpp"
#include "cf/geometry/error.hpp"
#include "cf/geometry/frenet.hpp"
#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class RouteConsistencyRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kRouteConsistency; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& rc = ctx.thresholds.route;
    RuleResult r = detail::make_result(name(), rc.max_heading_deviation_rad, "rad");
    if (!ctx.geo.route_error().empty()) throw cf::geometry::GeometryError(ctx.geo.route_error());
    const auto& states = ctx.rollout.states;
    if (!ctx.geo.route_frame() || states.empty()) {
      r.detail = "scene has no route";
      return r;
    }
    const cf::geometry::FrenetFrame& route = *ctx.geo.route_frame();  // built once per scene
    const double w = rc.direction_half_window_m;
    auto route_heading = [&](double s) {
      const Eigen::Vector2d chord = route.point_at(s + w) - route.point_at(s - w);
      return chord.norm() > 1e-9 ? std::atan2(chord.y(), chord.x()) : route.heading_at(s);
    };
    const double s_t0 = std::clamp(route.project(states.front().box.center).s_m, 0.0, route.length_m());
    const double d_t0 = (route.point_at(s_t0) - states.front().box.center).norm();
    if (!(d_t0 <= rc.max_route_distance_m)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "ego %.1f m from the route at t0", d_t0);
      r.detail = buf;
      return r;
    }
    auto deviation = [&](std::size_t k, double s) { return std::abs(wrap_angle(states[k].box.yaw_rad - route_heading(s))); };
    const double dev0 = deviation(0, s_t0);
    double travelled = 0.0, worst = 0.0;
    std::size_t worst_k = 0;
    for (std::size_t k = 0; k < states.size(); ++k) {
      // Progress along the route: the t0 projection plus the distance the box centre has travelled.
      if (k > 0) travelled += (states[k].box.center - states[k - 1].box.center).norm();
      const double excess = std::max(0.0, deviation(k, s_t0 + travelled) - dev0);
      if (excess > worst) {
        worst = excess;
        worst_k = k;
      }
      if (!r.first_violation_us && detail::route_fails(excess, ctx.thresholds)) {
        r.first_violation_us = states[k].t_us;
        if (auto li = ctx.geo.best_lane_at(states[k].box.center, states[k].box.yaw_rad))
          r.ids.push_back(ctx.geo.lanes()[*li].id);
      }
    }
    r.measured = worst;
    r.verdict = detail::route_fails(worst, ctx.thresholds) ? Verdict::kFail : Verdict::kPass;
    if (worst > 0) {
      r.detail = "heading " + cf::fixed1(worst * 180.0 / std::numbers::pi) +
                 " deg further from the route direction than at t0, at " +
                 cf::fixed1(static_cast<double>(states[worst_k].t_us) * 1e-6) + " s";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_route_consistency_rule(const RouteConfig&) {
  return std::make_shared<RouteConsistencyRule>();
}

}  // namespace cf::rules
