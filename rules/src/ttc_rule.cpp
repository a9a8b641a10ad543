// safety.ttc (Algorithm 1 line 10, "TTC < 1.50 s"): at every rollout sample (0.5 s) where the ego moves, the ego
// box is projected forward at constant velocity in steps of thresholds.ttc.step_s up to
// thresholds.ttc.projection_horizon_s and compared with each relevant agent; the first overlap time is the TTC,
// the minimum over samples and agents must be >= min_ttc_s. How the agent moves in the projection:
// - ttc.logged_agents = 1 (default, NAVSIM's TTC): an agent on its log is at its logged box at t + delta
//   (cf::geometry::time_to_collision_along; constant velocity past the end of its track); a reactive follower
//   (reactive.hpp) is projected at constant velocity from its reactive state at t;
// - ttc.logged_agents = 0 (nuPlan's TTC): every agent projected at constant velocity from its state at t
//   (cf::geometry::time_to_collision).
// Relevant agents: all, except an agent BEHIND the ego (ego-frame x < 0) in the ego's own lane (a lane
// containing the ego centre at t0 that is not a lane the candidate moves into, continued along successors and
// predecessors for kOwnLaneChain_m: the same physical lane across lane seams). Lanes the candidate moves
// into (intent.target_lane_id and every lane the rollout samples enter) keep vehicles approaching from behind.
// No TTC is taken at a sample where the ego stands (|v| <= ttc.stationary_speed_mps): a standing ego drives
// into no one.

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

// The lanes that make an agent behind the ego irrelevant: those containing the ego centre at t0 that the
// candidate does not move into, continued along lane topology (the same physical lane across seams).
struct OwnLanes {
  std::vector<std::size_t> lanes;
  bool ego_in_no_lane = false;  ///< then "own lane" is the ego's corridor
};

OwnLanes own_lanes(const CheckContext& ctx, std::vector<std::size_t>& tmp) {
  const SceneContext& geo = ctx.geo;
  const auto& states = ctx.rollout.states;
  std::vector<std::size_t> origin = detail::state_lanes(ctx, 0, tmp), entered;
  if (ctx.intent.target_lane_id)
    if (const auto li = geo.lane_by_id(*ctx.intent.target_lane_id)) entered.push_back(*li);
  for (std::size_t k = 0; k < states.size(); ++k)
    for (const std::size_t li : detail::state_lanes(ctx, k, tmp))
      if (std::find(origin.begin(), origin.end(), li) == origin.end()) entered.push_back(li);
  const auto not_entered = [&](std::size_t li) {
    return std::find(entered.begin(), entered.end(), li) == entered.end();
  };
  OwnLanes out;
  out.ego_in_no_lane = origin.empty();
  for (const std::size_t li : origin)
    if (not_entered(li)) out.lanes.push_back(li);
  if (!out.lanes.empty()) {
    const std::vector<std::size_t> chain = geo.lane_chain(out.lanes, detail::kOwnLaneChain_m);
    out.lanes.clear();
    for (const std::size_t li : chain)
      if (not_entered(li)) out.lanes.push_back(li);
  }
  return out;
}

// own_lanes, computed when first asked for (only an agent behind the ego needs it).
class LazyOwnLanes {
 public:
  explicit LazyOwnLanes(const CheckContext& ctx) : ctx_(ctx) {}
  const OwnLanes& get(std::vector<std::size_t>& tmp) {
    if (!value_) value_ = own_lanes(ctx_, tmp);
    return *value_;
  }

 private:
  const CheckContext& ctx_;
  std::optional<OwnLanes> value_;
};

// An agent box behind the ego state (negative ego-frame x of its centre) in the ego's own lane never counts.
bool behind_in_own_lane(const SceneContext& geo, LazyOwnLanes& lazy, const OrientedBox& e, const Eigen::Vector2d& ex,
                        const OrientedBox& b, std::vector<std::size_t>& tmp) {
  const Eigen::Vector2d rel = b.center - e.center;
  if (rel.dot(ex) >= 0) return false;
  const OwnLanes& own = lazy.get(tmp);
  if (own.ego_in_no_lane) {
    const Eigen::Vector2d ey(-ex.y(), ex.x());
    return std::abs(rel.dot(ey)) <= e.half_width_m + b.half_width_m;
  }
  geo.lanes_at(b.center, tmp);
  for (const std::size_t li : tmp)
    if (std::find(own.lanes.begin(), own.lanes.end(), li) != own.lanes.end()) return true;
  return false;
}

// The running minimum over samples and agents, the agent that first reached it and the first failing sample.
struct TtcMinimum {
  double best = detail::kInf;
  int agent = -1;
  std::optional<std::int64_t> first;
  void add(double ttc, std::size_t i, std::int64_t t_us, const Thresholds& t) {
    if (ttc < best) {
      best = ttc;
      agent = static_cast<int>(i);
    }
    if (detail::ttc_fails(ttc, t) && !first) first = t_us;
  }
};

// Each agent's track for this candidate: its reactive one where it has one, else its log.
struct CandidateTracks {
  std::vector<const cf::geometry::BoxTrack*> track;
  std::vector<char> reactive;
  explicit CandidateTracks(const CheckContext& ctx) {
    const std::size_t n = ctx.geo.agents().size();
    track.resize(n);
    reactive.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const ReactiveTrack* rt = ctx.overlay ? ctx.overlay->find(i) : nullptr;
      track[i] = rt ? &rt->track : &ctx.geo.agent_track(i);
      reactive[i] = rt != nullptr;
    }
  }
};

// An agent projected at constant velocity from its state at dense state k of its track (nuPlan's TTC), or
// nullopt when the projections never overlap or relevant() (asked only of agents the broad phase keeps) says the
// agent does not count. `row` is the scene's table at k (nullptr: read the track).
template <class Relevant>
std::optional<double> constant_velocity_pair(const TtcConfig& tc, const OrientedBox& e, const Eigen::Vector2d& ve,
                                             double re, const cf::geometry::BoxTrack& track, const AgentSampleRow* row,
                                             std::size_t i, std::size_t k, const Relevant& relevant) {
  // The agent's centre, velocity and bounding radius at k: from the table, else from its track.
  Eigen::Vector2d cb, vb;
  double rb;
  const OrientedBox& b = track.boxes[std::min(k, track.boxes.size() - 1)];
  if (row != nullptr) {
    cb = {row->cx[i], row->cy[i]};
    vb = {row->vx[i], row->vy[i]};
    rb = row->radius[i];
  } else {
    cb = b.center;
    vb = track.velocity_mps[std::min(k, track.velocity_mps.size() - 1)];
    rb = std::hypot(b.half_length_m, b.half_width_m);
  }
  const Eigen::Vector2d rel = cb - e.center;
  // Cheap broad phase first. The relative centre moves along the segment rel + [0, horizon] (vb - ve): where the
  // segment's bounding box misses the square of half side re + rb by more than any rounding, so does the segment
  // the disk, and the closest approach exceeds re + rb (the test after it would skip the agent too).
  const Eigen::Vector2d end = rel + tc.projection_horizon_s * (vb - ve);
  const double reach = (re + rb) * (1.0 + 1e-9) + 1e-9;
  if (std::min(rel.x(), end.x()) > reach || std::max(rel.x(), end.x()) < -reach ||
      std::min(rel.y(), end.y()) > reach || std::max(rel.y(), end.y()) < -reach)
    return std::nullopt;
  if (closest_approach(rel, vb - ve, tc.projection_horizon_s) > re + rb) return std::nullopt;
  if (!relevant()) return std::nullopt;
  return cf::geometry::time_to_collision(e, ve, b, vb, tc.projection_horizon_s, tc.step_s);
}

// The ego at one rollout sample where TTC is taken: its box, heading axis, velocity along it, bounding radius and
// dense-state index. nullopt for a state that is not a sample time or where the ego stands (a standing ego
// drives into no one).
struct SampleEgo {
  std::int64_t t_us;
  const OrientedBox* box;
  Eigen::Vector2d ex, ve;
  double radius;
  std::size_t k;
};
std::optional<SampleEgo> sample_ego(const cf::geometry::RolloutState& s, const SceneContext& geo, const TtcConfig& tc) {
  if (s.t_us % geo.sample_us() != 0) return std::nullopt;
  if (std::abs(s.speed_mps) <= tc.stationary_speed_mps) return std::nullopt;
  const auto [ce, se] = cf::geometry::cos_sin(s.box.yaw_rad);
  const Eigen::Vector2d ex(ce, se);
  return SampleEgo{s.t_us, &s.box, ex, s.speed_mps * ex, std::hypot(s.box.half_length_m, s.box.half_width_m),
                   detail::track_index(s.t_us, geo.substep_us())};
}

// Calls f(SampleEgo) at every sample where TTC is taken, in time order.
template <class F>
void for_each_ttc_sample(const CheckContext& ctx, const F& f) {
  for (const auto& s : ctx.rollout.states)
    if (const auto se = sample_ego(s, ctx.geo, ctx.thresholds.ttc)) f(*se);
}

// nuPlan's form (ttc.logged_agents = 0): at each sample both boxes are projected at constant velocity, the
// agent from its state (heading, speed) at that sample.
void constant_velocity_ttc(const CheckContext& ctx, LazyOwnLanes& own, TtcMinimum& m) {
  const auto& tc = ctx.thresholds.ttc;
  const SceneContext& geo = ctx.geo;
  const CandidateTracks tracks(ctx);
  std::vector<std::size_t> tmp;
  for_each_ttc_sample(ctx, [&](const SampleEgo& se) {
    const OrientedBox& e = *se.box;  // (not a structured binding: clang 14 cannot capture those in lambdas)
    const Eigen::Vector2d &ex = se.ex, &ve = se.ve;
    const AgentSampleRow* row = geo.agent_sample_row(se.k);
    for (std::size_t i = 0; i < tracks.track.size(); ++i) {
      const auto& track = *tracks.track[i];
      const auto relevant = [&] {
        return !behind_in_own_lane(geo, own, e, ex, track.boxes[std::min(se.k, track.boxes.size() - 1)], tmp);
      };
      const auto ttc =
          constant_velocity_pair(tc, e, ve, se.radius, track, tracks.reactive[i] ? nullptr : row, i, se.k, relevant);
      if (ttc) m.add(*ttc, i, se.t_us, ctx.thresholds);
    }
  });
}

// NAVSIM's form (ttc.logged_agents = 1, the default): at each sample the ego box is projected at constant
// velocity, and each agent on its log is where the log puts it at the same time (past the log's end at constant
// velocity from its last state); a reactive follower is projected at constant velocity from its reactive state.
void logged_track_ttc(const CheckContext& ctx, LazyOwnLanes& own, TtcMinimum& m) {
  const auto& tc = ctx.thresholds.ttc;
  const SceneContext& geo = ctx.geo;
  const CandidateTracks tracks(ctx);
  const auto step_us = static_cast<std::int64_t>(std::llround(tc.step_s * 1e6));
  // The window broad phase holds where every projection time is a dense state (interpolated boxes may turn
  // out of their states' boxes).
  const bool on_grid = step_us > 0 && step_us % geo.substep_us() == 0;
  std::vector<std::size_t> tmp, near;
  for_each_ttc_sample(ctx, [&](const SampleEgo& se) {
    const OrientedBox& e = *se.box;  // (not a structured binding: clang 14 cannot capture those in lambdas)
    const Eigen::Vector2d &ex = se.ex, &ve = se.ve;
    // Only steps before the minimum so far can lower it (and every failing one is below it while none failed).
    const double reach_s = std::min(tc.projection_horizon_s, m.best);
    OrientedBox e_end = e;
    e_end.center += ve * reach_s;
    Aabb ego_span = aabb_of(e);
    ego_span.expand(aabb_of(e_end));
    // 1e-5 m: far above the rounding of the boxes' corners, so a skipped agent cannot touch the ego.
    ego_span.min -= Eigen::Vector2d::Constant(1e-5);
    ego_span.max += Eigen::Vector2d::Constant(1e-5);
    // The scene's table holds each logged agent's bounding box over the whole projection from this sample.
    const AgentSampleRow* row = on_grid ? geo.agent_sample_row(se.k) : nullptr;
    // The agents that may meet the projection, in index order: the reactive ones and the logged ones whose span
    // meets the ego's (one pass over the table's arrays).
    near.clear();
    const std::size_t n = tracks.track.size();
    if (row == nullptr) {
      for (std::size_t i = 0; i < n; ++i) near.push_back(i);
    } else {
      const double *x0 = row->span_min_x.data(), *x1 = row->span_max_x.data(), *y0 = row->span_min_y.data(),
                   *y1 = row->span_max_y.data();
      const double ex0 = ego_span.min.x(), ex1 = ego_span.max.x(), ey0 = ego_span.min.y(), ey1 = ego_span.max.y();
      for (std::size_t i = 0; i < n; ++i)
        if (tracks.reactive[i] || !(x0[i] > ex1 || x1[i] < ex0 || y0[i] > ey1 || y1[i] < ey0)) near.push_back(i);
    }
    for (const std::size_t i : near) {
      const auto& track = *tracks.track[i];
      const auto relevant = [&] {
        return !behind_in_own_lane(geo, own, e, ex, cf::geometry::box_on_track(track, se.t_us, geo.substep_us()), tmp);
      };
      std::optional<double> ttc;
      if (tracks.reactive[i]) {
        // A follower the candidate makes react: its reaction is what the TTC measures the time for, so it is
        // projected from its reactive state at the sample (its reactive future is judged by
        // safety.follower_braking and safety.clearance).
        ttc = constant_velocity_pair(tc, e, ve, se.radius, track, nullptr, i, se.k, relevant);
      } else {
        if (!relevant()) continue;
        ttc = cf::geometry::time_to_collision_along(e, ve, track, se.t_us, geo.substep_us(), tc.projection_horizon_s,
                                                    tc.step_s, m.best);
      }
      if (!ttc) continue;
      m.add(*ttc, i, se.t_us, ctx.thresholds);
    }
  });
}

class TtcRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kTtc; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), ctx.thresholds.ttc.min_ttc_s, "s");
    const SceneContext& geo = ctx.geo;
    if (geo.agents().empty()) {
      r.detail = "no agents";
      return r;
    }
    LazyOwnLanes own(ctx);
    TtcMinimum m;
    if (ctx.thresholds.ttc.logged_agents)
      logged_track_ttc(ctx, own, m);
    else
      constant_velocity_ttc(ctx, own, m);
    r.measured = m.best;
    if (m.agent >= 0) r.ids.push_back(geo.agents()[static_cast<std::size_t>(m.agent)].id);
    if (detail::ttc_fails(m.best, ctx.thresholds)) {
      r.verdict = Verdict::kFail;
      r.first_violation_us = m.first;
      r.detail = "predicted collision with " + r.ids.front();
    } else {
      r.verdict = Verdict::kPass;
      r.detail = m.agent >= 0 ? "closest predicted collision with " + r.ids.front() : "no predicted collision";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_ttc_rule(const TtcConfig&) { return std::make_shared<TtcRule>(); }

}  // namespace cf::rules
