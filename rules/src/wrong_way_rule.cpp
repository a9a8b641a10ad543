// traffic.wrong_way (Algorithm 1 line 16, "travels in the wrong direction for more than 5.0 m"): the
// distance the footprint centre travels while every lane containing it is a one-way lane whose direction
// differs from the ego's direction of travel (the heading, reversed when the speed is negative) by more than
// thresholds.wrong_way.min_heading_diff_rad. Bidirectional lanes never count. A dense interval [k, k+1]
// counts when state k is wrong-way. Fails when measured > max_distance_m. Not applicable when the rollout
// centre is never inside a lane.

#include <algorithm>
#include <cmath>

#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class WrongWayRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kWrongWay; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& wc = ctx.thresholds.wrong_way;
    RuleResult r = detail::make_result(name(), wc.max_distance_m, "m");
    const auto& geo = ctx.geo;
    const auto& states = ctx.rollout.states;
    std::vector<std::size_t> buf;
    bool ever_in_lane = false;
    double dist = 0.0;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const auto& b = states[k].box;
      const std::vector<std::size_t>& in = detail::state_lanes(ctx, k, buf);
      if (in.empty()) continue;
      ever_in_lane = true;
      if (k + 1 == states.size()) break;
      const double dir = states[k].speed_mps < 0 ? wrap_angle(b.yaw_rad + std::numbers::pi) : b.yaw_rad;
      bool wrong = true;
      for (const std::size_t li : in) {
        const auto& lane = geo.lanes()[li];
        if (lane.bidirectional || !lane.frame) {
          wrong = false;
          break;
        }
        const double h = lane.frame->heading_at_projection(b.center);
        if (!(std::abs(wrap_angle(dir - h)) > wc.min_heading_diff_rad)) {
          wrong = false;
          break;
        }
      }
      if (!wrong) continue;
      for (const std::size_t li : in)
        if (std::find(r.ids.begin(), r.ids.end(), geo.lanes()[li].id) == r.ids.end())
          r.ids.push_back(geo.lanes()[li].id);
      dist += (states[k + 1].box.center - b.center).norm();
      if (detail::wrong_way_fails(dist, ctx.thresholds) && !r.first_violation_us)
        r.first_violation_us = states[k + 1].t_us;
    }
    if (!ever_in_lane) {
      r.ids.clear();
      r.detail = "rollout never inside a lane";
      return r;
    }
    r.measured = dist;
    r.verdict = detail::wrong_way_fails(dist, ctx.thresholds) ? Verdict::kFail : Verdict::kPass;
    if (dist > 0) r.detail = "against the direction of " + r.ids.front();
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_wrong_way_rule(const WrongWayConfig&) { return std::make_shared<WrongWayRule>(); }

}  // namespace cf::rules
