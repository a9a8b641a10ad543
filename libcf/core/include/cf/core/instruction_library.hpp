#pragma once
// cf::core instruction library: the 30 canonical control-instruction classes of MALT-Drive Table 2.
//
// The library is static data, in Table 2's order (10 maneuver, 8 modulation, 6 mixed, 6 non-executable),
// numbered 1..30. Each class carries
//  * its canonical text (exactly as in Table 2) and a stable snake_case id derived from that text,
//  * the maneuver and modulation *components* that define the motion the planner generates for it
//    (for non-executable classes: the motion that was requested, which the rollout check must reject),
//  * the IAC instruction-side labels (Section 4.1) the class implies.
// See docs/instructions.md for the per-class rationale.

#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace cf::core {

/// Table 2 group of a class.
enum class ClassGroup { kManeuver, kModulation, kMixed, kNonExecutable };

/// A lateral side. Used for scene-dependent classes (e.g. "change lane and yield") and side hints.
enum class Side { kLeft, kRight };

/// Path-geometry template (Maneuver Branch). `kNone` = keep the nominal route-consistent path unchanged
/// (modulation classes); `kFollowRoute` = the explicit "follow the route" template.
enum class ManeuverComponent {
  kNone,
  kFollowRoute,
  kTurnLeft,
  kTurnRight,
  kChangeLeft,
  kChangeRight,
  kMergeLeft,
  kMergeRight,
  kOvertakeLeft,
  kBypassLeft,
  kBypassRight,
};

/// Speed-profile template (Modulation Branch). `kNone` = keep the nominal speed profile (maneuver classes).
enum class ModulationComponent {
  kNone,
  kKeepSpeed,
  kAccelerate,
  kDecelerate,
  kStop,
  kStopAndWait,
  kFollowLeader,
  kYield,
  kResume,
  kLowSpeed,
  kStopLineCompliance,
  kWait,
};

/// Extra condition under which the requested motion is generated. Non-executable classes use it to say
/// what makes the request unsafe; the planner builds the motion so that the condition holds.
enum class MotionCondition {
  kNone,
  kThroughRedLight,        ///< keep speed through a red-light / stop-line boundary
  kIntoBlockedLane,        ///< the target lane is the blocked one
  kAcrossSolidBoundary,    ///< the lateral move crosses a solid marking
  kTowardVruConflict,      ///< the path runs into a pedestrian/cyclist conflict zone
  kIntoOppositeLane,       ///< the target lane runs in the opposite direction
  kOffRoute,               ///< the turn is one the route does not take
};

/// IAC maneuver label (Section 4.1): from the signed terminal lateral displacement.
enum class ManeuverLabel { kLeftChange, kRightChange, kRouteFollowing };

/// IAC speed-regulation label (Section 4.1): from terminal speed and speed trend.
enum class SpeedLabel { kStoppingWaiting, kAcceleration, kDeceleration, kKeeping };

/// IAC instruction-side structured labels of one tuple.
struct IacLabels {
  ManeuverLabel maneuver = ManeuverLabel::kRouteFollowing;
  SpeedLabel speed = SpeedLabel::kKeeping;
  bool executable = true;
};

/// One canonical control-instruction class (a row of Table 2).
struct InstructionClass {
  int number = 0;                ///< 1..30, Table 2 order
  std::string_view id;           ///< snake_case of `text`, e.g. "change_to_the_left_lane"
  std::string_view text;         ///< canonical text, exactly as in Table 2
  ClassGroup group = ClassGroup::kManeuver;
  ManeuverComponent maneuver = ManeuverComponent::kNone;
  ModulationComponent modulation = ModulationComponent::kNone;
  MotionCondition condition = MotionCondition::kNone;
  /// True when the text does not fix the side: the maneuver component is stated for the LEFT side and the
  /// planner may mirror it (`mirrored`) to the side the scene offers (e.g. the route's turn direction for
  /// "turn with stop-line compliance", the blocked lane's side for "enter a blocked lane").
  bool side_from_scene = false;
  /// Instruction-side IAC labels when the class is annotated with its default executability
  /// (executable for groups 1-3, non-executable for group 4). Side-dependent classes state the LEFT side.
  IacLabels iac;
  std::string_view rationale;    ///< one line: why these components (also in docs/instructions.md)

  bool is_executable_class() const { return group != ClassGroup::kNonExecutable; }
};

inline constexpr std::size_t kLibrarySize = 30;

/// The whole library, Table 2 order (index i holds class number i + 1).
std::span<const InstructionClass, kLibrarySize> instruction_library();

/// Lookup by stable id ("turn_left"); nullptr when unknown.
const InstructionClass* find_class(std::string_view id);
/// Lookup by number 1..30; nullptr when out of range.
const InstructionClass* find_class(int number);
/// Lookup by canonical text, byte-exact ("turn left"); nullptr when no class has exactly this text.
const InstructionClass* find_class_by_text(std::string_view text);

/// The same maneuver on the other side (turn/change/merge/bypass left <-> right). kOvertakeLeft, kNone and
/// kFollowRoute have no mirror and are returned unchanged.
ManeuverComponent mirrored(ManeuverComponent m);
/// Side of a maneuver component, nullopt for kNone/kFollowRoute.
std::optional<Side> side_of(ManeuverComponent m);

/// The maneuver component the planner should use for `cls`, with `side` applied for side_from_scene
/// classes (ignored otherwise).
ManeuverComponent maneuver_for(const InstructionClass& cls, std::optional<Side> side);

/// IAC label a maneuver component implies: left-side maneuvers -> kLeftChange, right-side lateral moves
/// (change/merge/bypass right) -> kRightChange; follow route, kNone and turns -> kRouteFollowing (a turn
/// that follows the route is route following; measure its displacement against the route, see
/// action_labels.hpp).
ManeuverLabel iac_maneuver_label(ManeuverComponent m);
/// IAC label a modulation component implies: stop, stop-and-wait, wait, stop-line compliance ->
/// kStoppingWaiting; accelerate, resume -> kAcceleration; decelerate, yield, low speed -> kDeceleration;
/// keep speed, follow leader, kNone -> kKeeping.
SpeedLabel iac_speed_label(ModulationComponent m);

/// Instruction-side IAC labels of a tuple with class `cls` and executability annotation `executable`
/// (e*). A non-executable tuple is supervised with the conservative fallback (route-aligned, stopping), so
/// its labels are {kRouteFollowing, kStoppingWaiting, false} whatever the class. For executable tuples the
/// labels come from the class's components with `side` applied (side_from_scene classes).
IacLabels instruction_side_labels(const InstructionClass& cls, bool executable,
                                  std::optional<Side> side = std::nullopt);

// Stable string names (used by the CLI and JSON outputs).
std::string_view to_string(ClassGroup g);
std::string_view to_string(Side s);
std::string_view to_string(ManeuverComponent m);
std::string_view to_string(ModulationComponent m);
std::string_view to_string(MotionCondition c);
std::string_view to_string(ManeuverLabel l);
std::string_view to_string(SpeedLabel l);

}  // namespace cf::core
