#include "cf/geometry/box.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "property.hpp"

namespace cf::geometry {
namespace {

using test::repr;

// ---- FCL as an independent oracle (3-D boxes of equal height, rotated about z) ----
fcl::CollisionObjectd fcl_object(const OrientedBox& b) {
  auto shape = std::make_shared<fcl::Boxd>(2.0 * b.half_length_m, 2.0 * b.half_width_m, 1.0);
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = Eigen::AngleAxisd(b.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tf.translation() = Eigen::Vector3d(b.center.x(), b.center.y(), 0.0);
  return fcl::CollisionObjectd(shape, tf);
}
double fcl_distance(const OrientedBox& a, const OrientedBox& b) {
  auto oa = fcl_object(a), ob = fcl_object(b);
  fcl::DistanceRequestd req;
  req.gjk_solver_type = fcl::GST_INDEP;
  req.distance_tolerance = 1e-9;
  fcl::DistanceResultd res;
  fcl::distance(&oa, &ob, req, res);
  return res.min_distance;
}
bool fcl_collide(const OrientedBox& a, const OrientedBox& b) {
  auto oa = fcl_object(a), ob = fcl_object(b);
  fcl::CollisionRequestd req;
  fcl::CollisionResultd res;
  fcl::collide(&oa, &ob, req, res);
  return res.isCollision();
}

OrientedBox rigid(const OrientedBox& b, double rot_rad, const Eigen::Vector2d& t) {
  const Eigen::Rotation2Dd R(rot_rad);
  OrientedBox r = b;
  r.center = R * b.center + t;
  r.yaw_rad = wrap_angle(b.yaw_rad + rot_rad);
  return r;
}

// cos_sin's memo returns exactly std::cos / std::sin: on random yaws, repeated ones (hits), yaws whose keys share
// a table slot (evictions), +0 / -0 and the zeroed table's reserved NaN (which must not read a zero entry as
// (0, 0)), from two threads at once (each has its own table).
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

::testing::AssertionResult memo_matches(double a) {
  const auto [c, s] = cos_sin(a);
  if ((same_bits(c, std::cos(a)) && same_bits(s, std::sin(a))) || (std::isnan(a) && std::isnan(c) && std::isnan(s)))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "yaw " << repr(a) << ": (" << repr(c) << ", " << repr(s) << ")";
}

void check_memo_on(std::uint32_t seed, int& failures) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> yaw(-4.0, 4.0);
  std::vector<double> seen;
  for (int i = 0; i < 20000; ++i) {
    const double a = (i % 3 == 0 && !seen.empty()) ? seen[rng() % seen.size()] : yaw(rng);
    seen.push_back(a);
    if (!memo_matches(a)) ++failures;
  }
}

TEST(CosSinMemo, EqualsStdCosSinBitForBitAcrossHitsEvictionsAndThreads) {
  const double reserved = std::bit_cast<double>(std::uint64_t{0x7FF8'0000'0000'0D1Bull});
  ASSERT_TRUE(std::isnan(reserved));
  // Before any other lookup in this thread's table too: a fresh thread.
  std::thread([&] {
    EXPECT_TRUE(memo_matches(reserved));
    EXPECT_TRUE(memo_matches(0.0));
    EXPECT_TRUE(memo_matches(-0.0));
  }).join();
  EXPECT_TRUE(memo_matches(reserved));
  EXPECT_TRUE(memo_matches(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_TRUE(memo_matches(0.0));
  EXPECT_TRUE(memo_matches(-0.0));
  EXPECT_TRUE(memo_matches(std::numbers::pi));
  int f0 = 0, f1 = 0;
  std::thread t([&] { check_memo_on(7, f1); });
  check_memo_on(3, f0);
  t.join();
  EXPECT_EQ(f0, 0);
  EXPECT_EQ(f1, 0);
}

TEST(Box, CornersAreCounterClockwiseFromFrontLeft) {
  const OrientedBox b = footprint_box(Pose2{{1.0, 2.0}, std::numbers::pi / 2}, 4.0, 2.0, 1.5);
  EXPECT_NEAR(b.center.x(), 1.0, 1e-12);
  EXPECT_NEAR(b.center.y(), 3.5, 1e-12);
  const auto c = b.corners();
  // Heading +y: front-left is at (-1, +2) from the centre.
  EXPECT_NEAR(c[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(c[0].y(), 5.5, 1e-12);
  EXPECT_NEAR(c[1].x(), 0.0, 1e-12);  // rear-left
  EXPECT_NEAR(c[1].y(), 1.5, 1e-12);
  EXPECT_NEAR(c[2].x(), 2.0, 1e-12);  // rear-right
  EXPECT_NEAR(c[3].y(), 5.5, 1e-12);  // front-right
  EXPECT_DOUBLE_EQ(b.area(), 8.0);
}

TEST(Box, DistanceKnownCases) {
  const OrientedBox a{{0, 0}, 0.0, 1.0, 1.0};
  EXPECT_DOUBLE_EQ(distance(a, OrientedBox{{3, 0}, 0.0, 1.0, 1.0}), 1.0);
  EXPECT_NEAR(distance(a, OrientedBox{{3, 3}, 0.0, 1.0, 1.0}), std::sqrt(2.0), 1e-12);
  // A diamond whose tip points at a's right face, 0.5 m away.
  const double r = std::sqrt(2.0);
  EXPECT_NEAR(distance(a, OrientedBox{{1.5 + r, 0.2}, std::numbers::pi / 4, 1.0, 1.0}), 0.5, 1e-12);
  // Touching counts as overlapping (closed boxes).
  EXPECT_TRUE(overlaps(a, OrientedBox{{2, 0}, 0.0, 1.0, 1.0}));
  EXPECT_EQ(distance(a, OrientedBox{{2, 0}, 0.0, 1.0, 1.0}), 0.0);
  // A cross (no corner inside the other box) still overlaps.
  const OrientedBox thin_x{{0, 0}, 0.0, 5.0, 0.1}, thin_y{{0, 0}, std::numbers::pi / 2, 5.0, 0.1};
  EXPECT_TRUE(overlaps(thin_x, thin_y));
  EXPECT_EQ(distance(thin_x, thin_y), 0.0);
}

TEST(Box, SignedDistanceIsMinusPenetrationDepth) {
  const OrientedBox a{{0, 0}, 0.0, 1.0, 1.0};
  EXPECT_NEAR(signed_distance(a, OrientedBox{{1.7, 0.5}, 0.0, 1.0, 1.0}), -0.3, 1e-12);
  EXPECT_NEAR(signed_distance(a, OrientedBox{{3.0, 0.0}, 0.0, 1.0, 1.0}), 1.0, 1e-12);
}

// Property: distance agrees with FCL, is symmetric, invariant under a common rigid motion, and zero exactly
// when the boxes overlap (FCL collision as the oracle).
TEST(BoxProperty, DistanceMatchesFclSymmetricRigidInvariant) {
  test::Rng rng(0x5eed0001);
  int overlapping = 0;
  for (int i = 0; i < 600; ++i) {
    const OrientedBox a = test::random_box(rng, 4.0, 2.5), b = test::random_box(rng, 4.0, 2.5);
    SCOPED_TRACE("a = " + repr(a) + ", b = " + repr(b));
    const double d = distance(a, b);
    EXPECT_EQ(d, distance(b, a));
    EXPECT_EQ(d == 0.0, overlaps(a, b));
    const double rot = rng.uniform(-3.0, 3.0);
    const Eigen::Vector2d t(rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3));
    EXPECT_NEAR(distance(rigid(a, rot, t), rigid(b, rot, t)), d, 1e-9);
    EXPECT_EQ(overlaps(rigid(a, rot, t), rigid(b, rot, t)), overlaps(a, b));
    if (d > 1e-6) {
      EXPECT_FALSE(fcl_collide(a, b));
      EXPECT_NEAR(fcl_distance(a, b), d, 1e-5);
    } else {
      ++overlapping;
      EXPECT_TRUE(fcl_collide(a, b));
    }
  }
  EXPECT_GT(overlapping, 50);  // both branches are exercised
}

// Property: for overlapping boxes, -signed_distance is the smallest translation that separates them
// (checked against a brute-force search over 720 directions with bisection).
TEST(BoxProperty, PenetrationDepthMatchesBruteForce) {
  test::Rng rng(0x5eed0002);
  int checked = 0;
  for (int i = 0; i < 200 && checked < 60; ++i) {
    const OrientedBox a = test::random_box(rng, 1.5, 2.0), b = test::random_box(rng, 1.5, 2.0);
    if (!overlaps(a, b)) continue;
    ++checked;
    SCOPED_TRACE("a = " + repr(a) + ", b = " + repr(b));
    double brute = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 720; ++k) {
      const double th = 2.0 * std::numbers::pi * k / 720.0;
      const Eigen::Vector2d dir(std::cos(th), std::sin(th));
      double lo = 0.0, hi = 20.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        OrientedBox m = b;
        m.center += mid * dir;
        (overlaps(a, m) ? lo : hi) = mid;
      }
      brute = std::min(brute, hi);
    }
    const double depth = -signed_distance(a, b);
    EXPECT_LE(depth, brute + 1e-9);
    EXPECT_GE(depth, brute * std::cos(std::numbers::pi / 720.0) - 1e-9);
  }
  EXPECT_GE(checked, 60);
}

}  // namespace
}  // namespace cf::geometry
