#pragma once
// cf::track::track — the embedded tracker: can a car actually follow a requested trajectory?
//
// The requested trajectory (t0 and its samples, e.g. the 8 targets at 0.5 s, the samples kinematics.feasibility
// checks) is the reference. Between two samples the controller follows the cubic Hermite curve through both
// sample positions with the sample headings as tangents (the motion kinematics.feasibility bounds, made C1: the
// rollout's straight chord with a separately interpolated heading cannot be driven exactly by any car, and a
// tracker told to follow it cuts every corner), timed by the speed profile with linearly varying acceleration
// that matches the requested speeds at the samples and covers each chord on time (the requested speeds first
// scaled, per sample, by how much longer the chords are than the distance they cover: cfgen's planner records
// longitudinal speeds that ignore a lateral shift). A kinematic bicycle (bicycle.hpp) starting in the
// requested t0 pose and speed, steering and accelerating as the first interval does on average is driven along it,
// every `step_us` (0.1 s), by a tracking controller:
//  * lateral: the one-step LQR of nuPlan's LQRTracker, which NAVSIM's PDM planner and scorer use to track their
//    proposals (nuplan-devkit nuplan/planning/simulation/controller/tracker/lqr.py, `_lateral_lqr_controller`,
//    `_solve_one_step_lqr`): the error state [lateral error, heading error, curvature], linearised about the
//    reference speed and curvature over a lookahead, with the steering rate held constant over the lookahead and
//    chosen to minimise q_lat e_y^2 + q_heading e_psi^2 + q_curv kappa^2 at its end + r (steer rate)^2.
//    nuPlan's state weights (1, 10, 0); its 1 s lookahead and r = 1 lag behind 0.5 s targets (on random
//    bicycle motions the median lateral error is 0.49 m), so cfgen looks 0.3 s ahead with r = 0.01 (0.09 m;
//    docs/planner.md). The curvature state makes the heading dynamics linear (nuPlan linearises
//    tan(delta) = delta); the input is converted to a steering rate with d kappa / d delta = 1 / (L cos^2 delta).
//  * longitudinal: a PI speed controller with acceleration feed-forward, a = a_ref + k_p (v_ref - v) + k_i e_s,
//    the integral of the speed error being the along-track position error e_s (reference ahead > 0), critically
//    damped at 1 rad/s (k_p = 2 1/s, k_i = 1 1/s^2); below nuPlan's stopping velocity (0.2 m/s, both the car and
//    the reference) nuPlan's stopping controller a = -0.5 (v - v_ref) holds the car, blended linearly with the PI
//    between 0.2 and 0.4 m/s (nuPlan switches; a switch made the result depend on rounding). At a stop the
//    brakes hold the car (bicycle.hpp): it does not reverse out of its last deceleration.
// Inputs pass the bicycle's magnitude and rate limits before each step. The tracking error is measured at the
// requested samples after t0: the tracked rear-axle position minus the requested one, along (longitudinal) and
// across (lateral) the requested heading.

#include <cstdint>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"
#include "cf/track/bicycle.hpp"

namespace cf::track {

/// Everything the tracker needs. cf_rules builds it from the thresholds (rules::tracker_config).
struct TrackerConfig {
  BicycleLimits limits;                 ///< wheelbase and actuator limits
  std::int64_t step_us = 100'000;       ///< controller and integration step (0.1 s, nuPlan's discretization_time)
  std::int64_t horizon_us = 4'000'000;  ///< requested samples after this are ignored
  double min_step_m = 0.2;              ///< initial steering from heading change / max(first chord, this)
  int lookahead_steps = 3;              ///< LQR lookahead (x step_us = 0.3 s; nuPlan: 10 = 1 s, see the file comment)
  double q_lateral = 1.0;               ///< nuPlan q_lateral[0] (lateral error, 1/m^2)
  double q_heading = 10.0;              ///< nuPlan q_lateral[1] (heading error, 1/rad^2)
  double q_curvature = 0.0;             ///< nuPlan q_lateral[2] (steering state; 0 = free)
  double r_steer_rate = 0.01;           ///< steering-rate weight (s^2/rad^2; nuPlan r_lateral = 1, see the file comment)
  double speed_gain_1ps = 2.0;          ///< k_p (critically damped at 1 rad/s with k_i)
  double station_gain_1ps2 = 1.0;       ///< k_i (along-track position error)
  double stopping_speed_mps = 0.2;      ///< nuPlan stopping_velocity (pure stopping below, PI above twice it)
  double stopping_gain_1ps = 0.5;       ///< nuPlan stopping_proportional_gain
};

/// Tracking error at one requested sample (tracked minus requested, in the requested pose's frame).
struct SampleError {
  std::int64_t t_us = 0;
  double lateral_m = 0.0;       ///< left of the requested heading > 0
  double longitudinal_m = 0.0;  ///< ahead > 0
  double heading_rad = 0.0;     ///< tracked minus requested heading, wrapped
};

/// The tracked motion and its error.
struct TrackResult {
  std::vector<std::int64_t> t_us;     ///< tick times 0, step, 2 step, ..., the last requested sample time
  std::vector<BicycleState> states;   ///< state at each tick (its accel/steer: the inputs applied before it)
  std::vector<SampleError> errors;    ///< one per valid requested sample in (0, horizon], in time order
  double max_lateral_error_m = 0.0;       ///< max |lateral| over `errors`
  double max_longitudinal_error_m = 0.0;  ///< max |longitudinal| over `errors`
  double max_heading_error_rad = 0.0;     ///< max |heading| over `errors` (informative)

  /// The tracked state at t_us (linear between ticks, heading along the shortest arc; clamped to the ticks).
  BicycleState state_at(std::int64_t t_us) const;
  /// The tracked motion as a trajectory on the grid 0, sample_us, 2 sample_us, ... up to the last tick (and
  /// the last tick itself when it is off the grid): what the rules check under --track.
  cf::scene::Trajectory resampled(std::int64_t sample_us) const;
};

/// Why `requested` cannot be tracked as input: every problem, with JSON pointers into a cfgen.trajectory
/// document (/t_us/k, /poses/k, /speed_mps/k): non-finite values, non-increasing times, a first sample not at
/// t0 (t_us 0), fewer than two valid samples in [0, horizon_us]. Empty when it can be tracked.
std::vector<cf::Diagnostic> tracking_input_problems(const cf::scene::Trajectory& requested, std::int64_t horizon_us);

/// Tracks `requested` (see the file comment). Fails with tracking_input_problems' diagnostics (file unset).
/// Deterministic; allocation is proportional to the number of ticks.
cf::Result<TrackResult> track(const cf::scene::Trajectory& requested, const TrackerConfig& config);

}  // namespace cf::track
