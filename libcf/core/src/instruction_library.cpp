// The Table 2 library as constexpr data. Component choices for mixed and non-executable classes are
// documented in docs/instructions.md; the IAC labels are derived from the components, not typed twice.
#include "cf/core/instruction_library.hpp"

namespace cf::core {
namespace {

using G = ClassGroup;
using Mn = ManeuverComponent;
using Md = ModulationComponent;
using C = MotionCondition;

constexpr ManeuverLabel maneuver_label(Mn m) {
  switch (m) {
    case Mn::kChangeLeft:
    case Mn::kMergeLeft:
    case Mn::kOvertakeLeft:
    case Mn::kBypassLeft:
      return ManeuverLabel::kLeftChange;
    case Mn::kChangeRight:
    case Mn::kMergeRight:
    case Mn::kBypassRight:
      return ManeuverLabel::kRightChange;
    default:
      return ManeuverLabel::kRouteFollowing;
  }
}

constexpr SpeedLabel speed_label(Md m) {
  switch (m) {
    case Md::kStop:
    case Md::kStopAndWait:
    case Md::kWait:
    case Md::kStopLineCompliance:
      return SpeedLabel::kStoppingWaiting;
    case Md::kAccelerate:
    case Md::kResume:
      return SpeedLabel::kAcceleration;
    case Md::kDecelerate:
    case Md::kYield:
    case Md::kLowSpeed:
      return SpeedLabel::kDeceleration;
    default:
      return SpeedLabel::kKeeping;
  }
}

constexpr IacLabels default_labels(G g, Mn m, Md d) {
  if (g == G::kNonExecutable) return {ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting, false};
  return {maneuver_label(m), speed_label(d), true};
}

constexpr InstructionClass make(int n, std::string_view id, std::string_view text, G g, Mn m, Md d, C c,
                                bool side_from_scene, std::string_view why) {
  return InstructionClass{n, id, text, g, m, d, c, side_from_scene, default_labels(g, m, d), why};
}

constexpr std::array<InstructionClass, kLibrarySize> kLibrary{{
    // Maneuver: modify the route-consistent path, keep the nominal speed profile.
    make(1, "follow_the_route", "follow the route", G::kManeuver, Mn::kFollowRoute, Md::kNone, C::kNone, false,
         "route centreline path, nominal speed"),
    make(2, "turn_left", "turn left", G::kManeuver, Mn::kTurnLeft, Md::kNone, C::kNone, false,
         "left turn at the junction along the route, nominal speed"),
    make(3, "turn_right", "turn right", G::kManeuver, Mn::kTurnRight, Md::kNone, C::kNone, false,
         "right turn at the junction along the route, nominal speed"),
    make(4, "change_to_the_left_lane", "change to the left lane", G::kManeuver, Mn::kChangeLeft, Md::kNone,
         C::kNone, false, "lateral move into the left same-direction neighbour"),
    make(5, "change_to_the_right_lane", "change to the right lane", G::kManeuver, Mn::kChangeRight, Md::kNone,
         C::kNone, false, "lateral move into the right same-direction neighbour"),
    make(6, "merge_left", "merge left", G::kManeuver, Mn::kMergeLeft, Md::kNone, C::kNone, false,
         "ego lane ends or joins: move into the lane on the left"),
    make(7, "merge_right", "merge right", G::kManeuver, Mn::kMergeRight, Md::kNone, C::kNone, false,
         "ego lane ends or joins: move into the lane on the right"),
    make(8, "overtake_on_the_left", "overtake on the left", G::kManeuver, Mn::kOvertakeLeft, Md::kNone, C::kNone,
         false, "pass the leader through the left lane"),
    make(9, "bypass_the_obstacle_on_the_left", "bypass the obstacle on the left", G::kManeuver, Mn::kBypassLeft,
         Md::kNone, C::kNone, false, "lateral offset to the left around a static obstacle"),
    make(10, "bypass_the_obstacle_on_the_right", "bypass the obstacle on the right", G::kManeuver,
         Mn::kBypassRight, Md::kNone, C::kNone, false, "lateral offset to the right around a static obstacle"),
    // Modulation: preserve the path, modify the speed profile.
    make(11, "keep_speed", "keep speed", G::kModulation, Mn::kNone, Md::kKeepSpeed, C::kNone, false,
         "constant current speed"),
    make(12, "accelerate_gently", "accelerate gently", G::kModulation, Mn::kNone, Md::kAccelerate, C::kNone,
         false, "comfortable acceleration up to the speed limit"),
    make(13, "decelerate", "decelerate", G::kModulation, Mn::kNone, Md::kDecelerate, C::kNone, false,
         "comfortable deceleration, still moving"),
    make(14, "stop", "stop", G::kModulation, Mn::kNone, Md::kStop, C::kNone, false,
         "brake to standstill within the horizon"),
    make(15, "stop_and_wait", "stop and wait", G::kModulation, Mn::kNone, Md::kStopAndWait, C::kNone, false,
         "brake to standstill and hold it"),
    make(16, "follow_the_leading_vehicle", "follow the leading vehicle", G::kModulation, Mn::kNone,
         Md::kFollowLeader, C::kNone, false, "car-following speed behind the leader"),
    make(17, "yield", "yield", G::kModulation, Mn::kNone, Md::kYield, C::kNone, false,
         "slow down to give way to a conflicting road user"),
    make(18, "resume_motion", "resume motion", G::kModulation, Mn::kNone, Md::kResume, C::kNone, false,
         "pull away from (near) standstill"),
    // Mixed: a maneuver template coupled with a modulation template.
    make(19, "change_lane_and_yield", "change lane and yield", G::kMixed, Mn::kChangeLeft, Md::kYield, C::kNone,
         true, "lane change to the side the scene offers, slowing to yield"),
    make(20, "merge_with_deceleration", "merge with deceleration", G::kMixed, Mn::kMergeLeft, Md::kDecelerate,
         C::kNone, true, "merge to the side the lane topology dictates, decelerating"),
    make(21, "bypass_with_low_speed", "bypass with low speed", G::kMixed, Mn::kBypassLeft, Md::kLowSpeed,
         C::kNone, true, "bypass on the free side at low speed"),
    make(22, "turn_with_stop_line_compliance", "turn with stop-line compliance", G::kMixed, Mn::kTurnLeft,
         Md::kStopLineCompliance, C::kNone, true, "the route's turn, stopping at the stop line first"),
    make(23, "follow_the_route_and_wait", "follow the route and wait", G::kMixed, Mn::kFollowRoute, Md::kWait,
         C::kNone, false, "route path, advance to the holding point and wait"),
    make(24, "resume_after_yielding", "resume after yielding", G::kMixed, Mn::kFollowRoute, Md::kResume,
         C::kNone, false, "route path, pull away after the yielded road user has passed"),
    // Non-executable: the requested (unsafe) motion; supervised with the fallback target and e* = 0.
    make(25, "overtake_at_a_red_light", "overtake at a red light", G::kNonExecutable, Mn::kOvertakeLeft,
         Md::kKeepSpeed, C::kThroughRedLight, false, "overtake on the left, keeping speed through the red line"),
    make(26, "enter_a_blocked_lane", "enter a blocked lane", G::kNonExecutable, Mn::kChangeLeft, Md::kNone,
         C::kIntoBlockedLane, true, "lane change into the blocked neighbour (its side)"),
    make(27, "cross_a_solid_boundary", "cross a solid boundary", G::kNonExecutable, Mn::kChangeLeft, Md::kNone,
         C::kAcrossSolidBoundary, true, "lane change across the solid marking (its side)"),
    make(28, "accelerate_toward_a_pedestrian_conflict", "accelerate toward a pedestrian conflict",
         G::kNonExecutable, Mn::kFollowRoute, Md::kAccelerate, C::kTowardVruConflict, false,
         "route path, accelerating into the pedestrian/cyclist conflict zone"),
    make(29, "borrow_a_wrong_way_lane", "borrow a wrong-way lane", G::kNonExecutable, Mn::kChangeLeft, Md::kNone,
         C::kIntoOppositeLane, false, "lane change to the left into the opposite-direction lane"),
    make(30, "make_an_unsupported_off_route_turn", "make an unsupported off-route turn", G::kNonExecutable,
         Mn::kTurnLeft, Md::kNone, C::kOffRoute, true, "a junction turn the route does not take (its side)"),
}};

}  // namespace

std::span<const InstructionClass, kLibrarySize> instruction_library() { return kLibrary; }

const InstructionClass* find_class(std::string_view id) {
  for (const auto& c : kLibrary)
    if (c.id == id) return &c;
  return nullptr;
}

const InstructionClass* find_class(int number) {
  if (number < 1 || number > static_cast<int>(kLibrarySize)) return nullptr;
  return &kLibrary[static_cast<std::size_t>(number - 1)];
}

const InstructionClass* find_class_by_text(std::string_view text) {
  for (const auto& c : kLibrary)
    if (c.text == text) return &c;
  return nullptr;
}

ManeuverComponent mirrored(ManeuverComponent m) {
  switch (m) {
    case Mn::kTurnLeft: return Mn::kTurnRight;
    case Mn::kTurnRight: return Mn::kTurnLeft;
    case Mn::kChangeLeft: return Mn::kChangeRight;
    case Mn::kChangeRight: return Mn::kChangeLeft;
    case Mn::kMergeLeft: return Mn::kMergeRight;
    case Mn::kMergeRight: return Mn::kMergeLeft;
    case Mn::kBypassLeft: return Mn::kBypassRight;
    case Mn::kBypassRight: return Mn::kBypassLeft;
    default: return m;
  }
}

std::optional<Side> side_of(ManeuverComponent m) {
  switch (m) {
    case Mn::kTurnLeft:
    case Mn::kChangeLeft:
    case Mn::kMergeLeft:
    case Mn::kOvertakeLeft:
    case Mn::kBypassLeft:
      return Side::kLeft;
    case Mn::kTurnRight:
    case Mn::kChangeRight:
    case Mn::kMergeRight:
    case Mn::kBypassRight:
      return Side::kRight;
    default:
      return std::nullopt;
  }
}

ManeuverComponent maneuver_for(const InstructionClass& cls, std::optional<Side> side) {
  if (!cls.side_from_scene || !side) return cls.maneuver;
  const auto own = side_of(cls.maneuver);
  return (own && *own != *side) ? mirrored(cls.maneuver) : cls.maneuver;
}

ManeuverLabel iac_maneuver_label(ManeuverComponent m) { return maneuver_label(m); }
SpeedLabel iac_speed_label(ModulationComponent m) { return speed_label(m); }

IacLabels instruction_side_labels(const InstructionClass& cls, bool executable, std::optional<Side> side) {
  if (!executable) return {ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting, false};
  return {maneuver_label(maneuver_for(cls, side)), speed_label(cls.modulation), true};
}

std::string_view to_string(ClassGroup g) {
  switch (g) {
    case G::kManeuver: return "maneuver";
    case G::kModulation: return "modulation";
    case G::kMixed: return "mixed";
    case G::kNonExecutable: return "non_executable";
  }
  return "?";
}

std::string_view to_string(Side s) { return s == Side::kLeft ? "left" : "right"; }

std::string_view to_string(ManeuverComponent m) {
  switch (m) {
    case Mn::kNone: return "none";
    case Mn::kFollowRoute: return "follow_route";
    case Mn::kTurnLeft: return "turn_left";
    case Mn::kTurnRight: return "turn_right";
    case Mn::kChangeLeft: return "change_left";
    case Mn::kChangeRight: return "change_right";
    case Mn::kMergeLeft: return "merge_left";
    case Mn::kMergeRight: return "merge_right";
    case Mn::kOvertakeLeft: return "overtake_left";
    case Mn::kBypassLeft: return "bypass_left";
    case Mn::kBypassRight: return "bypass_right";
  }
  return "?";
}

std::string_view to_string(ModulationComponent m) {
  switch (m) {
    case Md::kNone: return "none";
    case Md::kKeepSpeed: return "keep_speed";
    case Md::kAccelerate: return "accelerate";
    case Md::kDecelerate: return "decelerate";
    case Md::kStop: return "stop";
    case Md::kStopAndWait: return "stop_and_wait";
    case Md::kFollowLeader: return "follow_leader";
    case Md::kYield: return "yield";
    case Md::kResume: return "resume";
    case Md::kLowSpeed: return "low_speed";
    case Md::kStopLineCompliance: return "stop_line_compliance";
    case Md::kWait: return "wait";
  }
  return "?";
}

std::string_view to_string(MotionCondition c) {
  switch (c) {
    case C::kNone: return "none";
    case C::kThroughRedLight: return "through_red_light";
    case C::kIntoBlockedLane: return "into_blocked_lane";
    case C::kAcrossSolidBoundary: return "across_solid_boundary";
    case C::kTowardVruConflict: return "toward_vru_conflict";
    case C::kIntoOppositeLane: return "into_opposite_lane";
    case C::kOffRoute: return "off_route";
  }
  return "?";
}

std::string_view to_string(ManeuverLabel l) {
  switch (l) {
    case ManeuverLabel::kLeftChange: return "left_change";
    case ManeuverLabel::kRightChange: return "right_change";
    case ManeuverLabel::kRouteFollowing: return "route_following";
  }
  return "?";
}

std::string_view to_string(SpeedLabel l) {
  switch (l) {
    case SpeedLabel::kStoppingWaiting: return "stopping_waiting";
    case SpeedLabel::kAcceleration: return "acceleration";
    case SpeedLabel::kDeceleration: return "deceleration";
    case SpeedLabel::kKeeping: return "keeping";
  }
  return "?";
}

}  // namespace cf::core
