// Kinematic bicycle, exact zero-order-hold integration (see bicycle.hpp).
#include "cf/track/bicycle.hpp"

#include <algorithm>
#include <cmath>

namespace cf::track {
namespace {

/// sin(x) / x, with its Taylor series near 0 (the chord of a nearly straight arc).
double sinc(double x) {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

}  // namespace

BicycleInput limit_input(const BicycleState& s, const BicycleInput& command, const BicycleLimits& lim, double dt_s) {
  BicycleInput u;
  const double da = lim.max_jerk_mps3 * dt_s, dd = lim.max_steer_rate_radps * dt_s;
  u.accel_mps2 = std::clamp(command.accel_mps2, s.accel_mps2 - da, s.accel_mps2 + da);
  u.accel_mps2 = std::clamp(u.accel_mps2, -lim.max_decel_mps2, lim.max_accel_mps2);
  u.steer_rad = std::clamp(command.steer_rad, s.steer_rad - dd, s.steer_rad + dd);
  u.steer_rad = std::clamp(u.steer_rad, -lim.max_steer_rad, lim.max_steer_rad);
  return u;
}

BicycleState step(const BicycleState& s, const BicycleInput& u, double wheelbase_m, double dt_s) {
  const double v0 = s.speed_mps, a = u.accel_mps2;
  double arc = v0 * dt_s + 0.5 * a * dt_s * dt_s;  // signed arc length
  double v1 = v0 + a * dt_s;
  // Braking to or through zero: stopped at t = -v0 / a, where the brakes hold the car: its acceleration is 0
  // from then on (it does not keep decelerating into reverse; a new acceleration builds up from 0).
  const bool stops = (v0 > 0.0 && v1 <= 0.0) || (v0 < 0.0 && v1 >= 0.0);
  if (stops) {
    arc = -v0 * v0 / (2.0 * a);
    v1 = 0.0;
  }
  const double curvature = std::tan(u.steer_rad) / wheelbase_m;
  const double half = 0.5 * curvature * arc;
  const double chord = arc * sinc(half);
  const double dir = s.pose.yaw_rad + half;
  BicycleState n;
  n.pose.position = s.pose.position + chord * Eigen::Vector2d(std::cos(dir), std::sin(dir));
  n.pose.yaw_rad = wrap_angle(s.pose.yaw_rad + 2.0 * half);
  n.speed_mps = v1;
  n.accel_mps2 = stops ? 0.0 : a;
  n.steer_rad = u.steer_rad;
  return n;
}

}  // namespace cf::track
