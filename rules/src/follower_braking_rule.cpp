// safety.follower_braking (cfgen's addition; not in the paper, whose Algorithm 1 rolls the ego out against
// logged agents): no reactive follower (reactive.hpp) may have to brake harder than
// thresholds.reactive.max_follower_decel_mps2 (NAVSIM/nuPlan's comfort bound, 4.05 m/s^2) because of the
// candidate ego. Measured: the strongest such deceleration over the followers (m/s^2, >= 0). Not applicable
// when no follower deviates from its log (and always under pure log replay, reactive.enabled = 0).

#include "cf/rules/reactive.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class FollowerBrakingRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kFollowerBraking; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), ctx.thresholds.reactive.max_follower_decel_mps2, "m/s^2");
    if (!ctx.overlay || ctx.overlay->empty()) {
      r.detail = ctx.thresholds.reactive.enabled ? "no follower reacts to the ego" : "log replay";
      return r;
    }
    const ReactiveTrack* worst = nullptr;
    for (const auto& t : ctx.overlay->tracks())
      if (!worst || t.max_braking_mps2 > worst->max_braking_mps2) worst = &t;
    r.measured = worst->max_braking_mps2;
    r.ids.push_back(ctx.geo.agents()[worst->agent].id);
    if (detail::follower_braking_fails(r.measured, ctx.thresholds)) {
      r.verdict = Verdict::kFail;
      r.first_violation_us = worst->max_braking_t_us;
      r.detail = "follower " + r.ids.front() + " has to brake harder than the bound";
    } else {
      r.verdict = Verdict::kPass;
      r.detail = "follower " + r.ids.front() + " reacts from " + format_number(static_cast<double>(worst->react_from_us) * 1e-6) + " s";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_follower_braking_rule(const ReactiveConfig&) {
  return std::make_shared<FollowerBrakingRule>();
}

}  // namespace cf::rules
