// safety.clearance (Algorithm 1 line 10, "dynamic-object clearance < 0.50 m"): the minimum distance between
// the ego footprint and any vehicle, pedestrian or cyclist over the rollout (continuous time: at and between
// the dense states, ObstacleField::clearance) must be at least
// thresholds.clearance.min_clearance_m. A swept contact (overlap found between dense states) with ANY agent,
// static obstacles included, sets the measured clearance to 0, which always fails (the threshold is > 0).

#include <algorithm>
#include <cmath>

#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

using cf::geometry::ClearanceResult;
using cf::geometry::Rollout;

std::vector<Aabb> ego_window_aabbs(const Rollout& r, const SceneContext& geo) {
  std::vector<cf::geometry::OrientedBox> boxes;
  boxes.reserve(r.states.size());
  for (const auto& s : r.states) boxes.push_back(s.box);
  return window_aabbs(boxes, static_cast<std::size_t>(geo.sample_us() / geo.substep_us()));
}

// Exact broad phase for one field: lower bound a_i = min over sample windows of the window-AABB distance;
// upper bound U = the exact dense minimum distance to the track with the smallest a_i. Tracks with
// a_i > U can neither be the closest nor touch the ego, so they are masked out. Returns false when the
// field is empty.
bool broad_phase(const Rollout& r, const std::vector<Aabb>& ego_windows, const SceneContext& geo, bool dynamic,
                 std::vector<char>& mask) {
  const auto& field = dynamic ? geo.dynamic_field() : geo.static_field();
  const std::size_t n = field.size();
  if (n == 0) return false;
  std::vector<double> lower(n, detail::kInf);
  std::size_t best = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& w = geo.agent_window_aabbs(dynamic ? geo.dynamic_agent(i) : geo.static_agent(i));
    // lower[i] = min_j of the window distances. The window with the smallest squared gap goes first; a window
    // whose squared gap exceeds lower^2 (1 + 1e-10) has a distance (hypot, within an ulp) above the current
    // minimum, so skipping it cannot change the minimum (a plain minimum: the order does not matter).
    const std::size_t nw = std::min(w.size(), ego_windows.size());
    auto gap2 = [&](std::size_t j) {
      const Aabb &a = ego_windows[j], &o = w[j];
      const double dx = std::max({0.0, o.min.x() - a.max.x(), a.min.x() - o.max.x()});
      const double dy = std::max({0.0, o.min.y() - a.max.y(), a.min.y() - o.max.y()});
      return dx * dx + dy * dy;
    };
    double li = lower[i];
    if (nw > 0) {
      std::size_t jm = 0;
      double g_min = gap2(0);
      for (std::size_t j = 1; j < nw; ++j) {
        const double g = gap2(j);
        if (g < g_min) {
          g_min = g;
          jm = j;
        }
      }
      li = std::min(li, ego_windows[jm].distance(w[jm]));
      double skip2 = li * li * (1.0 + 1e-10);
      for (std::size_t j = 0; j < nw; ++j) {
        if (j == jm || gap2(j) > skip2) continue;
        const double d = ego_windows[j].distance(w[j]);
        if (d < li) {
          li = d;
          skip2 = li * li * (1.0 + 1e-10);
        }
      }
    }
    lower[i] = li;
    if (lower[i] < lower[best]) best = i;
  }
  // upper = the minimum over the states of the exact distance to the best track. A plain minimum does not
  // depend on the visiting order, so the state with the smallest lower bound (centre distance minus both
  // bounding radii) goes first, and states whose bound exceeds the minimum so far by more than any rounding
  // are skipped: the value is exact.
  double upper = detail::kInf;
  const auto& track = field.track(best);
  constexpr double kPruneSlack_m = 1e-6;
  const std::size_t ns = r.states.size();
  std::vector<double> lb(ns);
  std::size_t k_first = 0;
  auto box_at = [&](std::size_t q) -> const cf::geometry::OrientedBox& {
    return track.boxes[std::min(detail::track_index(r.states[q].t_us, geo.substep_us()), track.boxes.size() - 1)];
  };
  for (std::size_t q = 0; q < ns; ++q) {
    const auto& e = r.states[q].box;
    const auto& b = box_at(q);
    // Bounding radii sqrt(hl^2 + hw^2) (within an ulp of the half diagonals; the slack covers that).
    const double re = std::sqrt(e.half_length_m * e.half_length_m + e.half_width_m * e.half_width_m);
    const double rb = std::sqrt(b.half_length_m * b.half_length_m + b.half_width_m * b.half_width_m);
    lb[q] = (e.center - b.center).norm() - re - rb;
    if (lb[q] < lb[k_first]) k_first = q;
  }
  if (ns > 0) upper = std::min(upper, cf::geometry::distance(r.states[k_first].box, box_at(k_first)));
  for (std::size_t q = 0; q < ns; ++q) {
    if (q == k_first || lb[q] > upper + kPruneSlack_m) continue;
    upper = std::min(upper, cf::geometry::distance(r.states[q].box, box_at(q)));
  }
  mask.assign(n, 0);
  // The slack absorbs rounding between the AABB and the exact box distance, and the corner arcs between dense
  // states (the continuous minimum may lie there, up to both sagittas outside the dense windows).
  const double ego_slack = cf::geometry::sweep_slack_m(r);
  for (std::size_t i = 0; i < n; ++i)
    mask[i] = lower[i] - ego_slack - field.sweep_slack_m(i) <= upper + cf::geometry::tolerance::kCoincident_m ? 1 : 0;
  mask[best] = 1;
  return true;
}

class ClearanceRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kClearance; }

  RuleResult check(const CheckContext& ctx) const override {
    const double thr = ctx.thresholds.clearance.min_clearance_m;
    RuleResult r = detail::make_result(name(), thr, "m");
    const SceneContext& geo = ctx.geo;
    if (geo.agents().empty()) {
      r.detail = "no agents";
      return r;
    }
    const auto ego_windows = ego_window_aabbs(ctx.rollout, geo);
    std::vector<char> dyn_mask, stat_mask;
    const bool dyn_any = broad_phase(ctx.rollout, ego_windows, geo, true, dyn_mask);
    const bool stat_any = broad_phase(ctx.rollout, ego_windows, geo, false, stat_mask);
    const ClearanceResult dyn = dyn_any ? geo.dynamic_field().clearance(ctx.rollout, &dyn_mask) : ClearanceResult{};
    const ClearanceResult stat = stat_any ? geo.static_field().clearance(ctx.rollout, &stat_mask) : ClearanceResult{};
    r.measured = dyn.min_distance_m;
    std::optional<std::int64_t> contact_us;
    std::string contact_id;
    if (dyn.first_contact_us) {
      contact_us = dyn.first_contact_us;
      contact_id = geo.agents()[geo.dynamic_agent(static_cast<std::size_t>(dyn.contact_track))].id;
    }
    if (stat.first_contact_us && (!contact_us || *stat.first_contact_us < *contact_us)) {
      contact_us = stat.first_contact_us;
      contact_id = geo.agents()[geo.static_agent(static_cast<std::size_t>(stat.contact_track))].id;
    }
    if (contact_us) r.measured = 0.0;
    if (!contact_id.empty()) r.ids.push_back(contact_id);
    if (dyn.track >= 0) {
      const std::string& closest = geo.agents()[geo.dynamic_agent(static_cast<std::size_t>(dyn.track))].id;
      if (std::find(r.ids.begin(), r.ids.end(), closest) == r.ids.end()) r.ids.push_back(closest);
    }
    if (!detail::clearance_fails(r.measured, ctx.thresholds)) {
      r.verdict = Verdict::kPass;
      r.detail = dyn.track >= 0 ? "closest dynamic agent " + r.ids.front() : "no dynamic agents";
      return r;
    }
    r.verdict = Verdict::kFail;
    // First dense time the clearance drops below the threshold: the minimum over a rollout prefix is
    // monotone in the prefix length, so bisect on it.
    std::optional<std::int64_t> first = contact_us;
    if (dyn.min_distance_m < thr) {
      const std::size_t lo = geo.dynamic_field().first_prefix_below(ctx.rollout, thr, &dyn_mask);
      const std::int64_t t_dist = ctx.rollout.states[lo > 0 ? lo - 1 : ctx.rollout.states.size() - 1].t_us;
      if (!first || t_dist < *first) first = t_dist;
    }
    r.first_violation_us = first;
    r.detail = contact_us ? "contact with " + contact_id : "too close to " + r.ids.front();
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_clearance_rule(const ClearanceConfig&) { return std::make_shared<ClearanceRule>(); }

}  // namespace cf::rules
