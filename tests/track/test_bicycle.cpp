// The kinematic bicycle against closed-form motion: constant steering is a circle of radius L / tan(delta),
// constant acceleration on a straight line is x = v t + a t^2 / 2; brakes stop the car without reversing it;
// the input limits clamp magnitude and rate.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "cf/track/bicycle.hpp"

namespace cf::track {
namespace {

/// Uniform in [lo, hi) from the engine's raw output (std distributions differ between standard libraries).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

TEST(Bicycle, ConstantSteeringDrivesTheCircleOfRadiusLOverTanDelta) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const double L = uniform(rng, 2.0, 3.5), delta = uniform(rng, -0.6, 0.6), v = uniform(rng, 0.5, 30.0);
    const double dt = uniform(rng, 0.01, 0.2);
    BicycleState s;
    s.pose = Pose2{{uniform(rng, -50, 50), uniform(rng, -50, 50)}, uniform(rng, -3.1, 3.1)};
    s.speed_mps = v;
    const Pose2 p0 = s.pose;
    if (std::abs(delta) < 1e-3) continue;
    const double R = L / std::tan(delta);  // signed: > 0 turns left
    const Eigen::Vector2d centre = p0.position + R * Eigen::Vector2d(-std::sin(p0.yaw_rad), std::cos(p0.yaw_rad));
    for (int k = 1; k <= 40; ++k) {
      s = step(s, BicycleInput{0.0, delta}, L, dt);
      const double theta = v * k * dt / R;  // heading change so far
      const Eigen::Vector2d expected =
          centre + R * Eigen::Vector2d(std::sin(p0.yaw_rad + theta), -std::cos(p0.yaw_rad + theta));
      ASSERT_NEAR((s.pose.position - centre).norm(), std::abs(R), 1e-9 * (1.0 + std::abs(R)))
          << "L " << L << " delta " << delta << " v " << v << " dt " << dt << " step " << k;
      ASSERT_NEAR((s.pose.position - expected).norm(), 0.0, 1e-8 * (1.0 + v * k * dt));
      ASSERT_NEAR(wrap_angle(s.pose.yaw_rad - p0.yaw_rad - theta), 0.0, 1e-9);
      ASSERT_EQ(s.speed_mps, v);
    }
  }
}

TEST(Bicycle, ConstantAccelerationOnAStraightLine) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const double v0 = uniform(rng, 5.0, 20.0), a = uniform(rng, -1.0, 3.0), dt = uniform(rng, 0.01, 0.1);
    const double yaw = uniform(rng, -3.1, 3.1);
    BicycleState s;
    s.pose.yaw_rad = yaw;
    s.speed_mps = v0;
    for (int k = 1; k <= 40; ++k) {
      s = step(s, BicycleInput{a, 0.0}, 2.7, dt);
      const double t = k * dt, x = v0 * t + 0.5 * a * t * t;
      ASSERT_NEAR(s.pose.position.x(), x * std::cos(yaw), 1e-9 * (1 + x));
      ASSERT_NEAR(s.pose.position.y(), x * std::sin(yaw), 1e-9 * (1 + x));
      ASSERT_NEAR(s.speed_mps, v0 + a * t, 1e-12 * (1 + v0));
      ASSERT_NEAR(wrap_angle(s.pose.yaw_rad - yaw), 0.0, 1e-15);
    }
  }
}

TEST(Bicycle, BrakingStopsWithoutReversing) {
  BicycleState s;
  s.speed_mps = 3.0;
  // 3 m/s at -6 m/s^2 stops after 0.5 s and 0.75 m; a 1 s step ends there at rest.
  s = step(s, BicycleInput{-6.0, 0.0}, 2.7, 1.0);
  EXPECT_DOUBLE_EQ(s.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(s.pose.position.x(), 0.75);
  EXPECT_EQ(s.accel_mps2, 0.0);  // the brakes hold it: no deceleration left to build reverse speed from
  // Landing exactly on zero is a stop too.
  BicycleState exact;
  exact.speed_mps = 3.0;
  exact.accel_mps2 = -5.0;
  exact = step(exact, BicycleInput{-6.0, 0.0}, 2.7, 0.5);
  EXPECT_EQ(exact.speed_mps, 0.0);
  EXPECT_EQ(exact.accel_mps2, 0.0);
  // From a standstill a negative acceleration drives backwards.
  s = step(s, BicycleInput{-2.0, 0.0}, 2.7, 1.0);
  EXPECT_DOUBLE_EQ(s.speed_mps, -2.0);
  EXPECT_DOUBLE_EQ(s.pose.position.x(), -0.25);
  // And braking while reversing stops it too.
  s = step(s, BicycleInput{4.0, 0.0}, 2.7, 1.0);
  EXPECT_DOUBLE_EQ(s.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(s.pose.position.x(), -0.75);
}

TEST(Bicycle, InputLimitsClampRateThenMagnitude) {
  BicycleLimits lim;  // 0.6 rad, 0.9 rad/s, +6 / -9 m/s^2, 25 m/s^3
  BicycleState s;
  s.steer_rad = 0.55;
  s.accel_mps2 = -8.0;
  BicycleInput u = limit_input(s, BicycleInput{-20.0, 2.0}, lim, 0.1);
  EXPECT_DOUBLE_EQ(u.steer_rad, 0.6);        // rate allows 0.64, magnitude 0.6
  EXPECT_DOUBLE_EQ(u.accel_mps2, -9.0);      // rate allows -10.5, magnitude -9
  u = limit_input(s, BicycleInput{5.0, -2.0}, lim, 0.1);
  EXPECT_NEAR(u.steer_rad, 0.46, 1e-12);     // 0.9 rad/s x 0.1 s below 0.55
  EXPECT_NEAR(u.accel_mps2, -5.5, 1e-12);    // 25 m/s^3 x 0.1 s above -8
  u = limit_input(s, BicycleInput{-8.1, 0.5}, lim, 0.1);
  EXPECT_DOUBLE_EQ(u.steer_rad, 0.5);        // within both: unchanged
  EXPECT_DOUBLE_EQ(u.accel_mps2, -8.1);
}

}  // namespace
}  // namespace cf::track
