// map.drivable_area (Algorithm 1 line 13, "leaves the drivable polygon with a 0.20 m margin"): every dense
// footprint of the rollout must lie inside the drivable area eroded by thresholds.drivable_area.margin_m,
// i.e. DrivableArea::inset_clearance(box) >= margin. Measured: the minimum inset clearance (m).
// Not applicable when the scene has no drivable polygons.

#include <algorithm>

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
    // In time order up to the first violation, then the rest from the end (a footprint leaving the area
    // usually gets farther out with time, so the farthest comes first and the others are bounded by it).
    // Each query only needs to be exact below the minimum so far, so the minimum is exact; before the first
    // violation that minimum is >= the margin, so every state's pass/fail is exact too.
    const auto& st = ctx.rollout.states;
    double min_c = detail::kInf;
    std::size_t k = 0;
    for (; k < st.size(); ++k) {
      const double c = area->inset_clearance(st[k].box, min_c);
      min_c = std::min(min_c, c);
      if (detail::drivable_fails(c, ctx.thresholds)) {
        r.first_violation_us = st[k].t_us;
        ++k;
        break;
      }
    }
    for (std::size_t j = st.size(); j-- > k;) min_c = std::min(min_c, area->inset_clearance(st[j].box, min_c));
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
