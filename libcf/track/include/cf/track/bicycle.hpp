#pragma once
// cf::track kinematic bicycle model (reference point = rear axle), the plant of the embedded tracker.
//
//   x' = v cos(yaw),  y' = v sin(yaw),  yaw' = v tan(delta) / L,  v' = a
//
// Inputs: longitudinal acceleration a (m/s^2) and front-wheel steering angle delta (rad), both held constant over
// a step (zero-order hold) and both limited in magnitude and rate (BicycleLimits). With constant inputs the path
// is a circle (or a line) of curvature tan(delta) / L traversed by the signed arc length s(t) = v t + a t^2 / 2,
// so `step` integrates exactly (no Euler error): a constant steering angle gives the circle of radius
// L / tan(delta), a constant acceleration on a straight line gives x = v t + a t^2 / 2 to rounding.
// Brakes do not reverse the car: a deceleration that would carry the speed through zero stops it (v = 0) for
// the rest of the step; from a standstill a negative acceleration drives backwards.

#include <cstdint>

#include "cf/base/pose.hpp"

namespace cf::track {

/// State of the bicycle at its rear axle.
struct BicycleState {
  Pose2 pose;              ///< rear-axle position (m) and heading (rad), world frame
  double speed_mps = 0.0;  ///< signed speed along the heading
  double accel_mps2 = 0.0; ///< acceleration applied over the last step (input state, for the rate limit); 0
                           ///< when the step ended at a stop (the brakes hold the car)
  double steer_rad = 0.0;  ///< front-wheel steering angle applied over the last step (input state)
};

/// Actuator limits. Magnitudes: accel in [-max_decel_mps2, max_accel_mps2], |steer| <= max_steer_rad;
/// rates: |d accel / dt| <= max_jerk_mps3, |d steer / dt| <= max_steer_rate_radps. All > 0.
struct BicycleLimits {
  double wheelbase_m = 2.7;
  double max_steer_rad = 0.6;
  double max_steer_rate_radps = 0.9;
  double max_accel_mps2 = 6.0;
  double max_decel_mps2 = 9.0;
  double max_jerk_mps3 = 25.0;
};

/// Commanded inputs for one step (before limiting).
struct BicycleInput {
  double accel_mps2 = 0.0;
  double steer_rad = 0.0;
};

/// The commanded input after the rate limits (relative to the state's current inputs over dt_s) and the
/// magnitude limits.
BicycleInput limit_input(const BicycleState& s, const BicycleInput& command, const BicycleLimits& lim, double dt_s);

/// Exact zero-order-hold integration of the bicycle over dt_s (> 0) with the input applied as given (call
/// limit_input first to respect the limits); the returned state carries the applied input.
BicycleState step(const BicycleState& s, const BicycleInput& applied, double wheelbase_m, double dt_s);

}  // namespace cf::track
