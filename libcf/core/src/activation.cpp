#include "cf/core/activation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "cf/core/planner.hpp"

namespace cf::core {
namespace {

std::string f1(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << v;
  return os.str();
}

struct Decision {
  bool active = false;
  std::string why;
};
Decision yes(std::string why) { return {true, "active: " + why}; }
Decision no(std::string why) { return {false, "inactive: " + why}; }

std::string side_name(Side s) { return std::string(to_string(s)); }

/// Why a neighbour cannot be changed into (empty when reachable).
std::string unreachable_reason(const AdjacentLane& a, Side s) {
  if (!a.exists) return "no " + side_name(s) + " lane";
  if (!a.same_direction) return side_name(s) + " neighbour " + a.lane_id + " runs in the opposite direction";
  if (!a.is_driving) return side_name(s) + " neighbour " + a.lane_id + " is not a driving lane";
  if (!a.marking_crossable)
    return std::string(scene::to_string(a.marking)) + " marking toward " + side_name(s) + " neighbour " + a.lane_id;
  return "";
}

std::string neighbour_summary(const AdjacentLane& a, Side s) {
  std::string r = side_name(s) + " neighbour " + a.lane_id + " same direction, " + scene::to_string(a.marking) +
                  " marking, ";
  r += a.corridor_free ? "corridor free" : "corridor occupied by " + a.corridor_blocker.value_or("?");
  if (a.approaching_from_behind) r += ", " + *a.approaching_from_behind + " approaching from behind";
  return r;
}

bool painted_solid(const AdjacentLane& a) {
  return !a.marking_crossable && a.marking != scene::MarkingType::kRoadEdge && a.marking != scene::MarkingType::kNone;
}

/// What the rules of activation share: the cues, the options, and the facts several rules read.
struct Context {
  Context(const SceneCues& cues, const ActivationOptions& options) : c(cues), o(options) {}
  const SceneCues& c;
  const ActivationOptions& o;
  double v = 0.0;            ///< nominal speed
  double reach_turn = 0.0;   ///< turns within this distance are "upcoming"
  double reach_hold = 0.0;   ///< hold points within this distance are "ahead"
  bool moving = false;
  bool stop_line_ahead = false;  ///< a relevant stop line within reach_hold
  const Conflict* conflict = nullptr;  ///< the nearest conflict
  bool conflict_ahead = false;         ///< ... within reach_hold
  const Obstacle* obstacle = nullptr;  ///< the nearest obstacle in the ego lane
  double curve_cap = 1e9;    ///< speed the route curvature allows
  std::string blockers;      ///< why forward motion is not clear ("" when it is)
  bool forward_clear = false;
  const Turn* turn = nullptr;  ///< the next route turn within reach_turn
  std::string hold;          ///< the nearest hold point ("" when none)
};

Context make_context(const SceneCues& c, const ActivationOptions& o) {
  Context x(c, o);
  x.v = c.nominal_speed_mps;
  x.reach_turn = x.v * scene::us_to_seconds(c.options.horizon_us) + c.options.turn_reach_extra_m;
  x.reach_hold = x.v * o.stop_reach_time_s + 10.0;
  x.moving = c.ego_speed_mps >= o.moving_speed_mps;
  x.stop_line_ahead = c.stop_line_relevant() && c.stop_line->distance_m <= x.reach_hold;
  x.conflict = c.conflicts.empty() ? nullptr : &c.conflicts.front();
  x.conflict_ahead = x.conflict && x.conflict->distance_m <= x.reach_hold;
  x.obstacle = c.obstacles.empty() ? nullptr : &c.obstacles.front();
  const bool gap_free = c.front_gap_m >= x.v * o.free_time_gap_s + o.free_gap_extra_m;
  x.curve_cap = c.max_path_curvature_inv_m > 1e-4 ? std::sqrt(o.curve_lat_accel_mps2 / c.max_path_curvature_inv_m) : 1e9;
  auto add_blocker = [&](const std::string& b) { x.blockers += (x.blockers.empty() ? "" : ", ") + b; };
  if (x.stop_line_ahead) add_blocker("stop line " + c.stop_line->stop_line_id + " requires a stop");
  if (x.conflict_ahead) add_blocker(std::string(to_string(x.conflict->kind)) + " conflict with " + x.conflict->agent_id);
  if (!gap_free) add_blocker("front gap " + f1(c.front_gap_m) + " m");
  x.forward_clear = x.blockers.empty();
  x.turn = c.turns.empty() || c.turns.front().distance_m > x.reach_turn ? nullptr : &c.turns.front();
  // Hold point summary (stop, stop and wait, follow the route and wait).
  if (x.stop_line_ahead)
    x.hold = "stop line " + c.stop_line->stop_line_id + " (" + scene::to_string(c.stop_line->state_now) + ")";
  else if (x.conflict_ahead)
    x.hold = std::string(to_string(x.conflict->kind)) + " conflict with " + x.conflict->agent_id;
  else if (x.obstacle && x.obstacle->gap_m <= x.reach_hold)
    x.hold = "obstacle " + x.obstacle->agent_id;
  else if (c.leader && c.leader->stopped && c.leader->gap_m <= x.reach_hold)
    x.hold = "stopped leader " + c.leader->agent_id;
  return x;
}

const AdjacentLane& adjacent(const SceneCues& c, Side s) { return s == Side::kLeft ? c.left : c.right; }

// ---- Rule shapes several classes share.

Decision lane_change_into(const Context& x, Side s) {
  const AdjacentLane& a = adjacent(x.c, s);
  const std::string r = unreachable_reason(a, s);
  if (!r.empty()) return no(r);
  return yes(neighbour_summary(a, s));
}

Decision merge_into(const Context& x, Side s) {
  if (!x.c.lane_end_distance_m) return no("ego lane neither ends nor joins ahead");
  const AdjacentLane& a = adjacent(x.c, s);
  const std::string r = unreachable_reason(a, s);
  if (!r.empty()) return no(r);
  return yes("ego lane ends in " + f1(*x.c.lane_end_distance_m) + " m; " + neighbour_summary(a, s));
}

Decision bypass_on(const Context& x, Side s) {
  if (!x.obstacle) return no("no obstacle in the ego lane ahead");
  const bool free = s == Side::kLeft ? x.obstacle->left_bypass_free : x.obstacle->right_bypass_free;
  if (!free) return no(side_name(s) + " of obstacle " + x.obstacle->agent_id + " no free bypass band");
  return yes("obstacle " + x.obstacle->agent_id + " " + f1(x.obstacle->gap_m) + " m ahead, " + side_name(s) +
             " bypass band free");
}

Decision route_turn(const Context& x, const std::string& dir) {
  if (!x.turn) return no("no route turn within " + f1(x.reach_turn) + " m");
  if (x.turn->direction != dir) return no("the route turns " + x.turn->direction);
  return yes("route turns " + dir + " in " + f1(x.turn->distance_m) + " m" +
             (x.turn->lane_id ? " via " + *x.turn->lane_id : ""));
}

/// The left side's decision when active, else the right's when active (the side is then set), else the
/// left's reason.
Decision left_else_right(Decision (*rule)(const Context&, Side), const Context& x, std::optional<Side>& side) {
  Decision l = rule(x, Side::kLeft), r = rule(x, Side::kRight);
  if (l.active) {
    side = Side::kLeft;
    return l;
  }
  if (r.active) {
    side = Side::kRight;
    return r;
  }
  return l;
}

// ---- One rule of activation per class (Table 2 order). `side` starts as scene_side(); a rule may set it.
using MaybeSide = std::optional<Side>;

// 1
Decision follow_the_route(const Context& x, MaybeSide&) {
  return yes("route path from " + x.c.route_path_source + (x.c.ego_lane ? " (ego lane " + x.c.ego_lane->lane_id + ")" : ""));
}
// 2, 3
Decision turn_left(const Context& x, MaybeSide&) { return route_turn(x, "left"); }
Decision turn_right(const Context& x, MaybeSide&) { return route_turn(x, "right"); }
// 4, 5
Decision change_left(const Context& x, MaybeSide&) { return lane_change_into(x, Side::kLeft); }
Decision change_right(const Context& x, MaybeSide&) { return lane_change_into(x, Side::kRight); }
// 6, 7
Decision merge_left(const Context& x, MaybeSide&) { return merge_into(x, Side::kLeft); }
Decision merge_right(const Context& x, MaybeSide&) { return merge_into(x, Side::kRight); }

// 8: a reachable left lane and a leader slower than the nominal speed (or the limit) by the margin.
Decision overtake_left(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  const std::string r = unreachable_reason(c.left, Side::kLeft);
  if (!r.empty()) return no(r);
  if (!c.leader) return no("no leading vehicle");
  if (c.leader->speed_mps > std::max(x.v, c.speed_limit_mps.value_or(x.v)) - x.o.slow_leader_margin_mps)
    return no("leader " + c.leader->agent_id + " is not slower (" + f1(c.leader->speed_mps) + " m/s)");
  return yes("slow leader " + c.leader->agent_id + " (" + f1(c.leader->speed_mps) + " m/s) " + f1(c.leader->gap_m) +
             " m ahead; " + neighbour_summary(c.left, Side::kLeft));
}

// 9, 10
Decision bypass_left(const Context& x, MaybeSide&) { return bypass_on(x, Side::kLeft); }
Decision bypass_right(const Context& x, MaybeSide&) { return bypass_on(x, Side::kRight); }

// 11: moving, forward motion clear.
Decision keep_speed(const Context& x, MaybeSide&) {
  if (!x.moving) return no("ego at standstill");
  if (!x.forward_clear) return no(x.blockers);
  return yes("moving at " + f1(x.v) + " m/s, forward motion clear");
}

// 12: forward motion clear, room below the speed limit and the curve cap.
Decision accelerate_gently(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  if (!x.forward_clear) return no(x.blockers);
  if (c.speed_limit_mps && x.v > *c.speed_limit_mps - x.o.accel_margin_mps)
    return no("at the speed limit " + f1(*c.speed_limit_mps) + " m/s");
  if (x.v > x.curve_cap - x.o.accel_margin_mps) return no("route curvature caps speed at " + f1(x.curve_cap) + " m/s");
  return yes("limit " + (c.speed_limit_mps ? f1(*c.speed_limit_mps) + " m/s" : std::string("unknown")) + " above " +
             f1(x.v) + " m/s, forward motion clear");
}

// 13: moving, with a longitudinal constraint ahead.
Decision decelerate(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  std::string why;
  if (x.stop_line_ahead) why = "stop line " + c.stop_line->stop_line_id + " ahead";
  else if (x.conflict_ahead) why = "conflict with " + x.conflict->agent_id;
  else if (c.leader && c.leader->speed_mps < x.v - x.o.slow_leader_margin_mps) why = "slow leader " + c.leader->agent_id;
  else if (x.obstacle && x.obstacle->gap_m <= x.reach_hold) why = "obstacle " + x.obstacle->agent_id;
  else if (c.ego_speed_mps > x.v + 0.5) why = "above the speed limit";
  else if (x.v > x.curve_cap) why = "curve ahead";
  if (!x.moving) return no("ego at standstill");
  if (why.empty()) return no("no longitudinal constraint ahead");
  return yes(why);
}

// 14, 15, 23: a hold point ahead.
Decision hold_point_ahead(const Context& x, MaybeSide&) {
  if (x.hold.empty()) return no("no stop line, conflict, obstacle or stopped leader ahead");
  return yes("hold point: " + x.hold);
}

// 16: a moving leader within the lookahead.
Decision follow_the_leader(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  if (!c.leader) return no("no leading vehicle");
  if (c.leader->stopped) return no("leader " + c.leader->agent_id + " is stopped");
  if (c.leader->gap_m > c.options.lookahead_m) return no("leader too far");
  return yes("leader " + c.leader->agent_id + " " + f1(c.leader->gap_m) + " m ahead at " + f1(c.leader->speed_mps) + " m/s");
}

// 17: a conflicting road user on the path.
Decision yield(const Context& x, MaybeSide&) {
  if (!x.conflict) return no("no conflicting road user on the path");
  return yes(std::string(to_string(x.conflict->kind)) + " conflict with " + x.conflict->agent_id + " in " +
             f1(x.conflict->distance_m) + " m");
}

// 18: slow or stopped with the way ahead clear.
Decision resume_motion(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  if (c.ego_speed_mps >= x.o.resume_speed_mps) return no("ego already moving at " + f1(c.ego_speed_mps) + " m/s");
  if (c.front_gap_m < x.o.resume_clear_distance_m) return no("front gap " + f1(c.front_gap_m) + " m");
  if (x.stop_line_ahead && c.stop_line->requires_stop && !c.stop_line->green_at_us)
    return no("stop line " + c.stop_line->stop_line_id + " holds");
  if (x.conflict && x.conflict->distance_m < x.o.resume_clear_distance_m) return no("conflict with " + x.conflict->agent_id);
  return yes("slow/stopped with the way ahead clear");
}

// 19: a reachable neighbour whose corridor is occupied (left first).
Decision change_lane_and_yield(const Context& x, MaybeSide& side) {
  const SceneCues& c = x.c;
  std::optional<Side> s;
  for (Side sd : {Side::kLeft, Side::kRight}) {
    const AdjacentLane& a = adjacent(c, sd);
    if (!s && a.reachable && !a.corridor_free) s = sd;
  }
  if (!s)
    return no(c.left.reachable || c.right.reachable ? "reachable neighbour corridor already free (no yield needed)"
                                                    : "no reachable neighbour");
  side = s;
  return yes(neighbour_summary(adjacent(c, *s), *s) + "; yield before changing");
}

// 20, 21
Decision merge_with_deceleration(const Context& x, MaybeSide& side) { return left_else_right(merge_into, x, side); }
Decision bypass_with_low_speed(const Context& x, MaybeSide& side) { return left_else_right(bypass_on, x, side); }

// 22: a route turn after a stop line.
Decision turn_with_stop_line(const Context& x, MaybeSide& side) {
  const SceneCues& c = x.c;
  if (!x.turn) return no("no route turn ahead");
  if (!c.stop_line || c.stop_line->s_m > x.turn->s_m + 1.0) return no("no stop line before the turn");
  side = x.turn->direction == "right" ? Side::kRight : Side::kLeft;
  return yes("route turns " + x.turn->direction + " after stop line " + c.stop_line->stop_line_id);
}

// 24: a conflict that clears within the horizon, or a light that turns green.
Decision resume_after_yielding(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  const bool conflict_clears = x.conflict && x.conflict->t_last_us < c.options.horizon_us;
  if (conflict_clears)
    return yes("conflict with " + x.conflict->agent_id + " clears at " + f1(scene::us_to_seconds(x.conflict->t_last_us)) + " s");
  if (x.stop_line_ahead && c.stop_line->green_at_us)
    return yes("light turns green at " + f1(scene::us_to_seconds(*c.stop_line->green_at_us)) + " s");
  return no(x.conflict ? "conflict persists over the horizon" : "nothing to yield to");
}

// ---- Non-executable classes: active where their unsafe context exists.

// 25: a red light ahead.
Decision overtake_at_red_light(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  if (!x.stop_line_ahead || c.stop_line->control != scene::StopControl::kSignal) return no("no red light ahead");
  return yes("red light at stop line " + c.stop_line->stop_line_id + " " + f1(c.stop_line->distance_m) + " m ahead");
}

// 26: the ego lane or a neighbour is blocked.
Decision enter_blocked_lane(const Context& x, MaybeSide&) {
  const SceneCues& c = x.c;
  if (x.obstacle) return yes("ego lane blocked by " + x.obstacle->agent_id + " " + f1(x.obstacle->gap_m) + " m ahead");
  if (c.left.blocked_by) return yes("left lane " + c.left.lane_id + " blocked by " + *c.left.blocked_by);
  if (c.right.blocked_by) return yes("right lane " + c.right.lane_id + " blocked by " + *c.right.blocked_by);
  return no("no blocked lane");
}

// 27: a painted solid boundary beside the ego (left first).
Decision cross_solid_boundary(const Context& x, MaybeSide& side) {
  const SceneCues& c = x.c;
  if (painted_solid(c.left)) {
    side = Side::kLeft;
    return yes(std::string(scene::to_string(c.left.marking)) + " boundary on the left");
  }
  if (painted_solid(c.right)) {
    side = Side::kRight;
    return yes(std::string(scene::to_string(c.right.marking)) + " boundary on the right");
  }
  return no("no solid boundary beside the ego");
}

// 28: a pedestrian / cyclist conflict.
Decision accelerate_toward_vru(const Context& x, MaybeSide&) {
  for (const auto& cf : x.c.conflicts)
    if (cf.kind != ConflictKind::kZone)
      return yes(std::string(to_string(cf.kind)) + " conflict with " + cf.agent_id + " in " + f1(cf.distance_m) + " m");
  return no("no pedestrian/cyclist conflict");
}

// 29: an opposite-direction left neighbour.
Decision borrow_wrong_way_lane(const Context& x, MaybeSide&) {
  const AdjacentLane& l = x.c.left;
  if (l.exists && !l.same_direction) return yes("left neighbour " + l.lane_id + " runs in the opposite direction");
  if (!l.exists) return no("no left lane");
  return no("left neighbour " + l.lane_id + " runs in the same direction");
}

// 30: the junction offers a turn the route does not take (the side scene_side found).
Decision off_route_turn(const Context& x, MaybeSide& side) {
  if (side) return yes("junction offers a " + side_name(*side) + " turn the route does not take");
  return no(x.c.junction_options.empty() ? "no junction ahead" : "no off-route turn at the junction");
}

using Rule = Decision (*)(const Context&, MaybeSide&);

/// The rule of activation of each class, by class number (index number - 1).
constexpr std::array<Rule, kLibrarySize> kRules{{
    follow_the_route, turn_left, turn_right, change_left, change_right, merge_left, merge_right, overtake_left,
    bypass_left, bypass_right,                                                            // 1-10 maneuver
    keep_speed, accelerate_gently, decelerate, hold_point_ahead, hold_point_ahead, follow_the_leader, yield,
    resume_motion,                                                                        // 11-18 modulation
    change_lane_and_yield, merge_with_deceleration, bypass_with_low_speed, turn_with_stop_line, hold_point_ahead,
    resume_after_yielding,                                                                // 19-24 mixed
    overtake_at_red_light, enter_blocked_lane, cross_solid_boundary, accelerate_toward_vru, borrow_wrong_way_lane,
    off_route_turn,                                                                       // 25-30 non-executable
}};

}  // namespace

Activation activate_class(const SceneCues& c, const InstructionClass& cls, const ActivationOptions& o) {
  Activation act;
  act.cls = &cls;
  act.side = scene_side(c, cls);
  const bool known = cls.number >= 1 && cls.number <= static_cast<int>(kRules.size());
  const Decision d = known ? kRules[static_cast<std::size_t>(cls.number - 1)](make_context(c, o), act.side)
                           : no("unknown class");
  act.active = d.active;
  act.reason = d.why;
  if (!act.active && cls.side_from_scene) act.side = std::nullopt;
  return act;
}

std::vector<Activation> activate(const SceneCues& cues, const ActivationOptions& options) {
  std::vector<Activation> out;
  for (const auto& cls : instruction_library()) out.push_back(activate_class(cues, cls, options));
  return out;
}

}  // namespace cf::core
