// map.solid_boundary (Algorithm 1 line 16, "crosses a solid boundary"): the footprint must not touch a lane
// boundary whose crossing is forbidden from the side the ego starts on (cf::scene::crossing_forbidden:
// solid, double solid, road edge; the solid side of solid_dashed / dashed_solid). Measured: minimum
// distance (m) between the dense footprints and any such boundary, 0 when a swept contact is found between
// dense states; fails when measured <= thresholds.solid_boundary.min_distance_m (0: touching fails).
// Not applicable when the map has no forbidden boundary.

#include <algorithm>

#include "cf/geometry/crossing.hpp"
#include "cf/geometry/polygon.hpp"
#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class SolidBoundaryRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kSolidBoundary; }

  RuleResult check(const CheckContext& ctx) const override {
    const double thr = ctx.thresholds.solid_boundary.min_distance_m;
    RuleResult r = detail::make_result(name(), thr, "m");
    const auto& bounds = ctx.geo.boundaries();
    const Eigen::Vector2d c0 = ctx.rollout.states.front().box.center;
    // Forbidden boundaries ordered by broad-phase distance, so far ones are skipped once a closer one is known.
    const Aabb ra = detail::rollout_aabb(ctx.rollout);
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t i = 0; i < bounds.size(); ++i) {
      const bool from_left = bounds[i].line.side_of(c0) > 0;
      if (!cf::scene::crossing_forbidden(bounds[i].marking, from_left)) continue;
      order.emplace_back(ra.distance(bounds[i].box), i);
    }
    if (order.empty()) {
      r.detail = "no forbidden boundaries";
      return r;
    }
    std::sort(order.begin(), order.end());
    double best = detail::kInf;
    int best_i = -1;
    std::vector<std::size_t> touched;  // boundaries within the threshold
    for (const auto& [bd, i] : order) {
      if (bd > thr && bd >= best) break;  // neither closer nor within the threshold
      // first_within_us: the first dense state within the threshold (solid_boundary_fails).
      const auto contact = cf::geometry::polyline_contact(ctx.rollout, bounds[i].line, thr);
      const double d = contact.first_contact_us ? 0.0 : contact.min_distance_m;
      if (d < best) {
        best = d;
        best_i = static_cast<int>(i);
      }
      if (detail::solid_boundary_fails(d, ctx.thresholds)) {
        touched.push_back(i);
        // The first violation: the swept contact or an earlier state within the threshold.
        std::optional<std::int64_t> t = contact.first_contact_us;
        if (contact.first_within_us && (!t || *contact.first_within_us < *t)) t = contact.first_within_us;
        if (t && (!r.first_violation_us || *t < *r.first_violation_us)) r.first_violation_us = t;
      }
    }
    r.measured = best;
    if (best_i >= 0) r.ids.push_back(bounds[static_cast<std::size_t>(best_i)].id);
    if (detail::solid_boundary_fails(best, ctx.thresholds)) {
      r.verdict = Verdict::kFail;
      for (const std::size_t i : touched)
        if (std::find(r.ids.begin(), r.ids.end(), bounds[i].id) == r.ids.end()) r.ids.push_back(bounds[i].id);
      r.detail = std::string("touches ") + cf::scene::to_string(bounds[static_cast<std::size_t>(best_i)].marking) +
                 " boundary " + r.ids.front();
    } else {
      r.verdict = Verdict::kPass;
      r.first_violation_us.reset();
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_solid_boundary_rule(const SolidBoundaryConfig&) {
  return std::make_shared<SolidBoundaryRule>();
}

}  // namespace cf::rules
