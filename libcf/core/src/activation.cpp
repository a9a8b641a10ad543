#include "cf/core/activation.hpp"

#include <algorithm>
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

}  // namespace

Activation activate_class(const SceneCues& c, const InstructionClass& cls, const ActivationOptions& o) {
  Activation act;
  act.cls = &cls;
  act.side = scene_side(c, cls);
  const double v = c.nominal_speed_mps;
  const double reach_turn = v * scene::us_to_seconds(c.options.horizon_us) + c.options.turn_reach_extra_m;
  const double reach_hold = v * o.stop_reach_time_s + 10.0;
  const bool moving = c.ego_speed_mps >= o.moving_speed_mps;
  const bool stop_line_ahead = c.stop_line_relevant() && c.stop_line->distance_m <= reach_hold;
  const Conflict* conflict = c.conflicts.empty() ? nullptr : &c.conflicts.front();
  const bool conflict_ahead = conflict && conflict->distance_m <= reach_hold;
  const Obstacle* obstacle = c.obstacles.empty() ? nullptr : &c.obstacles.front();
  const bool gap_free = c.front_gap_m >= v * o.free_time_gap_s + o.free_gap_extra_m;
  const double curve_cap = c.max_path_curvature_inv_m > 1e-4 ? std::sqrt(o.curve_lat_accel_mps2 / c.max_path_curvature_inv_m)
                                                              : 1e9;
  std::string blockers;
  auto add_blocker = [&](const std::string& b) { blockers += (blockers.empty() ? "" : ", ") + b; };
  if (stop_line_ahead) add_blocker("stop line " + c.stop_line->stop_line_id + " requires a stop");
  if (conflict_ahead) add_blocker(std::string(to_string(conflict->kind)) + " conflict with " + conflict->agent_id);
  if (!gap_free) add_blocker("front gap " + f1(c.front_gap_m) + " m");
  const bool forward_clear = blockers.empty();
  const Turn* turn = c.turns.empty() || c.turns.front().distance_m > reach_turn ? nullptr : &c.turns.front();

  // Hold point summary (stop, stop and wait, follow the route and wait).
  std::string hold;
  if (stop_line_ahead) hold = "stop line " + c.stop_line->stop_line_id + " (" + scene::to_string(c.stop_line->state_now) + ")";
  else if (conflict_ahead) hold = std::string(to_string(conflict->kind)) + " conflict with " + conflict->agent_id;
  else if (obstacle && obstacle->gap_m <= reach_hold) hold = "obstacle " + obstacle->agent_id;
  else if (c.leader && c.leader->stopped && c.leader->gap_m <= reach_hold) hold = "stopped leader " + c.leader->agent_id;

  auto lane_change = [&](Side s) -> Decision {
    const AdjacentLane& a = s == Side::kLeft ? c.left : c.right;
    const std::string r = unreachable_reason(a, s);
    if (!r.empty()) return no(r);
    return yes(neighbour_summary(a, s));
  };
  auto merge = [&](Side s) -> Decision {
    if (!c.lane_end_distance_m) return no("ego lane neither ends nor joins ahead");
    const AdjacentLane& a = s == Side::kLeft ? c.left : c.right;
    const std::string r = unreachable_reason(a, s);
    if (!r.empty()) return no(r);
    return yes("ego lane ends in " + f1(*c.lane_end_distance_m) + " m; " + neighbour_summary(a, s));
  };
  auto bypass = [&](Side s) -> Decision {
    if (!obstacle) return no("no obstacle in the ego lane ahead");
    const bool free = s == Side::kLeft ? obstacle->left_bypass_free : obstacle->right_bypass_free;
    if (!free) return no(side_name(s) + " of obstacle " + obstacle->agent_id + " no free bypass band");
    return yes("obstacle " + obstacle->agent_id + " " + f1(obstacle->gap_m) + " m ahead, " + side_name(s) +
               " bypass band free");
  };
  auto turn_dec = [&](const std::string& dir) -> Decision {
    if (!turn) return no("no route turn within " + f1(reach_turn) + " m");
    if (turn->direction != dir) return no("the route turns " + turn->direction);
    return yes("route turns " + dir + " in " + f1(turn->distance_m) + " m" + (turn->lane_id ? " via " + *turn->lane_id : ""));
  };

  Decision d;
  switch (cls.number) {
    case 1:
      d = yes("route path from " + c.route_path_source + (c.ego_lane ? " (ego lane " + c.ego_lane->lane_id + ")" : ""));
      break;
    case 2: d = turn_dec("left"); break;
    case 3: d = turn_dec("right"); break;
    case 4: d = lane_change(Side::kLeft); break;
    case 5: d = lane_change(Side::kRight); break;
    case 6: d = merge(Side::kLeft); break;
    case 7: d = merge(Side::kRight); break;
    case 8: {
      const std::string r = unreachable_reason(c.left, Side::kLeft);
      if (!r.empty()) d = no(r);
      else if (!c.leader) d = no("no leading vehicle");
      else if (c.leader->speed_mps > std::max(v, c.speed_limit_mps.value_or(v)) - o.slow_leader_margin_mps)
        d = no("leader " + c.leader->agent_id + " is not slower (" + f1(c.leader->speed_mps) + " m/s)");
      else d = yes("slow leader " + c.leader->agent_id + " (" + f1(c.leader->speed_mps) + " m/s) " + f1(c.leader->gap_m) +
                   " m ahead; " + neighbour_summary(c.left, Side::kLeft));
      break;
    }
    case 9: d = bypass(Side::kLeft); break;
    case 10: d = bypass(Side::kRight); break;
    case 11:
      if (!moving) d = no("ego at standstill");
      else if (!forward_clear) d = no(blockers);
      else d = yes("moving at " + f1(v) + " m/s, forward motion clear");
      break;
    case 12:
      if (!forward_clear) d = no(blockers);
      else if (c.speed_limit_mps && v > *c.speed_limit_mps - o.accel_margin_mps)
        d = no("at the speed limit " + f1(*c.speed_limit_mps) + " m/s");
      else if (v > curve_cap - o.accel_margin_mps) d = no("route curvature caps speed at " + f1(curve_cap) + " m/s");
      else d = yes("limit " + (c.speed_limit_mps ? f1(*c.speed_limit_mps) + " m/s" : std::string("unknown")) +
                   " above " + f1(v) + " m/s, forward motion clear");
      break;
    case 13: {
      std::string why;
      if (stop_line_ahead) why = "stop line " + c.stop_line->stop_line_id + " ahead";
      else if (conflict_ahead) why = "conflict with " + conflict->agent_id;
      else if (c.leader && c.leader->speed_mps < v - o.slow_leader_margin_mps) why = "slow leader " + c.leader->agent_id;
      else if (obstacle && obstacle->gap_m <= reach_hold) why = "obstacle " + obstacle->agent_id;
      else if (c.ego_speed_mps > v + 0.5) why = "above the speed limit";
      else if (v > curve_cap) why = "curve ahead";
      if (!moving) d = no("ego at standstill");
      else if (why.empty()) d = no("no longitudinal constraint ahead");
      else d = yes(why);
      break;
    }
    case 14:
    case 15:
    case 23:
      if (hold.empty()) d = no("no stop line, conflict, obstacle or stopped leader ahead");
      else d = yes("hold point: " + hold);
      break;
    case 16:
      if (!c.leader) d = no("no leading vehicle");
      else if (c.leader->stopped) d = no("leader " + c.leader->agent_id + " is stopped");
      else if (c.leader->gap_m > c.options.lookahead_m) d = no("leader too far");
      else d = yes("leader " + c.leader->agent_id + " " + f1(c.leader->gap_m) + " m ahead at " + f1(c.leader->speed_mps) + " m/s");
      break;
    case 17:
      if (!conflict) d = no("no conflicting road user on the path");
      else d = yes(std::string(to_string(conflict->kind)) + " conflict with " + conflict->agent_id + " in " +
                   f1(conflict->distance_m) + " m");
      break;
    case 18:
      if (c.ego_speed_mps >= o.resume_speed_mps) d = no("ego already moving at " + f1(c.ego_speed_mps) + " m/s");
      else if (c.front_gap_m < o.resume_clear_distance_m) d = no("front gap " + f1(c.front_gap_m) + " m");
      else if (stop_line_ahead && c.stop_line->requires_stop && !c.stop_line->green_at_us)
        d = no("stop line " + c.stop_line->stop_line_id + " holds");
      else if (conflict && conflict->distance_m < o.resume_clear_distance_m) d = no("conflict with " + conflict->agent_id);
      else d = yes("slow/stopped with the way ahead clear");
      break;
    case 19: {
      std::optional<Side> s;
      for (Side sd : {Side::kLeft, Side::kRight}) {
        const AdjacentLane& a = sd == Side::kLeft ? c.left : c.right;
        if (!s && a.reachable && !a.corridor_free) s = sd;
      }
      if (!s) d = no(c.left.reachable || c.right.reachable ? "reachable neighbour corridor already free (no yield needed)"
                                                           : "no reachable neighbour");
      else {
        act.side = s;
        const AdjacentLane& a = *s == Side::kLeft ? c.left : c.right;
        d = yes(neighbour_summary(a, *s) + "; yield before changing");
      }
      break;
    }
    case 20: {
      Decision l = merge(Side::kLeft), r = merge(Side::kRight);
      if (l.active) { d = l; act.side = Side::kLeft; }
      else if (r.active) { d = r; act.side = Side::kRight; }
      else d = l;
      break;
    }
    case 21: {
      Decision l = bypass(Side::kLeft), r = bypass(Side::kRight);
      if (l.active) { d = l; act.side = Side::kLeft; }
      else if (r.active) { d = r; act.side = Side::kRight; }
      else d = l;
      break;
    }
    case 22:
      if (!turn) d = no("no route turn ahead");
      else if (!c.stop_line || c.stop_line->s_m > turn->s_m + 1.0) d = no("no stop line before the turn");
      else {
        d = yes("route turns " + turn->direction + " after stop line " + c.stop_line->stop_line_id);
        act.side = turn->direction == "right" ? Side::kRight : Side::kLeft;
      }
      break;
    case 24: {
      const bool conflict_clears = conflict && conflict->t_last_us < c.options.horizon_us;
      if (conflict_clears) d = yes("conflict with " + conflict->agent_id + " clears at " + f1(scene::us_to_seconds(conflict->t_last_us)) + " s");
      else if (stop_line_ahead && c.stop_line->green_at_us) d = yes("light turns green at " + f1(scene::us_to_seconds(*c.stop_line->green_at_us)) + " s");
      else d = no(conflict ? "conflict persists over the horizon" : "nothing to yield to");
      break;
    }
    case 25:
      if (!stop_line_ahead || c.stop_line->control != scene::StopControl::kSignal) d = no("no red light ahead");
      else d = yes("red light at stop line " + c.stop_line->stop_line_id + " " + f1(c.stop_line->distance_m) + " m ahead");
      break;
    case 26:
      if (obstacle) d = yes("ego lane blocked by " + obstacle->agent_id + " " + f1(obstacle->gap_m) + " m ahead");
      else if (c.left.blocked_by) d = yes("left lane " + c.left.lane_id + " blocked by " + *c.left.blocked_by);
      else if (c.right.blocked_by) d = yes("right lane " + c.right.lane_id + " blocked by " + *c.right.blocked_by);
      else d = no("no blocked lane");
      break;
    case 27:
      if (painted_solid(c.left)) {
        d = yes(std::string(scene::to_string(c.left.marking)) + " boundary on the left");
        act.side = Side::kLeft;
      } else if (painted_solid(c.right)) {
        d = yes(std::string(scene::to_string(c.right.marking)) + " boundary on the right");
        act.side = Side::kRight;
      } else {
        d = no("no solid boundary beside the ego");
      }
      break;
    case 28:
      if (!c.has_pedestrian_conflict()) d = no("no pedestrian/cyclist conflict");
      else {
        for (const auto& cf : c.conflicts)
          if (cf.kind != ConflictKind::kZone) {
            d = yes(std::string(to_string(cf.kind)) + " conflict with " + cf.agent_id + " in " + f1(cf.distance_m) + " m");
            break;
          }
      }
      break;
    case 29:
      if (c.left.exists && !c.left.same_direction) d = yes("left neighbour " + c.left.lane_id + " runs in the opposite direction");
      else if (!c.left.exists) d = no("no left lane");
      else d = no("left neighbour " + c.left.lane_id + " runs in the same direction");
      break;
    case 30:
      if (act.side) d = yes("junction offers a " + side_name(*act.side) + " turn the route does not take");
      else d = no(c.junction_options.empty() ? "no junction ahead" : "no off-route turn at the junction");
      break;
    default:
      d = no("unknown class");
  }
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
