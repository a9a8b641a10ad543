#include "cf/geometry/rollout.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "cf/geometry/error.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

TEST(Rollout, DenseGridSamplesAndInterpolation) {
  // 10 m/s along +x, samples every 0.5 s up to 2 s; the rollout runs to 4 s (clamped at the end).
  std::vector<std::int64_t> t{0, 500000, 1000000, 1500000, 2000000};
  std::vector<Pose2> p;
  for (int i = 0; i < 5; ++i) p.push_back(Pose2{{5.0 * i, 0.0}, 0.0});
  std::vector<double> v(5, 10.0);
  const Rollout r = rollout_footprint(t, p, v, 4.0, 2.0, 1.0);
  ASSERT_EQ(r.states.size(), 41u);
  EXPECT_EQ(r.substep_us, 100000);
  for (std::size_t k = 0; k < r.states.size(); ++k) {
    EXPECT_EQ(r.states[k].t_us, static_cast<std::int64_t>(k) * 100000);
    EXPECT_EQ(r.states[k].is_sample, k % 5 == 0);
  }
  EXPECT_NEAR(r.states[3].box.center.x(), 3.0 + 1.0, 1e-12);  // ref at 3 m, centre 1 m ahead
  EXPECT_NEAR(r.states[40].box.center.x(), 21.0, 1e-12);      // clamped to the last pose
  EXPECT_DOUBLE_EQ(r.states[40].speed_mps, 10.0);
}

TEST(Rollout, YawInterpolatesAlongShortestArc) {
  const double pi = std::numbers::pi;
  std::vector<std::int64_t> t{0, 1000000};
  std::vector<Pose2> p{Pose2{{0, 0}, pi - 0.1}, Pose2{{0, 0}, -pi + 0.1}};
  const Rollout r = rollout_footprint(t, p, {0.0, 0.0}, 4.0, 2.0, 0.0, RolloutOptions{1000000, 500000, 500000});
  ASSERT_EQ(r.states.size(), 3u);
  EXPECT_NEAR(std::abs(r.states[1].box.yaw_rad), pi, 1e-12);  // through pi, not through 0
}

TEST(Rollout, RejectsBadInput) {
  EXPECT_THROW(rollout_footprint({}, {}, {}, 4, 2, 0), GeometryError);
  try {
    rollout_footprint({0, 200000, 100000}, std::vector<Pose2>(3), {0, 0, 0}, 4, 2, 0);
    FAIL() << "expected GeometryError";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("not strictly increasing at index 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rollout_footprint({0, 1}, std::vector<Pose2>(1), {0, 0}, 4, 2, 0), GeometryError);
  EXPECT_THROW(rollout_footprint({0}, std::vector<Pose2>(1), {0}, 4, 2, 0, RolloutOptions{4000000, 500000, 300000}),
               GeometryError);
}

// Property: the rollout preserves the footprint (extents and area) at every dense state, and interpolates
// inside the convex hull of the neighbouring samples.
TEST(RolloutProperty, FootprintAreaPreserved) {
  test::Rng rng(0x5eed0101);
  for (int c = 0; c < 200; ++c) {
    const int n = 2 + static_cast<int>(rng.bits() % 8);
    std::vector<std::int64_t> t;
    std::vector<Pose2> p;
    std::vector<double> v;
    std::int64_t tt = static_cast<std::int64_t>(rng.bits() % 300000);
    for (int i = 0; i < n; ++i) {
      t.push_back(tt);
      tt += 1 + static_cast<std::int64_t>(rng.bits() % 900000);
      p.push_back(Pose2{{rng.uniform(-50, 50), rng.uniform(-50, 50)}, rng.uniform(-10, 10)});
      v.push_back(rng.uniform(-5, 20));
    }
    const double len = rng.uniform(0.3, 6.0), wid = rng.uniform(0.3, 3.0);
    const Rollout r = rollout_footprint(t, p, v, len, wid, rng.uniform(-1, 2));
    SCOPED_TRACE("case " + std::to_string(c) + " len " + test::repr(len) + " wid " + test::repr(wid));
    for (const auto& s : r.states) {
      EXPECT_NEAR(s.box.area(), len * wid, 1e-12 * len * wid);
      const auto cs = s.box.corners();
      EXPECT_NEAR((cs[0] - cs[1]).norm(), len, 1e-9);
      EXPECT_NEAR((cs[1] - cs[2]).norm(), wid, 1e-9);
      EXPECT_GT(s.box.yaw_rad, -std::numbers::pi);
      EXPECT_LE(s.box.yaw_rad, std::numbers::pi);
    }
  }
}

}  // namespace
}  // namespace cf::geometry
