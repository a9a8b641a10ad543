// safety.ttc (Algorithm 1 line 10, "TTC < 1.50 s"): at every rollout sample (0.5 s), the ego box and each
// relevant agent box are projected forward at constant velocity along their headings in steps of
// thresholds.ttc.step_s up to thresholds.ttc.projection_horizon_s; the first overlap time is the TTC
// (cf::geometry::time_to_collision). The minimum over samples and agents must be >= min_ttc_s.
// Relevant agents: all, except an agent BEHIND the ego (ego-frame x < 0) in the ego's own lane (a lane
// containing the ego centre at t0 that is not a lane the candidate moves into, continued along successors and
// predecessors for kOwnLaneChain_m: the same physical lane across lane seams). Lanes the candidate moves
// into (intent.target_lane_id and every lane the rollout samples enter) keep vehicles approaching from behind.
// No TTC is taken at a sample where the ego stands (|v| <= ttc.stationary_speed_mps): a standing ego drives
// into no one. Reactive followers (reactive.hpp) are projected from their per-candidate states.

#include <algorithm>
#include <cmath>

#include "cf/geometry/obstacles.hpp"
#include "cf/rules/reactive.hpp"
#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

using cf::geometry::OrientedBox;

// Closest approach of two discs moving at constant relative velocity within [0, horizon]: a conservative
// broad phase for the TTC projection (no overlap is possible when it exceeds the sum of the radii).
double closest_approach(const Eigen::Vector2d& p, const Eigen::Vector2d& v, double horizon_s) {
  const double vv = v.squaredNorm();
  double t = vv > 0 ? -p.dot(v) / vv : 0.0;
  t = std::clamp(t, 0.0, horizon_s);
  return (p + t * v).norm();
}

class TtcRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kTtc; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& tc = ctx.thresholds.ttc;
    RuleResult r = detail::make_result(name(), tc.min_ttc_s, "s");
    const SceneContext& geo = ctx.geo;
    if (geo.agents().empty()) {
      r.detail = "no agents";
      return r;
    }
    const auto& states = ctx.rollout.states;
    // Own lanes and lanes moved into.
    std::vector<std::size_t> origin, entered, tmp;
    origin = detail::state_lanes(ctx, 0, tmp);
    if (ctx.intent.target_lane_id)
      if (const auto li = geo.lane_by_id(*ctx.intent.target_lane_id)) entered.push_back(*li);
    for (std::size_t k = 0; k < states.size(); ++k) {
      for (const std::size_t li : detail::state_lanes(ctx, k, tmp))
        if (std::find(origin.begin(), origin.end(), li) == origin.end()) entered.push_back(li);
    }
    std::vector<std::size_t> own;
    for (const std::size_t li : origin)
      if (std::find(entered.begin(), entered.end(), li) == entered.end()) own.push_back(li);
    if (!own.empty()) {
      std::vector<std::size_t> chain = geo.lane_chain(own, detail::kOwnLaneChain_m);
      own.clear();
      for (const std::size_t li : chain)
        if (std::find(entered.begin(), entered.end(), li) == entered.end()) own.push_back(li);
    }
    const bool ego_in_no_lane = origin.empty();

    double best = detail::kInf;
    int best_agent = -1;
    std::optional<std::int64_t> first;
    // Each agent's track for this candidate (its reactive one where it has one), looked up once. The others are
    // read from the scene's table of agent sample states (the same values as their tracks give).
    const std::size_t n_agents = geo.agents().size();
    std::vector<const cf::geometry::BoxTrack*> tracks(n_agents);
    std::vector<char> reactive(n_agents, 0);
    for (std::size_t i = 0; i < n_agents; ++i) {
      const ReactiveTrack* rt = ctx.overlay ? ctx.overlay->find(i) : nullptr;
      tracks[i] = rt ? &rt->track : &geo.agent_track(i);
      reactive[i] = rt != nullptr;
    }
    for (const auto& s : states) {
      if (s.t_us % geo.sample_us() != 0) continue;
      if (std::abs(s.speed_mps) <= tc.stationary_speed_mps) continue;  // a standing ego drives into no one
      const OrientedBox& e = s.box;
      const auto [ce, se] = cf::geometry::cos_sin(e.yaw_rad);
      const Eigen::Vector2d ex(ce, se);
      const Eigen::Vector2d ve = s.speed_mps * ex;
      const double re = std::hypot(e.half_length_m, e.half_width_m);
      const std::size_t k = detail::track_index(s.t_us, geo.substep_us());
      const AgentSampleRow* row = geo.agent_sample_row(k);
      for (std::size_t i = 0; i < n_agents; ++i) {
        // The agent's centre, velocity and bounding radius at k: from the table, else (a reactive track, or k
        // outside the table) from its track.
        Eigen::Vector2d cb, vb;
        double rb;
        if (row != nullptr && !reactive[i]) {
          cb = {row->cx[i], row->cy[i]};
          vb = {row->vx[i], row->vy[i]};
          rb = row->radius[i];
        } else {
          const auto& track = *tracks[i];
          const OrientedBox& b = track.boxes[std::min(k, track.boxes.size() - 1)];
          cb = b.center;
          vb = track.velocity_mps[std::min(k, track.velocity_mps.size() - 1)];
          rb = std::hypot(b.half_length_m, b.half_width_m);
        }
        const Eigen::Vector2d rel = cb - e.center;
        // Cheap broad phase first (the tests only skip the agent, so their order does not matter). The relative
        // centre moves along the segment rel + [0, horizon] (vb - ve): where the segment's bounding box misses the
        // square of half side re + rb by more than any rounding, so does the segment the disk, and the closest
        // approach exceeds re + rb (the test after it would skip the agent too).
        const Eigen::Vector2d end = rel + tc.projection_horizon_s * (vb - ve);
        const double reach = (re + rb) * (1.0 + 1e-9) + 1e-9;
        if (std::min(rel.x(), end.x()) > reach || std::max(rel.x(), end.x()) < -reach ||
            std::min(rel.y(), end.y()) > reach || std::max(rel.y(), end.y()) < -reach)
          continue;
        if (closest_approach(rel, vb - ve, tc.projection_horizon_s) > re + rb) continue;
        const auto& track = *tracks[i];
        const OrientedBox& b = track.boxes[std::min(k, track.boxes.size() - 1)];
        if (rel.dot(ex) < 0) {  // behind the ego: skip when in the ego's own lane
          bool in_own = false;
          if (ego_in_no_lane) {
            const Eigen::Vector2d ey(-ex.y(), ex.x());
            in_own = std::abs(rel.dot(ey)) <= e.half_width_m + b.half_width_m;
          } else {
            geo.lanes_at(b.center, tmp);
            for (const std::size_t li : tmp) in_own = in_own || std::find(own.begin(), own.end(), li) != own.end();
          }
          if (in_own) continue;
        }
        const auto ttc = cf::geometry::time_to_collision(e, ve, b, vb, tc.projection_horizon_s, tc.step_s);
        if (!ttc) continue;
        if (*ttc < best) {
          best = *ttc;
          best_agent = static_cast<int>(i);
        }
        if (detail::ttc_fails(*ttc, ctx.thresholds) && !first) first = s.t_us;
      }
    }
    r.measured = best;
    if (best_agent >= 0) r.ids.push_back(geo.agents()[static_cast<std::size_t>(best_agent)].id);
    if (detail::ttc_fails(best, ctx.thresholds)) {
      r.verdict = Verdict::kFail;
      r.first_violation_us = first;
      r.detail = "predicted collision with " + r.ids.front();
    } else {
      r.verdict = Verdict::kPass;
      r.detail = best_agent >= 0 ? "closest predicted collision with " + r.ids.front() : "no predicted collision";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_ttc_rule(const TtcConfig&) { return std::make_shared<TtcRule>(); }

}  // namespace cf::rules
