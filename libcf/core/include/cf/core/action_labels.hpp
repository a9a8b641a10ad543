#pragma once
// Action-side IAC labels (MALT-Drive Section 4.1, "Instruction-Action Consistency") and the reverse mapping
// from an expert future's labels to the canonical class used as the reference instruction.
//
// Kinematic rules, with the paper's fixed thresholds (all strict inequalities, as written in the paper):
//   maneuver: left_change if dy_T > delta_y, right_change if dy_T < -delta_y, else route_following,
//             dy_T = signed terminal lateral displacement of the path (ego frame, +y = left), metres;
//   speed:    stopping_waiting if u_T < v_stop; else acceleration if u_T - u_1 > delta_u;
//             deceleration if u_T - u_1 < -delta_u; else keeping (m/s);
//   executability: non-executable if e < gamma (only when a score is given).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cf/base/result.hpp"
#include "cf/core/instruction_library.hpp"

namespace cf::core {

/// The four fixed thresholds of Section 4.1; defaults are the paper's values.
struct ActionLabelOptions {
  double lateral_change_threshold_m = 0.6;    ///< delta_y (Section 4.1)
  double stop_speed_threshold_mps = 0.3;      ///< v_stop (Section 4.1)
  double speed_change_threshold_mps = 0.5;    ///< delta_u (Section 4.1)
  double executability_threshold = 0.5;       ///< gamma (Sections 3.5, 4.1)
};

/// A planned or expert target: T_p path points and T_u speeds (the paper uses 8 each: 4.0 s at 0.5 s).
struct ActionTarget {
  /// Future path points in the EGO frame at t0 (x forward, y left, metres), oldest first; the first point
  /// is the first future sample (not the ego origin).
  std::vector<Eigen::Vector2d> path_ego_m;
  /// Future speeds (m/s), same time grid as the speed head, oldest first.
  std::vector<double> speed_mps;
  /// Predicted executability score in [0, 1], when available.
  std::optional<double> executability;
};

/// Action-side labels of one target plus the measured quantities they were derived from.
struct ActionLabels {
  ManeuverLabel maneuver = ManeuverLabel::kRouteFollowing;
  SpeedLabel speed = SpeedLabel::kKeeping;
  /// e >= gamma; nullopt when the target carries no executability score.
  std::optional<bool> executable;
  double terminal_lateral_m = 0.0;  ///< dy_T (or the offset from the reference path, see below)
  double speed_change_mps = 0.0;    ///< u_T - u_1
  double terminal_speed_mps = 0.0;  ///< u_T
};

/// Labels a target with the Section 4.1 rules.
/// `reference_path_ego_m` (optional, ego frame, >= 2 points, in driving order): when given, dy_T is the signed
/// lateral offset (+ = left) of the terminal path point from this polyline (e.g. the route centreline),
/// so that a turn which follows the route is route following; without it dy_T is the ego-frame y.
/// Fails with diagnostics (field = JSON pointer into the target, e.g. "/path_ego_m/3/1") when the path or
/// speed is empty, a value is not finite, the score is outside [0, 1], or the reference has < 2 points.
Result<ActionLabels> label_action(const ActionTarget& target, const ActionLabelOptions& options = {},
                                  const std::vector<Eigen::Vector2d>* reference_path_ego_m = nullptr);

/// The action-side labels as IacLabels (a missing executability score counts as executable).
IacLabels to_iac_labels(const ActionLabels& labels);

/// Scene facts that disambiguate the reference class of an expert future (filled by the scene analysis).
struct ReferenceHints {
  /// The route turns at a junction within the horizon, to this side (nullopt: no turn).
  std::optional<Side> route_turn;
  bool leader_present = false;    ///< a leading vehicle in the ego lane within the horizon
  bool obstacle_ahead = false;    ///< a static obstacle blocking the ego lane ahead
  bool lane_ends = false;         ///< the ego lane ends / merges into a neighbour ahead
  bool stop_line_ahead = false;   ///< a red light or stop line within the horizon
  bool yield_target = false;      ///< a road user with priority the ego has to give way to
  bool was_stopped = false;       ///< ego speed at t0 below v_stop
};

/// Options of the reverse mapping.
struct ReferenceOptions {
  /// Minimum |heading change| over the expert future for a route turn to count as "turn left/right".
  /// Not given by the paper; 30 degrees.
  double turn_heading_threshold_rad = 0.5235987755982988;
};

/// The canonical class chosen for an expert future, with the side for side_from_scene classes.
struct ReferenceClass {
  const InstructionClass* cls = nullptr;  ///< never null
  std::optional<Side> side;
  std::string reason;  ///< which rule decided (deterministic, short)
};

/// Names the best canonical class for the expert future with action labels `labels` and heading change
/// `heading_change_rad` (terminal yaw - initial yaw, CCW positive, wrapped), given scene `hints`. Rules, in order:
///  1. route turn to side s and heading change towards s of at least the turn threshold ->
///     "turn with stop-line compliance" (stopping and stop line ahead) or "turn left/right";
///  2. left/right change -> with an obstacle ahead: "bypass ..." ("bypass with low speed" when decelerating or
///     stopping); lane ends: "merge ..." ("merge with deceleration" when decelerating); yield target and
///     decelerating/stopping: "change lane and yield"; left with a leader and keeping/accelerating:
///     "overtake on the left"; else "change to the left/right lane";
///  3. route following -> stopping: "stop and wait" (was stopped), "follow the route and wait" (stop line
///     ahead) else "stop"; acceleration: "resume after
///     yielding" (was stopped, yield target), "resume motion" (was stopped) else "accelerate gently";
///     deceleration: "yield" (yield target), "follow the leading vehicle" (leader) else "decelerate";
///     keeping: "follow the leading vehicle" (leader) else "follow the route".
ReferenceClass reference_class(const ActionLabels& labels, double heading_change_rad, const ReferenceHints& hints,
                               const ReferenceOptions& options = {});

}  // namespace cf::core
