// traffic.stop_line (Algorithm 1 line 19, "crosses a red-light or stop-line boundary without stopping at
// least 1.0 m before the line"). For each signal-controlled or stop-sign stop line on the ego's approach:
//   d(t) = distance of the ego's front-bumper midpoint before the line, along the approach direction
//          (negative once crossed);
//   stop required at t: signal red, unknown or off at t; yellow at t when, at the start of that yellow phase
//          (or t0), the ego could stop before the line with at most yellow_comfortable_decel_mps2
//          (v^2 / 2d <= a); a stop sign until the ego has come to a stop (|v| <= stopped_speed_mps) before it.
// Measured: the minimum of d over the dense states at which a stop is required (+inf when none);
// fails when measured < thresholds.stop_line.min_stop_distance_m. Yield lines are not checked here.
// A line is on the approach once a dense state has the front point before it (d > 0), within its lateral
// extent (widened by half the ego width), the ego heading towards it, and (when the line lists lanes) the
// ego centre inside one of its lanes. It is then tracked until the rollout ends, or until the front point
// passes the line outside its lateral extent (the ego went by, not across). Not applicable when no line is
// on the approach.

#include <algorithm>
#include <cmath>

#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

using cf::scene::SignalState;
using cf::scene::StopControl;

class StopLineRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kStopLine; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& sc = ctx.thresholds.stop_line;
    RuleResult r = detail::make_result(name(), sc.min_stop_distance_m, "m");
    const auto& states = ctx.rollout.states;
    const auto& geo = ctx.geo;
    const std::size_t n = states.size();
    bool any_relevant = false;
    double best = detail::kInf;
    std::vector<double> d(n);
    std::vector<char> lat(n), aligned(n), in_lane(n);
    std::vector<std::size_t> tmp;
    for (const auto& sl : geo.stop_lines()) {
      const auto& line = ctx.scene.map.stop_lines[sl.stop_line_index];
      if (line.control == StopControl::kYield) continue;
      const Eigen::Vector2d u = (sl.b - sl.a).normalized();
      const double len = (sl.b - sl.a).norm();
      for (std::size_t k = 0; k < n; ++k) {
        const auto& box = states[k].box;
        const Eigen::Vector2d f = detail::front_point(box);
        d[k] = (sl.a - f).dot(sl.approach_dir);
        const double l = (f - sl.a).dot(u);
        lat[k] = l >= -box.half_width_m && l <= len + box.half_width_m;
        const auto [c, s] = cf::geometry::cos_sin(box.yaw_rad);
        aligned[k] = Eigen::Vector2d(c, s).dot(sl.approach_dir) > 0;
        bool inl = sl.lane_geo.empty();
        if (!inl) {
          for (const std::size_t li : detail::state_lanes(ctx, k, tmp))
            inl = inl || std::binary_search(sl.lane_geo.begin(), sl.lane_geo.end(), li);
        }
        in_lane[k] = inl;
      }
      std::size_t k0 = n;
      for (std::size_t k = 0; k < n && k0 == n; ++k)
        if (d[k] > 0 && lat[k] && aligned[k] && in_lane[k]) k0 = k;
      if (k0 == n) continue;
      std::size_t k_end = n;  // exclusive
      for (std::size_t k = k0 + 1; k < n; ++k) {
        if (d[k] <= 0 && d[k - 1] > 0 && !lat[k] && !lat[k - 1]) {
          k_end = k;  // passed beside the line
          break;
        }
      }
      any_relevant = true;
      const cf::scene::Signal* sig = nullptr;
      if (line.control == StopControl::kSignal && line.signal_id) sig = ctx.scene.map.find_signal(*line.signal_id);
      bool stopped = false;
      double line_best = detail::kInf;
      std::optional<std::int64_t> line_first;
      for (std::size_t k = k0; k < k_end; ++k) {
        const std::int64_t t = states[k].t_us;
        bool required = false;
        if (line.control == StopControl::kStopSign) {
          required = !stopped;
          if (std::abs(states[k].speed_mps) <= sc.stopped_speed_mps && d[k] > 0) stopped = true;
        } else {
          const SignalState st = sig ? sig->state_at(t) : SignalState::kUnknown;
          if (st == SignalState::kGreen) {
            required = false;
          } else if (st == SignalState::kYellow) {
            // Start of this yellow phase (clamped to t0): could the ego stop comfortably from there?
            std::int64_t t_y = 0;
            for (const auto& ph : sig->states)
              if (ph.t_us <= t) t_y = std::max<std::int64_t>(0, ph.t_us);
            std::size_t ky = k0;
            while (ky < k && states[ky].t_us < t_y) ++ky;
            const double v = std::abs(states[ky].speed_mps);
            required = d[ky] > 0 && v * v <= 2.0 * sc.yellow_comfortable_decel_mps2 * d[ky];
          } else {
            required = true;  // red, and conservatively unknown / off
          }
        }
        if (!required) continue;
        line_best = std::min(line_best, d[k]);
        if (detail::stop_line_fails(d[k], ctx.thresholds) && !line_first) line_first = t;
      }
      if (line_best < best || r.ids.empty()) {
        best = std::min(best, line_best);
        r.ids.clear();
        r.ids.push_back(line.id);
        if (line.signal_id) r.ids.push_back(*line.signal_id);
      }
      if (line_first && (!r.first_violation_us || *line_first < *r.first_violation_us)) r.first_violation_us = line_first;
    }
    if (!any_relevant) {
      r.ids.clear();
      r.detail = "no stop line on the approach";
      return r;
    }
    r.measured = best;
    if (detail::stop_line_fails(best, ctx.thresholds)) {
      r.verdict = Verdict::kFail;
      r.detail = std::string(best < 0 ? "crossed " : "stopped too close to ").append(r.ids.front());
    } else {
      r.verdict = Verdict::kPass;
      r.first_violation_us.reset();
      if (best == detail::kInf) r.detail = "no stop required";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_stop_line_rule(const StopLineConfig&) { return std::make_shared<StopLineRule>(); }

}  // namespace cf::rules
