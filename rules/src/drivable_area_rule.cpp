// map.drivable_area (Algorithm 1 line 13, "leaves the drivable polygon with a 0.20 m margin"): every dense
// footprint of the rollout must lie inside the drivable area eroded by thresholds.drivable_area.margin_m,
// i.e. DrivableArea::inset_clearance(box) >= margin. Measured: the minimum inset clearance (m).
// Not applicable when the scene has no drivable polygons.

#include <algorithm>
#include <cmath>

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
    // After the first footprint every floor is at most its clearance: the boundary within that of the box
    // around every footprint's disk (padded; inset_clearance checks that each footprint lies inside) is found
    // once.
    cf::geometry::DrivableArea::NearBoundary near;
    auto clearance = [&](const cf::geometry::OrientedBox& box) {
      const double c = area->inset_clearance(box, min_c, near);
      if (near.reach_m < 0.0 && c > 0.0 && c < detail::kInf) {
        constexpr double kPad_m = 1e-3;
        double lo_x = detail::kInf, lo_y = detail::kInf, hi_x = -detail::kInf, hi_y = -detail::kInf;
        for (const auto& s : st) {
          const double r = std::sqrt(s.box.half_length_m * s.box.half_length_m + s.box.half_width_m * s.box.half_width_m) + kPad_m;
          lo_x = std::min(lo_x, s.box.center.x() - r), hi_x = std::max(hi_x, s.box.center.x() + r);
          lo_y = std::min(lo_y, s.box.center.y() - r), hi_y = std::max(hi_y, s.box.center.y() + r);
        }
        near = area->near_boundary(lo_x, lo_y, hi_x, hi_y, c);
      }
      return c;
    };
    std::size_t k = 0;
    for (; k < st.size(); ++k) {
      const double c = clearance(st[k].box);
      min_c = std::min(min_c, c);
      if (detail::drivable_fails(c, ctx.thresholds)) {
        r.first_violation_us = st[k].t_us;
        ++k;
        break;
      }
    }
    for (std::size_t j = st.size(); j-- > k;) min_c = std::min(min_c, clearance(st[j].box));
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
