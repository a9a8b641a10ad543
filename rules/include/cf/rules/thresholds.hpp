#pragma once
// cf::rules::Thresholds: every number a rule compares against, in one struct. Defaults are the paper's values
// (MALT-Drive, /work/shared/paper/MALT-Drive.txt, Algorithm 1 and Sec. 3.4 / 4.1); values the paper does not
// give say so. The JSON form (schemas/thresholds.schema.json) mirrors this struct field for field, with the
// same key names; a unit test keeps the schema defaults equal to these initialisers.
//
// Two kinds of field:
//  * decision thresholds (the value a measured quantity is compared with): recorded results can be
//    re-thresholded exactly with `rederive` (see engine.hpp) when only these change;
//  * structural parameters (rollout grid, TTC step, speed classifications, yellow deceleration, crossing
//    angle): they change what is measured, so changing them needs a fresh run.

#include <cstdint>
#include <numbers>

#include "cf/scene/scene.hpp"

namespace cf::rules {

/// Ego footprint rollout grid (structural).
struct RolloutConfig {
  std::int64_t horizon_us = 4'000'000;  ///< Algorithm 1 line 8: T = 4.0 s
  std::int64_t sample_us = 500'000;     ///< Algorithm 1 line 8: delta t = 0.5 s
  std::int64_t substep_us = 100'000;    ///< dense sub-step between samples; not in the paper; divides sample_us
};

/// safety.clearance: min distance ego footprint -> dynamic objects.
struct ClearanceConfig {
  double min_clearance_m = 0.50;  ///< Algorithm 1 line 10: "dynamic-object clearance < 0.50 m"; must be > 0
  double stationary_speed_mps = 0.05;  ///< no distance is counted at a state where |ego speed| <= this (others
                                       ///< pass a standing ego; nuPlan's stopped speed); contacts always count
};

/// safety.ttc: constant-velocity time to collision at every rollout sample.
struct TtcConfig {
  double min_ttc_s = 1.50;              ///< Algorithm 1 line 10: "TTC < 1.50 s"
  double step_s = 0.1;                  ///< projection step; not in the paper (nuPlan uses 0.1 s), structural
  double projection_horizon_s = 4.0;    ///< how far ahead each projection looks; not in the paper, structural.
                                        ///< No overlap within it = infinite TTC; rederive is exact for
                                        ///< min_ttc_s <= projection_horizon_s.
  double stationary_speed_mps = 0.05;   ///< no TTC is taken at a sample where |ego speed| <= this (a standing ego
                                        ///< cannot drive into anyone; nuPlan's stopped-speed threshold 0.05 m/s),
                                        ///< structural
  std::int64_t logged_agents = 1;       ///< 1: each agent at its own track's state at t + delta (its log or its
                                        ///< reactive track; constant velocity past the track's end): NAVSIM's
                                        ///< TTC. 0: the agent projected at constant velocity from its state at t:
                                        ///< nuPlan's. Not in the paper, structural
};

/// map.drivable_area: footprint inside the drivable area shrunk by a margin.
struct DrivableAreaConfig {
  double margin_m = 0.20;  ///< Algorithm 1 line 13: "leaves the drivable polygon with a 0.20 m margin"
};

/// map.solid_boundary: footprint must not touch a forbidden boundary.
struct SolidBoundaryConfig {
  double min_distance_m = 0.0;  ///< Algorithm 1 line 16 ("crosses a solid boundary"): touching (distance
                                ///< <= this) fails; 0 = the paper's crossing test
};

/// traffic.wrong_way: distance travelled against a lane's direction.
struct WrongWayConfig {
  double max_distance_m = 5.0;                     ///< Algorithm 1 line 16: "wrong direction for more than 5.0 m"
  double min_heading_diff_rad = std::numbers::pi / 2.0;  ///< "against" = heading differs by more than this
                                                          ///< (90 deg); not in the paper, structural
};

/// traffic.stop_line: stop before red lines and stop signs.
struct StopLineConfig {
  double min_stop_distance_m = 1.0;   ///< Algorithm 1 line 19: "stopping at least 1.0 m before the line"
  double stopped_speed_mps = 0.3;     ///< a stop = speed <= this; paper Sec. 4.1 v_stop = 0.3 m/s, structural
  double yellow_comfortable_decel_mps2 = 3.0;  ///< yellow counts as red when the ego can stop before the line
                                               ///< with at most this deceleration; not in the paper (typical
                                               ///< comfortable braking), structural
  double stopping_decel_mps2 = 4.05;  ///< a stop becomes required at gap g with speed v: the ego may use its
                                      ///< stopping distance v^2/(2 b) of the margin (not the line); NAVSIM/nuPlan's
                                      ///< comfortable deceleration bound; not in the paper, structural
};

/// traffic.blocked_lane: target lane blocked ahead.
struct BlockedLaneConfig {
  double range_m = 15.0;                 ///< Algorithm 1 line 22: "blocked within 15.0 m"
  double min_lateral_clearance_m = 0.60; ///< Algorithm 1 line 22: "lateral clearance is below 0.60 m"
  double stopped_speed_mps = 0.3;        ///< a vehicle at or below this speed at t0 is a blocker; paper Sec. 4.1
                                         ///< v_stop = 0.3 m/s, structural
};

/// vru.pedestrian_conflict: ego speed inside pedestrian/cyclist conflict zones.
struct PedestrianConflictConfig {
  double max_speed_mps = 0.50;            ///< Algorithm 1 line 25: "ego speed exceeds 0.50 m/s"
  double moving_speed_mps = 0.3;          ///< a VRU faster than this at t0 is moving (its swept path is a zone);
                                          ///< paper Sec. 4.1 v_stop = 0.3 m/s, structural
  double crossing_min_angle_rad = cf::scene::kVruCrossingMinAngle_rad;  ///< a moving VRU is crossing when its heading differs
                                          ///< from the ego heading at t0 by more than this and less than
                                          ///< pi minus this (30 deg); not in the paper, structural
  double crosswalk_buffer_m = 2.0;        ///< an occupied crosswalk is a conflict zone within this distance of the
                                          ///< VRU's boxes while on it (not the whole crosswalk: a cyclist waiting at
                                          ///< the far kerb does not block the near lane); not in the paper, structural
  double time_buffer_s = 1.0;             ///< a zone is active from this long before the VRU is there until this long
                                          ///< after it left; not in the paper, structural
};

/// route.consistency: the rollout must keep to the route's direction (cfgen's addition for the paper's
/// "route topology" check, Sec. 3.4; Algorithm 1 gives no number for it).
struct RouteConfig {
  double max_heading_deviation_rad = std::numbers::pi * 2.0 / 9.0;  ///< largest allowed increase of the ego's
                                          ///< heading deviation from the route direction over its t0 value (40 deg;
                                          ///< not in the paper: above the heading of every lane change / bypass
                                          ///< the planner builds (<= 27 deg), below a junction turn the route does
                                          ///< not take (about 48 deg within 4 s in intersection_turn) or a U-turn)
  double direction_half_window_m = 5.0;   ///< route direction at arc length s = direction of the chord from
                                          ///< s - this to s + this (smooths coarse route polylines); not in the
                                          ///< paper, structural
  double max_route_distance_m = 10.0;     ///< the rule is not applicable when the ego box centre at t0 is farther
                                          ///< than this from the route polyline (the route does not describe
                                          ///< where the ego is); not in the paper, structural
};

/// Reactive followers (safety.clearance, safety.ttc, safety.follower_braking): a vehicle or cyclist that follows
/// the ego (behind it at t0, heading within follower_max_heading_diff_rad) keeps its logged motion until the
/// candidate ego enters its path corridor ahead of it; from then on it follows IDM along its logged path behind
/// the ego and can only be slower than its log. IDM parameters: nuPlan's IDM agents (s0 = 1.0 m, T = 1.5 s,
/// a = 1.0 m/s^2, b = 2.0 m/s^2, exponent 4; 0.1 s steps = the rollout sub-step). Not in the paper (Algorithm 1
/// rolls the ego out against logged agents); see docs/rules.md.
struct ReactiveConfig {
  std::int64_t enabled = 1;              ///< 1: reactive followers; 0: pure log replay, where (as in nuPlan's at-fault
                                         ///< rules) stopped-ego and rear contacts do not count against the ego.
                                         ///< Structural
  double max_follower_decel_mps2 = 4.05; ///< safety.follower_braking fails when a follower has to brake harder than
                                         ///< this because of the ego (NAVSIM/nuPlan comfort bound -4.05 m/s^2)
  double idm_min_gap_m = 1.0;            ///< IDM s0 (nuPlan), structural
  double idm_headway_s = 1.5;            ///< IDM T (nuPlan), structural
  double idm_accel_mps2 = 1.0;           ///< IDM a (nuPlan), structural
  double idm_decel_mps2 = 2.0;           ///< IDM b (nuPlan), structural
  double idm_exponent = 4.0;             ///< IDM delta (nuPlan), structural
  double follower_max_heading_diff_rad = std::numbers::pi / 4.0;  ///< a follower's heading at t0 is within this of
                                         ///< the ego's (45 deg; cfgen's choice), structural
  double stopped_speed_mps = 0.05;       ///< contact classes: "stopped" at or below this (nuPlan 0.05 m/s), structural
};

/// kinematics.feasibility: the candidate is drivable by a passenger car (cfgen's addition for the paper's
/// "trajectory feasibility" check, Figure 2; the paper gives no numbers). Defaults are physical limits, not comfort
/// limits (an emergency stop stays feasible); docs/rules.md gives every source. All but min_step_m are decision
/// thresholds (rederive re-thresholds the recorded per-quantity maxima exactly).
struct KinematicsConfig {
  double max_accel_mps2 = 6.0;          ///< largest dv/dt: 0-100 km/h in 4.6 s, the quick end of ordinary cars
  double max_decel_mps2 = 9.0;          ///< largest -dv/dt: full ABS braking on dry asphalt, mu ~ 0.9 (0.92 g)
  double max_lateral_accel_mps2 = 8.8;  ///< largest (path speed) x (yaw rate): tyre grip on dry asphalt, 0.9 g
  double wheelbase_m = 2.7;             ///< minimum turning radius L / tan(max_steer_rad) = 3.98 m at the rear
  double max_steer_rad = 0.6;           ///< axle (a compact car's 10.9 m kerb-to-kerb turning circle); 34 deg
  double max_sideslip_rad = 0.25;       ///< heading vs direction of motion (chord between samples vs mean heading;
                                        ///< 0 on any circular arc); cfgen's choice, above log pose noise
  double max_speed_mismatch_mps = 2.0;  ///< |chord length / dt - mean signed speed| (a jump, a speed that disagrees
                                        ///< with the motion); cfgen's choice
  double max_reverse_m = 0.5;           ///< distance driven backwards when the intent does not allow reversing;
                                        ///< cfgen's choice (log pose noise of a standing car)
  double min_step_m = 0.2;              ///< direction of motion (sideslip, reversing) only over steps at least this
                                        ///< long; curvature = heading change / max(step, this). Structural
};

/// comfort.nuplan: nuPlan's / NAVSIM's ego comfort bounds (nuplan-devkit ego_is_comfortable, NAVSIM PDM scorer
/// pdm_comfort_metrics.py). Informative unless blocking = 1. All but blocking are decision thresholds.
struct ComfortConfig {
  double max_lon_accel_mps2 = 2.40;     ///< nuPlan/NAVSIM max_lon_accel
  double max_lon_decel_mps2 = 4.05;     ///< nuPlan/NAVSIM min_lon_accel = -4.05
  double max_lat_accel_mps2 = 4.89;     ///< nuPlan/NAVSIM max_abs_lat_accel
  double max_jerk_mps3 = 8.37;          ///< nuPlan/NAVSIM max_abs_mag_jerk
  double max_lon_jerk_mps3 = 4.13;      ///< nuPlan/NAVSIM max_abs_lon_jerk
  double max_yaw_rate_radps = 0.95;     ///< nuPlan/NAVSIM max_abs_yaw_rate
  double max_yaw_accel_radps2 = 1.93;   ///< nuPlan/NAVSIM max_abs_yaw_accel
  std::int64_t blocking = 0;            ///< 1: a comfort failure makes the candidate non-executable; 0: recorded only
};

/// kinematics.tracking: the embedded tracker (libcf/track: a kinematic bicycle driven by nuPlan's lateral LQR and a
/// longitudinal PI) follows the candidate within these errors at its samples (cfgen's addition, not in the paper;
/// docs/rules.md and docs/planner.md). The two error bounds are decision thresholds, the rest structural. The
/// tracked car is kinematics.feasibility's (same defaults and sources; a unit test keeps them equal); it has its
/// own fields because they change what the tracker measures, while the kinematics.* limits are decision thresholds
/// that `rederive` re-applies exactly.
struct TrackingConfig {
  std::int64_t enabled = 1;               ///< 1: every candidate is tracked and its error recorded; 0:
                                          ///< kinematics.tracking not applicable except under check_tracked
                                          ///< (--track); structural
  std::int64_t blocking = 0;              ///< 1: an error beyond the bounds makes the candidate non-executable
                                          ///< (set by --track); 0: recorded only (a warning), as comfort.blocking
  double max_lateral_error_m = 0.5;       ///< the clearance margin (Algorithm 1 line 10, 0.50 m): a car that cannot
                                          ///< come closer to the drawn motion voids the clearance certified on it;
                                          ///< 2.6x the tracker's worst on motions the bicycle itself drives (0.19 m)
  double max_longitudinal_error_m = 1.0;  ///< the stop-line margin (Algorithm 1 line 19, 1.0 m); 1.8x the tracker's
                                          ///< worst on motions the bicycle itself drives (0.54 m)
  std::int64_t step_us = 100'000;         ///< controller and integration step (0.1 s, nuPlan's); divides
                                          ///< rollout.sample_us; structural
  double max_steer_rate_radps = 0.9;      ///< front-wheel steering rate limit: ~770 deg/s at the steering wheel through
                                          ///< a 15:1 ratio, fast emergency steering; cfgen's choice, structural
  double max_jerk_mps3 = 25.0;            ///< acceleration rate limit: full braking (9 m/s^2) built up in 0.36 s, a
                                          ///< typical brake rise time; cfgen's choice, structural
  double wheelbase_m = 2.7;               ///< = kinematics.wheelbase_m (a compact car), structural
  double max_steer_rad = 0.6;             ///< = kinematics.max_steer_rad (3.98 m minimum radius), structural
  double max_accel_mps2 = 6.0;            ///< = kinematics.max_accel_mps2, structural
  double max_decel_mps2 = 9.0;            ///< = kinematics.max_decel_mps2 (full ABS braking), structural
};

/// All thresholds of the rule engine. Recorded (as JSON plus digest) with every output.
struct Thresholds {
  RolloutConfig rollout;
  ClearanceConfig clearance;
  TtcConfig ttc;
  DrivableAreaConfig drivable_area;
  SolidBoundaryConfig solid_boundary;
  WrongWayConfig wrong_way;
  StopLineConfig stop_line;
  BlockedLaneConfig blocked_lane;
  PedestrianConflictConfig pedestrian_conflict;
  RouteConfig route;
  ReactiveConfig reactive;
  KinematicsConfig kinematics;
  ComfortConfig comfort;
  TrackingConfig tracking;
};

}  // namespace cf::rules
