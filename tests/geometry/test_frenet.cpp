#include "cf/geometry/frenet.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "cf/geometry/error.hpp"
#include "cf/geometry/polygon.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

TEST(Frenet, StraightProjectionAndExtension) {
  const FrenetFrame f(Polyline2{{0, 0}, {10, 0}, {10, 10}});
  EXPECT_DOUBLE_EQ(f.length_m(), 20.0);
  auto p = f.project({3, 2});
  EXPECT_DOUBLE_EQ(p.s_m, 3.0);
  EXPECT_DOUBLE_EQ(p.d_m, 2.0);
  p = f.project({-1, -0.5});  // before the start: the first segment is extended
  EXPECT_DOUBLE_EQ(p.s_m, -1.0);
  EXPECT_DOUBLE_EQ(p.d_m, -0.5);
  p = f.project({11, 12});  // beyond the end
  EXPECT_DOUBLE_EQ(p.s_m, 22.0);
  EXPECT_DOUBLE_EQ(p.d_m, -1.0);
  EXPECT_TRUE(f.point_at(15, 1).isApprox(Eigen::Vector2d(9, 5)));
  EXPECT_TRUE(f.point_at(-2, 0).isApprox(Eigen::Vector2d(-2, 0)));
  EXPECT_DOUBLE_EQ(f.heading_at(15), std::numbers::pi / 2);
}

TEST(Frenet, RejectsDegenerateLines) {
  EXPECT_THROW(FrenetFrame(Polyline2{{0, 0}}), GeometryError);
  EXPECT_THROW(FrenetFrame(Polyline2{{0, 0}, {1, 1}, {1, 1}}), GeometryError);
}

TEST(Frenet, CurvatureOfCircle) {
  for (double sign : {1.0, -1.0}) {
    Polyline2 arc;
    for (int i = 0; i <= 90; ++i) {
      const double a = i * std::numbers::pi / 180.0;  // quarter circle of radius 20, turning left for sign > 0
      arc.emplace_back(20 * std::sin(a), sign * (20 - 20 * std::cos(a)));
    }
    const FrenetFrame f(arc);
    EXPECT_NEAR(f.curvature_at(10.0), sign / 20.0, 1e-3 / 20.0);
    EXPECT_NEAR(f.length_m(), 20 * std::numbers::pi / 2, 1e-2);
  }
}

// Property: point_at and project are inverse wherever the offset point's nearest polyline point is the
// one it was built from (checked against a brute-force distance).
TEST(FrenetProperty, RoundTrip) {
  test::Rng rng(0x5eed0601);
  Polyline2 zig;
  for (int i = 0; i < 12; ++i) zig.emplace_back(5.0 * i, (i % 2) ? 2.0 : -1.0);
  const FrenetFrame f(zig);
  int checked = 0;
  for (int c = 0; c < 1000; ++c) {
    const double s = rng.uniform(0, f.length_m()), d = rng.uniform(-3, 3);
    const Eigen::Vector2d q = f.point_at(s, d);
    if (std::abs(point_polyline_distance(q, zig) - std::abs(d)) > 1e-9) continue;
    ++checked;
    const FrenetPoint p = f.project(q);
    EXPECT_NEAR(p.s_m, s, 1e-9) << "s " << test::repr(s) << " d " << test::repr(d);
    EXPECT_NEAR(p.d_m, d, 1e-9) << "s " << test::repr(s) << " d " << test::repr(d);
  }
  EXPECT_GT(checked, 300);
}

}  // namespace
}  // namespace cf::geometry
