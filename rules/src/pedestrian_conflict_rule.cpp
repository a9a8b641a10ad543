// vru.pedestrian_conflict (Algorithm 1 line 25, "a pedestrian/cyclist conflict zone intersects the rollout
// and ego speed exceeds 0.50 m/s"). Conflict zones (SceneContext::vru_zones): the occupied part of every
// crosswalk a pedestrian or cyclist box touches within the horizon (the crosswalk within crosswalk_buffer_m of
// its boxes while on it), and the swept path (hull per 0.5 s interval) of every moving, crossing
// pedestrian/cyclist; each active from time_buffer_s before the VRU is there until time_buffer_s after.
// Measured: the maximum |ego speed| over the dense states whose footprint intersects an active zone (0 when none
// does); fails when measured > max_speed_mps. Not applicable when the scene has no conflict zone.

#include <algorithm>
#include <cmath>

#include "cf/geometry/polygon.hpp"
#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

class PedestrianConflictRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kPedestrianConflict; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), ctx.thresholds.pedestrian_conflict.max_speed_mps, "m/s");
    const auto& zones = ctx.geo.vru_zones();
    if (zones.empty()) {
      r.detail = "no pedestrian/cyclist conflict zone";
      return r;
    }
    const Aabb ra = detail::rollout_aabb(ctx.rollout);
    std::vector<std::size_t> near;
    for (std::size_t i = 0; i < zones.size(); ++i)
      if (ra.distance(zones[i].box) <= 0) near.push_back(i);
    double vmax = 0.0;
    bool entered = false;
    std::string worst;
    for (const auto& s : ctx.rollout.states) {
      const Aabb sb = aabb_of(s.box);
      for (const std::size_t i : near) {
        if (s.t_us < zones[i].t_from_us || s.t_us > zones[i].t_to_us) continue;  // the VRU is not there then
        if (sb.distance(zones[i].box) > 0 || !cf::geometry::intersects(s.box, zones[i].polygon)) continue;
        const double v = std::abs(s.speed_mps);
        if (!entered || v > vmax) {
          vmax = v;
          worst = zones[i].agent_id;
        }
        entered = true;
        if (detail::pedestrian_fails(v, ctx.thresholds) && !r.first_violation_us) {
          r.first_violation_us = s.t_us;
          if (std::find(r.ids.begin(), r.ids.end(), zones[i].agent_id) == r.ids.end()) r.ids.push_back(zones[i].agent_id);
        }
      }
    }
    r.measured = vmax;
    if (!worst.empty() && std::find(r.ids.begin(), r.ids.end(), worst) == r.ids.end()) r.ids.push_back(worst);
    r.verdict = detail::pedestrian_fails(vmax, ctx.thresholds) ? Verdict::kFail : Verdict::kPass;
    r.detail = entered ? "enters the conflict zone of " + worst : "no conflict zone entered";
    if (r.verdict == Verdict::kPass) r.first_violation_us.reset();
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_pedestrian_conflict_rule(const PedestrianConflictConfig&) {
  return std::make_shared<PedestrianConflictRule>();
}

}  // namespace cf::rules
