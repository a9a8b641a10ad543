// safety.clearance (Algorithm 1 line 10, "dynamic-object clearance < 0.50 m"): the minimum distance between
// the ego footprint and any vehicle, pedestrian or cyclist over the rollout (continuous time: at and between
// the dense states, ObstacleField::clearance) must be at least
// thresholds.clearance.min_clearance_m. A swept contact (overlap found between dense states) with ANY agent,
// static obstacles included, sets the measured clearance to 0, which always fails (the threshold is > 0).
// Reactive followers (reactive.hpp) are measured on their per-candidate tracks. Every contact is classified
// as nuPlan classifies collisions; stopped-ego and rear contacts with an agent replayed from its log (every
// agent under reactive.enabled = 0, the non-followers otherwise) are not the ego's fault, so those agents are
// left out and the check is repeated without them; a reactive follower's contact always counts.
// While the ego stands (|v| <= clearance.stationary_speed_mps at a dense state) the distance is not counted: an
// agent that passes a standing ego closer than the threshold is that agent's doing (as nuPlan does not count a
// collision with a stopped ego against it). Contacts count at every state; an interval with one moving end
// counts. An ego that stands throughout with no contact: not applicable.

#include <algorithm>
#include <cmath>

#include "cf/rules/reactive.hpp"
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

// What the broad phases need of the ego, computed once per check: its sample windows, their union and the
// corner arcs' slack between dense states (cf::geometry::sweep_slack_m).
struct EgoWindows {
  std::vector<Aabb> windows;
  Aabb all;
  double slack = 0.0;
};

EgoWindows ego_windows_of(const Rollout& r, const SceneContext& geo) {
  EgoWindows e;
  e.windows = ego_window_aabbs(r, geo);
  e.all = aabb_of(e.windows);
  e.slack = cf::geometry::sweep_slack_m(r);
  return e;
}

// Squared distance between two boxes from their axis gaps (0 when they overlap).
double gap2(const Aabb& a, const Aabb& o) {
  const double dx = std::max({0.0, o.min.x() - a.max.x(), a.min.x() - o.max.x()});
  const double dy = std::max({0.0, o.min.y() - a.max.y(), a.min.y() - o.max.y()});
  return dx * dx + dy * dy;
}

// min_j of the distances between the ego's and an agent's window j (inf without a common window). The window with
// the smallest squared gap goes first; a window whose squared gap exceeds lower^2 (1 + 1e-10) has a distance
// (hypot, within an ulp) above the current minimum, so skipping it cannot change the minimum (a plain minimum:
// the order does not matter). `gaps` is scratch.
double window_lower(const std::vector<Aabb>& ego_windows, const std::vector<Aabb>& w, std::vector<double>& gaps) {
  const std::size_t nw = std::min(w.size(), ego_windows.size());
  if (nw == 0) return detail::kInf;
  gaps.resize(nw);
  std::size_t jm = 0;
  for (std::size_t j = 0; j < nw; ++j) {
    gaps[j] = gap2(ego_windows[j], w[j]);
    if (gaps[j] < gaps[jm]) jm = j;
  }
  double li = ego_windows[jm].distance(w[jm]);
  double skip2 = li * li * (1.0 + 1e-10);
  for (std::size_t j = 0; j < nw; ++j) {
    if (j == jm || gaps[j] > skip2) continue;
    const double d = ego_windows[j].distance(w[j]);
    if (d < li) {
      li = d;
      skip2 = li * li * (1.0 + 1e-10);
    }
  }
  return li;
}

// The exact minimum over the (counted) dense states of the distance between the ego and `track`. A plain minimum
// does not depend on the visiting order, so the state with the smallest lower bound (centre distance minus both
// bounding radii) goes first, and states whose bound exceeds the minimum so far by more than any rounding are
// skipped: the value is exact.
double dense_upper(const Rollout& r, const cf::geometry::BoxTrack& track, std::int64_t substep_us,
                   const std::vector<char>* counted) {
  double upper = detail::kInf;
  constexpr double kPruneSlack_m = 1e-6;
  const std::size_t ns = r.states.size();
  std::vector<double> lb(ns);
  std::size_t k_first = 0;
  auto box_at = [&](std::size_t q) -> const cf::geometry::OrientedBox& {
    return track.boxes[std::min(detail::track_index(r.states[q].t_us, substep_us), track.boxes.size() - 1)];
  };
  auto counts = [&](std::size_t q) { return !counted || (*counted)[q] != 0; };
  for (std::size_t q = 0; q < ns; ++q) {
    const auto& e = r.states[q].box;
    const auto& b = box_at(q);
    // Bounding radii sqrt(hl^2 + hw^2) (within an ulp of the half diagonals; the slack covers that).
    const double re = std::sqrt(e.half_length_m * e.half_length_m + e.half_width_m * e.half_width_m);
    const double rb = std::sqrt(b.half_length_m * b.half_length_m + b.half_width_m * b.half_width_m);
    lb[q] = counts(q) ? (e.center - b.center).norm() - re - rb : detail::kInf;
    if (lb[q] < lb[k_first]) k_first = q;
  }
  if (ns > 0 && counts(k_first)) upper = std::min(upper, cf::geometry::distance(r.states[k_first].box, box_at(k_first)));
  for (std::size_t q = 0; q < ns; ++q) {
    if (q == k_first || !counts(q) || lb[q] > upper + kPruneSlack_m) continue;
    upper = std::min(upper, cf::geometry::distance(r.states[q].box, box_at(q)));
  }
  return upper;
}

// Exact broad phase for one field: lower bound a_i = min over sample windows of the window-AABB distance;
// upper bound U = the exact dense minimum distance to the track with the smallest a_i. Tracks with
// a_i > U can neither be the closest nor touch the ego, so they are masked out. Returns false when the
// field is empty.
//
// a_i is at least the distance between the unions of both window sets (they contain the windows): where that
// bound already exceeds the smallest a_i so far (or, for the mask, U plus the slacks) by more than any rounding,
// a_i is not computed. Only work is skipped: the best track and every mask entry are those of the exact a_i.
bool broad_phase(const Rollout& r, const EgoWindows& ego, const SceneContext& geo, bool dynamic,
                 const std::vector<char>& excluded, const std::vector<char>* counted, std::vector<char>& mask) {
  const auto& field = dynamic ? geo.dynamic_field() : geo.static_field();
  const std::size_t n = field.size();
  if (n == 0) return false;
  constexpr double kSkipSlack_m = 1e-6;  // far above the rounding of the distances compared
  std::vector<double> lower(n, detail::kInf), bound2(n, 0.0);
  std::vector<char> known(n, 0);  // lower[i] computed
  std::size_t best = n;
  auto agent_of = [&](std::size_t i) { return dynamic ? geo.dynamic_agent(i) : geo.static_agent(i); };
  std::vector<double> gaps;  // per window: gap2, computed once
  auto compute = [&](std::size_t i) {
    lower[i] = window_lower(ego.windows, geo.agent_window_aabbs(agent_of(i)), gaps);
    known[i] = 1;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (excluded[agent_of(i)]) continue;
    bound2[i] = gap2(ego.all, geo.agent_windows_union(agent_of(i)));
    if (best != n) {
      const double skip = lower[best] + kSkipSlack_m;
      if (bound2[i] > skip * skip) continue;  // a_i > a_best: neither the best nor one that changes it
    }
    compute(i);
    if (best == n || lower[i] < lower[best]) best = i;
  }
  if (best == n) return false;  // every track excluded
  const double upper = dense_upper(r, field.track(best), geo.substep_us(), counted);
  mask.assign(n, 0);
  // The slack absorbs rounding between the AABB and the exact box distance, and the corner arcs between dense
  // states (the continuous minimum may lie there, up to both sagittas outside the dense windows).
  const double limit = upper + cf::geometry::tolerance::kCoincident_m;
  for (std::size_t i = 0; i < n; ++i) {
    if (excluded[agent_of(i)]) continue;
    if (!known[i]) {
      const double lo = std::sqrt(bound2[i]) - kSkipSlack_m - ego.slack - field.sweep_slack_m(i);
      if (lo > limit) continue;  // a_i - the slacks > limit as well
      compute(i);
    }
    mask[i] = lower[i] - ego.slack - field.sweep_slack_m(i) <= limit ? 1 : 0;
  }
  mask[best] = 1;
  return true;
}

/// The agent's box at time t (cf::geometry::interpolate_box between the dense states around t, the motion model
/// of the swept test) and its speed there (linear between the dense speeds).
struct AgentAt {
  cf::geometry::OrientedBox box;
  double speed_mps = 0.0;
};
AgentAt track_at(const cf::geometry::BoxTrack& tr, std::int64_t t_us, std::int64_t substep_us) {
  const std::size_t k = std::min(detail::track_index(t_us, substep_us), tr.boxes.size() - 1);
  const std::size_t k1 = std::min(k + 1, tr.boxes.size() - 1);
  const double u = k1 == k ? 0.0 : static_cast<double>(t_us - static_cast<std::int64_t>(k) * substep_us) / static_cast<double>(substep_us);
  return {cf::geometry::interpolate_box(tr.boxes[k], tr.boxes[k1], u),
          (1.0 - u) * tr.velocity_mps[k].norm() + u * tr.velocity_mps[k1].norm()};
}

/// nuPlan's collision classes (nuplan-devkit, planning/metrics/utils/collision_utils.py): stopped ego, stopped
/// track, the other agent behind the ego's reference point (rear), the ego's front edge touching it (front),
/// otherwise lateral.
std::string contact_type(const CheckContext& ctx, const cf::geometry::BoxTrack& other, std::int64_t t_us) {
  const double stopped = ctx.thresholds.reactive.stopped_speed_mps;
  const cf::geometry::RolloutState e = cf::geometry::state_at(ctx.rollout, t_us);
  const AgentAt a = track_at(other, t_us, ctx.rollout.substep_us);
  if (std::abs(e.speed_mps) <= stopped) return "stopped_ego";
  if (a.speed_mps <= stopped) return "stopped_track";
  const Eigen::Vector2d ex = e.box.axis_x();
  const Eigen::Vector2d ref = e.box.center - ctx.scene.ego.footprint.ref_to_center_m * ex;
  if ((a.box.center - ref).dot(ex) < 0.0) return "active_rear";
  cf::geometry::OrientedBox front = e.box;  // the front edge as a box of zero length
  front.center = e.box.center + e.box.half_length_m * ex;
  front.half_length_m = 0.0;
  if (cf::geometry::overlaps(front, a.box)) return "active_front";
  return "active_lateral";
}

/// One evaluation of the clearance over the scene's logged tracks (less `excluded` and the reactive ones)
/// and the reactive tracks.
struct Evaluation {
  double min_distance_m = detail::kInf;
  int closest_agent = -1;  ///< into geo.agents(), dynamic agents only
  std::optional<std::int64_t> contact_us;
  int contact_agent = -1;
  std::vector<char> dyn_mask, stat_mask;
  bool dyn_any = false;
};

Evaluation evaluate(const CheckContext& ctx, const EgoWindows& ego, const std::vector<char>& excluded,
                    const std::vector<char>* counted) {
  const SceneContext& geo = ctx.geo;
  Evaluation ev;
  ev.dyn_any = broad_phase(ctx.rollout, ego, geo, true, excluded, counted, ev.dyn_mask);
  const bool stat_any = broad_phase(ctx.rollout, ego, geo, false, excluded, nullptr, ev.stat_mask);
  auto take = [&](const ClearanceResult& c, auto agent_of, bool dynamic) {
    if (dynamic && c.track >= 0 && c.min_distance_m < ev.min_distance_m) {
      ev.min_distance_m = c.min_distance_m;
      ev.closest_agent = static_cast<int>(agent_of(static_cast<std::size_t>(c.track)));
    }
    if (c.first_contact_us && (!ev.contact_us || *c.first_contact_us < *ev.contact_us)) {
      ev.contact_us = c.first_contact_us;
      ev.contact_agent = static_cast<int>(agent_of(static_cast<std::size_t>(c.contact_track)));
    }
  };
  if (ev.dyn_any) take(geo.dynamic_field().clearance(ctx.rollout, &ev.dyn_mask, counted), [&](std::size_t i) { return geo.dynamic_agent(i); }, true);
  if (const auto* field = ctx.overlay ? ctx.overlay->field() : nullptr) {
    const auto& tracks = ctx.overlay->tracks();
    take(field->clearance(ctx.rollout, nullptr, counted), [&](std::size_t i) { return tracks[i].agent; }, true);
  }
  if (stat_any) take(geo.static_field().clearance(ctx.rollout, &ev.stat_mask), [&](std::size_t i) { return geo.static_agent(i); }, false);
  return ev;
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
    const EgoWindows ego = ego_windows_of(ctx.rollout, geo);
    // Reactive followers are measured on their overlay tracks, not on their logs.
    std::vector<char> excluded(geo.agents().size(), 0);
    if (ctx.overlay)
      for (const auto& rt : ctx.overlay->tracks()) excluded[rt.agent] = 1;
    std::vector<RuleResult::Contact> ignored;
    // States at which the ego moves (null: all of them, the common case).
    std::vector<char> moving(ctx.rollout.states.size(), 1);
    std::size_t standing = 0;
    for (std::size_t k = 0; k < moving.size(); ++k)
      if (std::abs(ctx.rollout.states[k].speed_mps) <= ctx.thresholds.clearance.stationary_speed_mps) moving[k] = 0, ++standing;
    const std::vector<char>* counted = standing > 0 ? &moving : nullptr;
    Evaluation ev;
    for (;;) {
      ev = evaluate(ctx, ego, excluded, counted);
      if (!ev.contact_us) break;
      const auto ci = static_cast<std::size_t>(ev.contact_agent);
      const ReactiveTrack* rt = ctx.overlay ? ctx.overlay->find(ci) : nullptr;
      RuleResult::Contact c;
      c.agent_id = geo.agents()[ci].id;
      c.t_us = *ev.contact_us;
      c.type = contact_type(ctx, rt ? rt->track : geo.agent_track(ci), c.t_us);
      c.reactive = rt != nullptr;
      // nuPlan's at-fault rule for every agent replayed from its log (all of them under log replay): it does not
      // react to the counterfactual ego, so its contacts with a stopped ego or from behind are the log's doing.
      // A reactive follower's contact always counts: the ego braked harder than the follower could answer.
      c.at_fault = c.reactive || !(c.type == "stopped_ego" || c.type == "active_rear");
      if (c.at_fault) {
        r.contacts.push_back(std::move(c));
        break;
      }
      excluded[ci] = 1;  // not the ego's fault: leave this agent out and look again
      ignored.push_back(std::move(c));
    }
    for (auto& c : ignored) r.contacts.push_back(std::move(c));
    r.measured = ev.min_distance_m;
    std::string contact_id;
    if (ev.contact_us) {
      r.measured = 0.0;
      contact_id = geo.agents()[static_cast<std::size_t>(ev.contact_agent)].id;
      r.ids.push_back(contact_id);
    }
    if (ev.closest_agent >= 0) {
      const std::string& closest = geo.agents()[static_cast<std::size_t>(ev.closest_agent)].id;
      if (std::find(r.ids.begin(), r.ids.end(), closest) == r.ids.end()) r.ids.push_back(closest);
    }
    std::string ignored_text;
    for (const auto& c : r.contacts)
      if (!c.at_fault) ignored_text += "; ignored " + c.type + " contact with " + c.agent_id + " (logged motion)";
    if (standing == moving.size() && !ev.contact_us) {
      r.verdict = Verdict::kNotApplicable;
      r.measured = detail::kInf;
      r.detail = "the ego stands throughout (no clearance is counted while it stands)" + ignored_text;
      return r;
    }
    if (standing > 0) ignored_text += "; " + std::to_string(standing) + " standing state(s) not counted";
    if (!detail::clearance_fails(r.measured, ctx.thresholds)) {
      r.verdict = Verdict::kPass;
      r.detail = (ev.closest_agent >= 0 ? "closest dynamic agent " + r.ids.front() : std::string("no dynamic agents")) + ignored_text;
      return r;
    }
    r.verdict = Verdict::kFail;
    // First dense time the clearance drops below the threshold: the minimum over a rollout prefix is
    // monotone in the prefix length, so bisect on it (per field; the earliest wins). A minimum reached only
    // between the last dense states counts at the last state.
    std::optional<std::int64_t> first = ev.contact_us;
    auto first_below = [&](const cf::geometry::ObstacleField& field, const std::vector<char>* mask) {
      const std::size_t lo = field.first_prefix_below(ctx.rollout, thr, mask, counted);
      if (lo == 0) return;
      const std::int64_t t_dist = ctx.rollout.states[lo - 1].t_us;
      if (!first || t_dist < *first) first = t_dist;
    };
    if (ev.dyn_any) first_below(geo.dynamic_field(), &ev.dyn_mask);
    if (ctx.overlay && ctx.overlay->field()) first_below(*ctx.overlay->field(), nullptr);
    if (!first) first = ctx.rollout.states.back().t_us;
    r.first_violation_us = first;
    r.detail = (ev.contact_us ? "contact with " + contact_id + " (" + r.contacts.front().type +
                                    (r.contacts.front().reactive ? ", reactive follower" : "") + ")"
                              : "too close to " + r.ids.front()) +
               ignored_text;
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_clearance_rule(const ClearanceConfig&) { return std::make_shared<ClearanceRule>(); }

}  // namespace cf::rules
