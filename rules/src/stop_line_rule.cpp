// traffic.stop_line (Algorithm 1 line 19, "crosses a red-light or stop-line boundary without stopping at
// least 1.0 m before the line"). For each signal-controlled or stop-sign stop line on the ego's approach:
//   g(t) = gap of the ego's front edge before the line along the approach direction: the minimum over every
//          point of the edge, both bumper corners included (negative once a point is across), in continuous
//          time: between the dense states the box moves as cf::geometry::interpolate_box (centre linear,
//          yaw on the shortest arc), the speed linearly;
//   stop required at t: signal red, unknown or off at t; yellow at t when, at the start of that yellow phase
//          (or when the line comes on the approach), the ego could stop before the line with at most
//          yellow_comfortable_decel_mps2 (v^2 / 2g <= a); a stop sign until the ego has come to a stop
//          (|v| <= stopped_speed_mps at a dense state) before it.
// Per maximal interval of required time the rule records (g at its start, exact minimum of g over it) as
// evidence; the interval fails when the gap shrank by more than tolerance::kStopLineForward_m during it to
// less than min_stop_distance_m (crossing included): an ego standing within the margin passes. Measured: the
// minimum of g over the required times (+inf when none). A line is on the approach once a dense state has
// some point of the front edge at or before it (max gap >= -1 um, tolerance::kOnBoundary_m), the front midpoint within its lateral extent
// (widened by half the ego width), the ego heading towards it, and (when the line lists lanes) the ego
// centre inside one of its lanes. It is tracked until the rollout ends, until the front point passes the line
// outside its lateral extent (the ego went by, not across), or until the whole front edge is across at a
// dense state when no stop is required (it left the line behind). Not applicable when no line is on the
// approach. Yield lines are not checked here.

#include <algorithm>
#include <cmath>

#include "cf/geometry/line_gap.hpp"
#include "cf/rules/registry.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace {

using cf::geometry::DirectedLine;
using cf::geometry::RolloutState;
using cf::scene::SignalState;
using cf::scene::StopControl;

/// A front edge within this of the line is on it (boundary-inclusive in any frame).
constexpr double kOnLine_m = cf::geometry::tolerance::kOnBoundary_m;

struct Interval {
  std::int64_t t0, t1;  // closed, microseconds
};

/// One required interval's outcome.
struct Record {
  std::size_t line = 0;  // into geo.stop_lines()
  double start_gap = 0.0;  // the gap the ego can keep: keepable_gap() of the gap and speed at the start
  double min_gap = 0.0;
  std::optional<std::int64_t> first_violation_us;
};

/// Per dense state: front-edge gaps and the approach tests.
struct StateFacts {
  std::vector<double> gmin, gmax, mid;
  std::vector<char> lat, aligned, in_lane;
};

StateFacts state_facts(const CheckContext& ctx, const StopLineGeo& sl, const DirectedLine& dl) {
  const auto& states = ctx.rollout.states;
  const std::size_t n = states.size();
  StateFacts f;
  f.gmin.resize(n);
  f.gmax.resize(n);
  f.mid.resize(n);
  f.lat.resize(n);
  f.aligned.resize(n);
  f.in_lane.resize(n);
  const Eigen::Vector2d u = (sl.b - sl.a).normalized();
  const double len = (sl.b - sl.a).norm();
  std::vector<std::size_t> tmp;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& box = states[k].box;
    const auto g = cf::geometry::front_edge_gap(box, dl);
    f.gmin[k] = g.min_m;
    f.gmax[k] = g.max_m;
    const Eigen::Vector2d fp = detail::front_point(box);
    f.mid[k] = (sl.a - fp).dot(sl.approach_dir);
    const double l = (fp - sl.a).dot(u);
    f.lat[k] = l >= -box.half_width_m && l <= len + box.half_width_m;
    const auto [c, s] = cf::geometry::cos_sin(box.yaw_rad);
    f.aligned[k] = Eigen::Vector2d(c, s).dot(sl.approach_dir) > 0;
    bool inl = sl.lane_geo.empty();
    if (!inl)
      for (const std::size_t li : detail::state_lanes(ctx, k, tmp))
        inl = inl || std::binary_search(sl.lane_geo.begin(), sl.lane_geo.end(), li);
    f.in_lane[k] = inl;
  }
  return f;
}

/// The times in [t_lo, t_hi] at which a stop is required, as maximal closed intervals in time order.
std::vector<Interval> required_intervals(const CheckContext& ctx, const cf::scene::StopLine& line,
                                         const StateFacts& f, const DirectedLine& dl, std::size_t k0,
                                         std::size_t k_hi) {
  const auto& sc = ctx.thresholds.stop_line;
  const auto& states = ctx.rollout.states;
  const std::int64_t t_lo = states[k0].t_us, t_hi = states[k_hi].t_us;
  std::vector<Interval> out;
  auto add = [&](std::int64_t a, std::int64_t b) {
    if (!out.empty() && out.back().t1 >= a) out.back().t1 = std::max(out.back().t1, b);
    else out.push_back({a, b});
  };
  if (line.control == StopControl::kStopSign) {
    std::int64_t t_stop = t_hi;
    for (std::size_t k = k0; k <= k_hi; ++k)
      if (std::abs(states[k].speed_mps) <= sc.stopped_speed_mps && f.gmax[k] > 0) {
        t_stop = states[k].t_us;
        break;
      }
    add(t_lo, t_stop);
    return out;
  }
  const cf::scene::Signal* sig = line.signal_id ? ctx.scene.map.find_signal(*line.signal_id) : nullptr;
  // Pieces of constant state: [t_lo, first phase change), ..., [last change, t_hi].
  std::vector<std::int64_t> cuts{t_lo};
  if (sig)
    for (const auto& ph : sig->states)
      if (ph.t_us > t_lo && ph.t_us < t_hi) cuts.push_back(ph.t_us);
  cuts.push_back(t_hi);
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const std::int64_t a = cuts[i], b = cuts[i + 1];
    const SignalState st = sig ? sig->state_at(a) : SignalState::kUnknown;
    bool required = true;  // red, and conservatively unknown / off
    if (st == SignalState::kGreen) {
      required = false;
    } else if (st == SignalState::kYellow) {
      // Start of this yellow phase (not before the line came on the approach): could the ego stop there?
      std::int64_t t_y = t_lo;
      for (const auto& ph : sig->states)
        if (ph.t_us <= a) t_y = std::max(t_lo, ph.t_us);
      const RolloutState s = cf::geometry::state_at(ctx.rollout, t_y);
      const double g = cf::geometry::front_edge_gap(s.box, dl).min_m;
      const double v = std::abs(s.speed_mps);
      required = g > 0 && v * v <= 2.0 * sc.yellow_comfortable_decel_mps2 * g;
    }
    if (required) add(a, b);
  }
  return out;
}

/// Gap of the front edge at time t, and its exact minimum over [a, b] within one dense interval.
double gap_at(const CheckContext& ctx, const DirectedLine& dl, std::int64_t t) {
  return cf::geometry::front_edge_gap(cf::geometry::state_at(ctx.rollout, t).box, dl).min_m;
}
double min_gap_piece(const CheckContext& ctx, const DirectedLine& dl, std::size_t k, std::int64_t a, std::int64_t b) {
  const auto& st = ctx.rollout.states;
  if (k + 1 >= st.size()) return st[k].t_us == a ? cf::geometry::front_edge_gap(st[k].box, dl).min_m : gap_at(ctx, dl, a);
  const double span = static_cast<double>(st[k + 1].t_us - st[k].t_us);
  const double f0 = static_cast<double>(a - st[k].t_us) / span, f1 = static_cast<double>(b - st[k].t_us) / span;
  return cf::geometry::min_front_edge_gap(st[k].box, st[k + 1].box, f0, f1, dl);
}

/// The gap an ego at gap g0 (m) and speed v0 (m/s) can still keep when a stop becomes required: g0 less its
/// stopping distance v0^2 / (2 b) at b = stop_line.stopping_decel_mps2, not below 0 (the line itself); g0 when
/// it is already across. A stop the ego cannot make before the margin is not held against it; crossing is.
double keepable_gap(double g0, double v0, const Thresholds& t) {
  if (g0 < 0.0) return g0;
  const double b = t.stop_line.stopping_decel_mps2;
  const double v = std::max(0.0, v0);
  return std::max(0.0, g0 - v * v / (2.0 * b));
}

/// Evaluates one required interval: keepable start gap, exact minimum, and (when it fails) the first dense time by
/// which the violation has begun.
Record evaluate(const CheckContext& ctx, const DirectedLine& dl, std::size_t line, const Interval& iv) {
  const auto& st = ctx.rollout.states;
  const std::int64_t dt = ctx.rollout.substep_us;
  Record rec;
  rec.line = line;
  const double g0 = gap_at(ctx, dl, iv.t0);
  rec.start_gap = keepable_gap(g0, cf::geometry::state_at(ctx.rollout, iv.t0).speed_mps, ctx.thresholds);
  rec.min_gap = g0;
  const double level = std::min(ctx.thresholds.stop_line.min_stop_distance_m,
                                rec.start_gap - cf::geometry::tolerance::kStopLineForward_m);
  std::size_t k = static_cast<std::size_t>((iv.t0 - st.front().t_us) / dt);
  for (std::int64_t a = iv.t0; k < st.size(); ++k) {
    const std::int64_t b = k + 1 < st.size() ? std::min(iv.t1, st[k + 1].t_us) : a;
    const double m = min_gap_piece(ctx, dl, k, a, b);
    rec.min_gap = std::min(rec.min_gap, m);
    if (m < level && !rec.first_violation_us) {
      // Reported on the dense grid: a when the violation holds at that dense state already, else the next
      // dense time (the violation begins inside the interval).
      const bool at_a = a == st[k].t_us && gap_at(ctx, dl, a) < level;
      rec.first_violation_us = at_a || k + 1 >= st.size() ? a : st[k + 1].t_us;
    }
    if (b >= iv.t1) break;
    a = b;
  }
  if (!detail::stop_interval_fails({rec.start_gap, rec.min_gap}, ctx.thresholds)) rec.first_violation_us.reset();
  return rec;
}

class StopLineRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kStopLine; }

  RuleResult check(const CheckContext& ctx) const override {
    const auto& sc = ctx.thresholds.stop_line;
    RuleResult r = detail::make_result(name(), sc.min_stop_distance_m, "m");
    const auto& states = ctx.rollout.states;
    const auto& lines = ctx.geo.stop_lines();
    const std::size_t n = states.size();
    std::optional<std::size_t> first_relevant;
    std::vector<Record> recs;
    for (std::size_t li = 0; li < lines.size(); ++li) {
      const auto& sl = lines[li];
      const auto& line = ctx.scene.map.stop_lines[sl.stop_line_index];
      if (line.control == StopControl::kYield) continue;
      const DirectedLine dl{sl.a, sl.approach_dir};
      const StateFacts f = state_facts(ctx, sl, dl);
      std::size_t k0 = n;
      for (std::size_t k = 0; k < n && k0 == n; ++k)
        if (f.gmax[k] >= -kOnLine_m && f.lat[k] && f.aligned[k] && f.in_lane[k]) k0 = k;
      if (k0 == n) continue;
      if (!first_relevant) first_relevant = li;
      std::size_t k_hi = n - 1;  // last tracked dense state (inclusive)
      for (std::size_t k = k0 + 1; k < n; ++k)
        if (f.mid[k] <= 0 && f.mid[k - 1] > 0 && !f.lat[k] && !f.lat[k - 1]) {
          k_hi = k - 1;  // passed beside the line
          break;
        }
      std::vector<Interval> req = required_intervals(ctx, line, f, dl, k0, k_hi);
      // Left behind: the whole front edge across at a dense state when no stop is required there.
      for (std::size_t k = k0 + 1; k <= k_hi; ++k) {
        if (!(f.gmax[k] < -kOnLine_m)) continue;
        const std::int64_t t = states[k].t_us;
        const bool required = std::any_of(req.begin(), req.end(), [&](const Interval& iv) { return iv.t0 <= t && t <= iv.t1; });
        if (required) continue;
        k_hi = k;
        std::erase_if(req, [&](const Interval& iv) { return iv.t0 > t; });
        break;
      }
      for (const Interval& iv : req) {
        if (cf::geometry::front_edge_gap(cf::geometry::state_at(ctx.rollout, iv.t0).box, dl).max_m < -kOnLine_m)
          continue;  // already across
        recs.push_back(evaluate(ctx, dl, li, iv));
      }
    }
    if (!first_relevant) {
      r.detail = "no stop line on the approach";
      return r;
    }
    return summarise(ctx, recs, *first_relevant, r);
  }

 private:
  static RuleResult summarise(const CheckContext& ctx, const std::vector<Record>& recs, std::size_t first_relevant,
                              RuleResult r) {
    const auto& lines = ctx.geo.stop_lines();
    double best = detail::kInf;
    const Record* shown = nullptr;       // the failing record with the smallest gap, else the smallest gap
    bool shown_fails = false;
    for (const Record& rec : recs) {
      r.evidence.emplace_back(rec.start_gap, rec.min_gap);
      best = std::min(best, rec.min_gap);
      const bool fails = detail::stop_interval_fails({rec.start_gap, rec.min_gap}, ctx.thresholds);
      if (!shown || (fails && !shown_fails) || (fails == shown_fails && rec.min_gap < shown->min_gap)) {
        shown = &rec;
        shown_fails = fails;
      }
      if (rec.first_violation_us && (!r.first_violation_us || *rec.first_violation_us < *r.first_violation_us))
        r.first_violation_us = rec.first_violation_us;
    }
    r.measured = best;
    r.verdict = detail::stop_line_decide(best, r.evidence, ctx.thresholds);
    const auto& line = ctx.scene.map.stop_lines[lines[shown ? shown->line : first_relevant].stop_line_index];
    r.ids.push_back(line.id);
    if (line.signal_id) r.ids.push_back(*line.signal_id);
    if (!shown) {
      r.detail = "no stop required";
      return r;
    }
    if (r.verdict == Verdict::kFail) {
      r.detail = std::string(shown->min_gap < 0 ? "crossed " : "stopped too close to ").append(line.id);
    } else {
      r.first_violation_us.reset();
      if (detail::stop_line_fails(shown->min_gap, ctx.thresholds))
        r.detail = "within the margin of " + line.id + " from the start of the stop, not moving forward";
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_stop_line_rule(const StopLineConfig&) { return std::make_shared<StopLineRule>(); }

}  // namespace cf::rules
