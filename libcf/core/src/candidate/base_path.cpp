// The base path of a candidate: the route path, the junction option of a turn the route does not take,
// and the straight continuation lateral maneuvers use where the route path curves tightly.
#include "candidate_steps.hpp"

namespace cf::core::candidate {

Build start_build(const SceneCues& c, const InstructionClass& cls, const PlannerOptions& o,
                  std::optional<Side> side_override) {
  Build b(c, cls, o);
  Candidate& cand = b.cand;
  cand.class_id = std::string(cls.id);
  cand.side = side_override ? side_override : scene_side(c, cls);
  cand.limits = o.limits;
  cand.curvature_max_inv_m = o.curvature_max_inv_m;
  b.man = maneuver_for(cls, cand.side);
  if (cls.condition == MotionCondition::kIntoBlockedLane && !cand.side) b.man = ManeuverComponent::kFollowRoute;
  cand.maneuver = b.man;
  cand.intent.route_lane_id = c.ego_lane ? std::optional<std::string>(c.ego_lane->lane_id) : std::nullopt;
  b.s_start = c.ego_s_m;
  b.d_start = c.ego_d_m;
  b.herr = c.ego_heading_error_rad;
  const ManeuverComponent man = b.man;
  b.is_turn = man == ManeuverComponent::kTurnLeft || man == ManeuverComponent::kTurnRight;
  b.is_lateral = man == ManeuverComponent::kChangeLeft || man == ManeuverComponent::kChangeRight ||
                 man == ManeuverComponent::kMergeLeft || man == ManeuverComponent::kMergeRight ||
                 man == ManeuverComponent::kOvertakeLeft || man == ManeuverComponent::kBypassLeft ||
                 man == ManeuverComponent::kBypassRight;
  return b;
}

// Turns follow the route when it turns that way; an off-route turn (or a turn the route does not make)
// takes the first junction option of that direction off the route, when there is one.
void choose_turn_path(Build& b) {
  if (!b.is_turn) return;
  const SceneCues& c = b.c;
  const std::string want = b.man == ManeuverComponent::kTurnLeft ? "left" : "right";
  const bool route_turns = !c.turns.empty() && c.turns.front().direction == want;
  if (b.cls.condition != MotionCondition::kOffRoute && route_turns) {
    b.notes.push_back("turn " + want + " along the route" +
                      (c.turns.front().lane_id ? " via " + *c.turns.front().lane_id : std::string()));
    return;
  }
  const JunctionOption* pick = nullptr;
  for (const auto& jo : c.junction_options)
    if (jo.turn == want && !jo.on_route && jo.path.size() >= 2) {
      pick = &jo;
      break;
    }
  if (pick) {
    b.path = geometry::FrenetFrame(pick->path);
    const auto fp = b.path.project(c.ego_pose.position);
    b.s_start = fp.s_m;
    b.d_start = fp.d_m;
    b.herr = wrap_angle(c.ego_pose.yaw_rad - b.path.heading_at(fp.s_m));
    b.cand.intent.target_lane_id = pick->lane_id;
    b.notes.push_back("turn " + want + " via " + pick->lane_id + " (not on the route)");
  } else if (route_turns) {
    b.notes.push_back("turn " + want + " along the route (no off-route option)");
  } else {
    b.notes.push_back("no " + want + " turn ahead: route path");
  }
}

// A lateral offset around a junction turn would bend the path beyond the curvature bound: lateral
// maneuvers continue straight where the route path enters a tight curve.
void straighten_for_lateral(Build& b) {
  if (!b.is_lateral) return;
  bool cut = false;
  b.path = detail::straight_before_tight_curve(b.path, b.s_start, b.o, &cut);
  if (cut) b.notes.push_back("straight ahead past the route's tight curve");
}

}  // namespace cf::core::candidate
