#pragma once
// The embedded candidate planner (Algorithm 1, lines 4-7): for an activated instruction class, the ego
// reference-point trajectory it requests, on a 0.1 s grid from t = 0 to 4.0 s in the world frame.
// Maneuver classes change the route-consistent path and keep the nominal speed; modulation classes keep
// the path and change the speed; mixed classes do both; non-executable classes build the requested
// (unsafe) motion so that the rule checks can show why it is rejected. See docs/planner.md.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "cf/core/instruction_library.hpp"
#include "cf/core/scene_cues.hpp"
#include "cf/core/speed_profile.hpp"
#include "cf/rules/rule.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core {

/// Planner parameters. Defaults are this module's choices (the paper gives none) unless marked "paper".
struct PlannerOptions {
  std::int64_t horizon_us = 4'000'000;  ///< paper: 4.0 s rollout
  std::int64_t step_us = 100'000;       ///< candidate grid, 0.1 s
  std::int64_t integration_step_us = 10'000;
  LongitudinalLimits limits;            ///< hard acceleration / braking / jerk bounds
  double curvature_max_inv_m = 0.25;    ///< path curvature bound (min turning radius 4 m)
  double lat_max_accel_mps2 = 1.5;      ///< lateral acceleration bound of lane changes / bypasses
  double curve_lat_max_accel_mps2 = 3.0;  ///< lateral acceleration bound on curves and turns (speed cap)
  /// Lateral maneuvers (change, merge, overtake, bypass) go straight on where the route path curves more
  /// than this (junction turns): an offset inside a tight turn would exceed the curvature bound.
  double lateral_max_base_curvature_inv_m = 0.05;
  double lane_change_min_duration_s = 2.5;   ///< shortest lateral transition
  double gentle_accel_mps2 = 1.0;       ///< "accelerate gently", "resume motion"
  double comfort_decel_mps2 = 2.0;      ///< "decelerate", tracking down to a lower speed
  double decelerate_speed_ratio = 0.5;  ///< "decelerate" target: this fraction of the nominal speed
  double low_speed_mps = 3.0;           ///< "bypass with low speed"
  double accel_speed_gain_mps = 3.0;    ///< "accelerate gently" without a limit: nominal + this
  double resume_speed_mps = 8.0;        ///< "resume motion" target without a speed limit
  /// Below this nominal speed a maneuver that keeps the nominal speed (turns, lane changes, merges,
  /// overtaking, bypasses and the non-executable motion classes) pulls away like "resume motion" instead of
  /// standing still: the requested motion is built, so the checks can judge it.
  double pull_away_below_mps = 0.5;
  double speed_tau_s = 1.0;             ///< time constant of speed tracking
  double stop_reserve_m = 0.25;         ///< distance reserved for the brake release (see stop_at_law)
  double stop_line_margin_m = 1.0;      ///< paper: stop at least 1.0 m before the line (front bumper)
  double stop_buffer_m = 0.5;           ///< aimed extra distance on top of every stop margin
  double leader_stop_gap_m = 4.0;       ///< stop this far behind a leader / obstacle (bumper gap)
  double conflict_stop_margin_m = 2.0;  ///< stop this far before a conflict area
  double free_stop_time_s = 3.5;        ///< comfortable stop without an obstacle: within this time ...
  double free_stop_min_decel_mps2 = 1.0;  ///< ... at no less than this deceleration
  /// Jerk of the emergency stop (FallbackOption::kMaxBrakingStop): the brake builds up to the braking limit
  /// (6 m/s^2) in 0.3 s, a typical brake-system rise time, and is held to standstill (cfgen's choice).
  double emergency_jerk_mps3 = 20.0;
  double bypass_lateral_clearance_m = 0.8;  ///< side clearance to the obstacle while bypassing
  double bypass_longitudinal_margin_m = 4.0;  ///< offset reached this far before the obstacle, kept after
  double overtake_return_margin_m = 6.0;  ///< return once the ego rear is this far past the leader front
  double yield_extra_s = 0.5;           ///< yield until the conflict cleared plus this
  IdmParams idm;                        ///< car following ("follow the leading vehicle")
};

/// A candidate motion for one instruction class.
struct Candidate {
  std::string class_id;                 ///< InstructionClass::id
  std::optional<Side> side;             ///< side applied to a side-from-scene class
  ManeuverComponent maneuver = ManeuverComponent::kNone;  ///< after the side was applied
  scene::Trajectory trajectory;         ///< reference point, world frame, t = 0, 0.1, ..., 4.0 s
  rules::CandidateIntent intent;        ///< for the rule engine
  std::string note;                     ///< how it was built (deterministic text)
  LongitudinalLimits limits;            ///< the bounds it was built with (recorded)
  double curvature_max_inv_m = 0.0;     ///< the curvature bound it was built with
};

/// Side the scene offers to a side-from-scene class (e.g. the free/reachable neighbour for "change lane and
/// yield", the route's turn direction for "turn with stop-line compliance", the blocked lane's side for
/// "enter a blocked lane"); nullopt for other classes or when the scene offers no side.
std::optional<Side> scene_side(const SceneCues& cues, const InstructionClass& cls);

/// Builds the candidate of `cls`. `side` overrides scene_side for side-from-scene classes. Never throws for
/// cues from compute_scene_cues; where the scene lacks what the class needs (no neighbour, no leader) the
/// candidate degrades to the nearest meaningful motion and says so in the note.
Candidate build_candidate(const SceneCues& cues, const InstructionClass& cls, const PlannerOptions& options = {},
                          std::optional<Side> side = std::nullopt);

/// Kinematic extremes of a trajectory from finite differences on its grid.
struct KinematicsReport {
  double min_speed_mps = 0.0;
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;   ///< largest dv/dt
  double max_decel_mps2 = 0.0;   ///< largest -dv/dt (magnitude)
  double max_abs_jerk_mps3 = 0.0;
  double max_abs_curvature_inv_m = 0.0;  ///< dyaw/ds over samples that move >= 0.05 m
};
KinematicsReport measure_kinematics(const scene::Trajectory& traj);

/// Paper targets (Section 4.1): T_p = 8 path points and T_u = 8 speeds at 0.5, 1.0, ..., 4.0 s, in the ego
/// frame of the reference pose at t0 (x forward, y left). Points/speeds are interpolated on the trajectory.
struct ActionTargets {
  std::array<Eigen::Vector2d, 8> path_ego_m;
  std::array<double, 8> speed_mps{};
};
ActionTargets to_action_targets(const scene::Trajectory& traj, const Pose2& ego_pose_t0);

/// The scene's expert future as a candidate-like trajectory on the planner grid (t = 0 is the current ego
/// state, later samples interpolated from expert_future and clamped to its last sample), or nullopt when
/// the scene has no expert future.
std::optional<scene::Trajectory> reference_trajectory(const scene::Scene& scene, const PlannerOptions& options = {});

}  // namespace cf::core
