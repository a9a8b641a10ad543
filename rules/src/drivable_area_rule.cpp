// map.drivable_area (Algorithm 1 line 13, "leaves the drivable polygon with a 0.20 m margin"): every dense
// footprint of the rollout must lie inside the drivable area eroded by thresholds.drivable_area.margin_m,
// i.e. DrivableArea::inset_clearance(box) >= margin. Measured: the minimum inset clearance (m).
// Not applicable when the scene has no drivable polygons.

#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class DrivableAreaRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kDrivableArea; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), ctx.thresholds.drivable_area.margin_m, "m");
    const auto* area = ctx.geo.drivable();
    if (area == nullptr || area->empty()) {
      r.detail = "no drivable polygons";
      return r;
    }
    double min_c = detail::kInf;
    for (const auto& s : ctx.rollout.states) {
      const double c = area->inset_clearance(s.box);
      if (c < min_c) min_c = c;
      if (detail::drivable_fails(c, ctx.thresholds) && !r.first_violation_us) r.first_violation_us = s.t_us;
    }
    r.measured = min_c;
    r.verdict = detail::drivable_fails(min_c, ctx.thresholds) ? Verdict::kFail : Verdict::kPass;
    if (r.verdict == Verdict::kPass) r.first_violation_us.reset();
    r.detail = min_c < 0 ? "footprint leaves the drivable area" : "";
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_drivable_area_rule(const DrivableAreaConfig&) {
  return std::make_shared<DrivableAreaRule>();
}

}  // namespace cf::rules
