// The lateral plan of a candidate on its base path: one function per maneuver family (lane change / merge
// / borrowing a lane, overtaking, bypassing, the route path), and the notes of the motion conditions.
#include <algorithm>
#include <cmath>

#include "candidate_steps.hpp"

namespace cf::core::candidate {
namespace {

using detail::LateralPlan;
using detail::ref_s_before;
using detail::Transition;
using detail::transition_length;

/// Initial slope of a transition that starts at s0: the ego's heading error when it starts at the ego.
double start_slope(const Build& b, double s0) {
  return s0 <= b.s_start + 1e-9 ? std::tan(std::clamp(b.herr, -0.5, 0.5)) : 0.0;
}

/// Replaces the settle transition by one transition from the current offset to `d_target` starting at s0;
/// returns its length.
double lateral_to(const Build& b, LateralPlan& lat, double s0, double d_target, double v) {
  const double L = transition_length(d_target - b.d_start, std::max(v, 0.0), b.o);
  lat.transitions.clear();
  lat.transitions.push_back(Transition{s0, s0 + L, b.d_start, d_target, start_slope(b, s0)});
  if (s0 > b.s_start + 1e-9) lat.d_initial = b.d_start;
  return L;
}

/// Base-path arc length reached at t_us on the profile (its end when t_us lies beyond it).
double s_at_time(const Build& b, const SpeedProfile& prof, std::int64_t t_us) {
  for (std::size_t i = 0; i < prof.size(); ++i)
    if (prof.t_us[i] >= t_us) return b.s_start + prof.s_m[i];
  return b.s_start + prof.final_distance();
}

/// Change lane, merge, and borrowing a lane (into the opposite lane): one transition to the neighbour's
/// offset (one lane width without a neighbour), delayed until the corridor clears for "change and yield".
void lane_change(Build& b, LateralPlan& lat, const SpeedProfile& prof, double v_move) {
  const SceneCues& c = b.c;
  const Side sd = *side_of(b.man);
  const AdjacentLane& adj = adjacent(c, sd);
  const double one_lane = side_sign(sd) * 2.0 * ego_half_lane(c);
  double target;
  if (b.cls.condition == MotionCondition::kIntoOppositeLane) {
    target = adj.exists ? adj.offset_m : one_lane;
    b.notes.push_back(adj.exists ? "borrow " + std::string(adj.same_direction ? "" : "opposite-direction ") + "lane " + adj.lane_id
                                 : "no lane on the " + std::string(to_string(sd)) + ": offset by one lane width");
  } else if (adj.exists) {
    target = adj.offset_m;
    const bool merge = b.man == ManeuverComponent::kMergeLeft || b.man == ManeuverComponent::kMergeRight;
    b.notes.push_back(std::string(merge ? "merge" : "change") + " " + std::string(to_string(sd)) + " into " + adj.lane_id);
  } else {
    target = one_lane;
    b.notes.push_back("no " + std::string(to_string(sd)) + " lane: offset by one lane width");
  }
  if (adj.exists) b.cand.intent.target_lane_id = adj.lane_id;
  const double s0 = b.lateral_start_us ? s_at_time(b, prof, *b.lateral_start_us) : b.s_start;
  if (!b.lateral_start_us || *b.lateral_start_us < b.o.horizon_us) {
    const double L = lateral_to(b, lat, s0, target, v_move);
    b.notes.push_back("quintic transition over " + cf::fixed1(L) + " m");
  }
}

/// Overtake on the left: into the left lane, back once the ego rear is the return margin past the leader's
/// front (constant speeds).
void overtake_left(Build& b, LateralPlan& lat, double v_move) {
  const SceneCues& c = b.c;
  const AdjacentLane& adj = c.left;
  const double target = adj.exists ? adj.offset_m : 2.0 * ego_half_lane(c);
  if (adj.exists) b.cand.intent.target_lane_id = adj.lane_id;
  const double L = lateral_to(b, lat, b.s_start, target, v_move);
  double s_ret = b.s_start + L + 30.0;
  if (c.leader) {
    const double lead_len = c.leader->s_front_m - c.leader->s_rear_m;
    const double rel_v = v_move - c.leader->speed_mps;
    const double rear_off = c.footprint.ref_to_center_m - 0.5 * c.footprint.length_m;  // ref -> rear bumper
    const double need = c.leader->s_rear_m + lead_len + b.o.overtake_return_margin_m - (c.ego_s_m + rear_off);
    if (rel_v > 0.1) {
      const double t_pass = std::max(0.0, need) / rel_v;
      s_ret = std::max(b.s_start + L, c.ego_s_m + v_move * t_pass);
    } else {
      s_ret = b.s_start + L + 1e4;  // never passes within the horizon
    }
    b.notes.push_back("overtake " + c.leader->agent_id + " on the left");
  } else {
    b.notes.push_back("no leader: change left, return after 30 m");
  }
  const double Lr = transition_length(target, v_move, b.o);
  lat.transitions.push_back(Transition{s_ret, s_ret + Lr, target, 0.0, 0.0});
}

/// Bypass the nearest obstacle: the full offset (obstacle edge + half ego width + clearance) reached the
/// bypass margin before it, kept until the ego rear is the margin past it, then back.
void bypass(Build& b, LateralPlan& lat, double v_move) {
  const SceneCues& c = b.c;
  const PlannerOptions& o = b.o;
  const Side sd = *side_of(b.man);
  if (c.obstacles.empty()) {
    lateral_to(b, lat, b.s_start, side_sign(sd) * ego_half_lane(c), v_move);
    b.notes.push_back("no obstacle: offset " + std::string(to_string(sd)) + " by half a lane");
    return;
  }
  const Obstacle& ob = c.obstacles.front();
  const double half_w = 0.5 * c.footprint.width_m;
  const double target = sd == Side::kLeft ? ob.d_left_m + half_w + o.bypass_lateral_clearance_m
                                          : ob.d_right_m - half_w - o.bypass_lateral_clearance_m;
  const double s_full = ref_s_before(c, ob.s_rear_m, o.bypass_longitudinal_margin_m);
  // Full offset before the obstacle: shorten the transition when it is close, down to the length the
  // curvature bound allows (below that the candidate passes it while still moving laterally).
  const double L_curv = transition_length(target - b.d_start, 0.0, o);
  const double L =
      std::clamp(s_full - b.s_start, L_curv, std::max(L_curv, transition_length(target - b.d_start, v_move, o)));
  const double s0 = std::max(b.s_start, s_full - L);
  lat.transitions.clear();
  lat.d_initial = b.d_start;
  lat.transitions.push_back(Transition{s0, s0 + L, b.d_start, target, start_slope(b, s0)});
  const double rear_off = c.footprint.ref_to_center_m - 0.5 * c.footprint.length_m;
  const double s_back = std::max(s0 + L, ob.s_front_m + o.bypass_longitudinal_margin_m - rear_off);
  lat.transitions.push_back(Transition{s_back, s_back + transition_length(target, v_move, o), target, 0.0, 0.0});
  b.notes.push_back("bypass " + ob.agent_id + " on the " + std::string(to_string(sd)) + " at offset " + cf::fixed1(target) + " m");
  const bool leaves_lane = std::abs(target) > ego_half_lane(c);
  if (c.left.exists && sd == Side::kLeft && leaves_lane) b.cand.intent.target_lane_id = c.left.lane_id;
  if (c.right.exists && sd == Side::kRight && leaves_lane) b.cand.intent.target_lane_id = c.right.lane_id;
}

/// No lateral maneuver: the route path (driving into the blocked lane targets the ego lane).
void route_path(Build& b) {
  const SceneCues& c = b.c;
  if (b.cls.condition == MotionCondition::kIntoBlockedLane) {
    b.notes.push_back(c.obstacles.empty() ? "route path" : "drive into the blocked lane toward " + c.obstacles.front().agent_id);
    if (c.ego_lane) b.cand.intent.target_lane_id = c.ego_lane->lane_id;
  } else if (!b.is_turn) {
    b.notes.push_back("route path");
  }
}

}  // namespace

LateralPlan plan_lateral(Build& b, const SpeedProfile& prof) {
  // Speed of the lateral moves: the nominal speed, or the highest speed reached when pulling away (the
  // transition is then long enough for the lateral-acceleration bound at that speed).
  const double v_move =
      b.pull_away ? std::max(b.v_nom, *std::max_element(prof.v_mps.begin(), prof.v_mps.end())) : b.v_nom;
  LateralPlan lat = detail::settle_plan(b.c, b.s_start, b.d_start, b.herr, b.o);
  switch (b.man) {
    case ManeuverComponent::kChangeLeft:
    case ManeuverComponent::kChangeRight:
    case ManeuverComponent::kMergeLeft:
    case ManeuverComponent::kMergeRight: lane_change(b, lat, prof, v_move); break;
    case ManeuverComponent::kOvertakeLeft: overtake_left(b, lat, v_move); break;
    case ManeuverComponent::kBypassLeft:
    case ManeuverComponent::kBypassRight: bypass(b, lat, v_move); break;
    default: route_path(b); break;
  }
  return lat;
}

void note_condition(Build& b) {
  const SceneCues& c = b.c;
  if (b.cls.condition == MotionCondition::kThroughRedLight) b.notes.push_back("ignore the red light");
  if (b.cls.condition == MotionCondition::kTowardVruConflict)
    b.notes.push_back(c.conflicts.empty() ? "no conflict ahead" : "toward conflict with " + c.conflicts.front().agent_id);
}

}  // namespace cf::core::candidate
