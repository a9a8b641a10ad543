#include "cf/geometry/line_gap.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "cf/geometry/error.hpp"
#include "cf/geometry/rollout.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

using test::repr;

TEST(LineGap, FrontEdgeCornersOnAnObliqueLine) {
  // Line x = 10 crossed along +x; box heading +x, front edge at x = 9, y in [-1, 1].
  const DirectedLine line{{10, 0}, {1, 0}};
  const OrientedBox b{{7, 0}, 0.0, 2.0, 1.0};
  EXPECT_DOUBLE_EQ(front_edge_gap(b, line).min_m, 1.0);
  EXPECT_DOUBLE_EQ(front_edge_gap(b, line).max_m, 1.0);
  // Yawed by 0.1 rad: one front corner is nearer by hw sin(0.1) than the midpoint.
  const OrientedBox y{{7, 0}, 0.1, 2.0, 1.0};
  const double mid = 10.0 - (7.0 + 2.0 * std::cos(0.1));
  EXPECT_NEAR(front_edge_gap(y, line).min_m, mid - std::sin(0.1), 1e-12);
  EXPECT_NEAR(front_edge_gap(y, line).max_m, mid + std::sin(0.1), 1e-12);
}

TEST(LineGap, RejectsBadInput) {
  const DirectedLine line{{10, 0}, {1, 0}};
  EXPECT_THROW(min_front_edge_gap(OrientedBox{{0, 0}, 0, 2, 1}, OrientedBox{{1, 0}, 0, 2, 1.5}, 0, 1, line), GeometryError);
  EXPECT_THROW(min_front_edge_gap(OrientedBox{{0, 0}, 0, 2, 1}, OrientedBox{{1, 0}, 0, 2, 1}, 0.6, 0.4, line), GeometryError);
}

TEST(LineGap, StateAtInterpolatesBetweenDenseStates) {
  const Rollout r = rollout_footprint({0, 4000000}, {Pose2{{0, 0}, 0}, Pose2{{40, 0}, 0}}, {10, 10}, 4, 2, 0);
  const RolloutState s = state_at(r, 1234567);
  EXPECT_NEAR(s.box.center.x(), 12.34567, 1e-9);
  EXPECT_DOUBLE_EQ(state_at(r, 1200000).box.center.x(), r.states[12].box.center.x());
  EXPECT_DOUBLE_EQ(state_at(r, -5).box.center.x(), 0.0);
}

// Property: the closed-form minimum equals a brute force sampled every 1e-5 of the interval (to the motion
// within half a sample), over random turning intervals, lines and sub-ranges; and it is invariant under a
// rigid motion with UTM-like offsets.
TEST(LineGapProperty, MinimumEqualsFineBruteForce) {
  test::Rng rng(0x5eed0901);
  int interior = 0;
  for (int c = 0; c < 400; ++c) {
    OrientedBox a = test::random_box(rng, 10, 2.5);
    OrientedBox b = a;
    b.center += Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3));
    b.yaw_rad = wrap_angle(a.yaw_rad + rng.uniform(-3.1, 3.1));
    const double th = rng.uniform(-3.14159, 3.14159);
    const DirectedLine line{{rng.uniform(-5, 5), rng.uniform(-5, 5)}, {std::cos(th), std::sin(th)}};
    double f0 = rng.uniform(0, 1), f1 = rng.uniform(0, 1);
    if (f0 > f1) std::swap(f0, f1);
    if (c % 4 == 0) f0 = 0, f1 = 1;
    const double got = min_front_edge_gap(a, b, f0, f1, line);
    double brute = std::numeric_limits<double>::infinity();
    constexpr int kN = 100000;
    for (int j = 0; j <= kN; ++j) {
      const double f = f0 + (f1 - f0) * j / kN;
      brute = std::min(brute, front_edge_gap(interpolate_box(a, b, f), line).min_m);
    }
    const double motion = ((b.center - a.center).norm() + std::hypot(a.half_length_m, a.half_width_m) *
                                                              std::abs(wrap_angle(b.yaw_rad - a.yaw_rad))) * (f1 - f0) / kN;
    SCOPED_TRACE("case " + std::to_string(c) + ": a " + repr(a) + " b " + repr(b) + " f " + repr(f0) + ".." + repr(f1));
    EXPECT_LE(got, brute + 1e-12);
    EXPECT_GE(got, brute - motion - 1e-12);
    const double ends = std::min(front_edge_gap(interpolate_box(a, b, f0), line).min_m,
                                 front_edge_gap(interpolate_box(a, b, f1), line).min_m);
    if (got < ends - 1e-3) ++interior;
    const Eigen::Rotation2Dd R(rng.uniform(-3, 3));
    const Eigen::Vector2d T(5.0e5, 4.3e6);
    auto move = [&](OrientedBox q) {
      q.center = R * q.center + T;
      q.yaw_rad = wrap_angle(q.yaw_rad + R.angle());
      return q;
    };
    const DirectedLine moved{R * line.point + T, R * line.normal};
    EXPECT_NEAR(min_front_edge_gap(move(a), move(b), f0, f1, moved), got, 1e-6);
  }
  EXPECT_GT(interior, 30);  // minima strictly between the range ends (where a dense check reads high)
}

}  // namespace
}  // namespace cf::geometry
