#include "cf/geometry/polygon.hpp"

#include <gtest/gtest.h>

#include "property.hpp"

namespace cf::geometry {
namespace {

Polygon2 square(double x0, double y0, double s) { return Polygon2{{{x0, y0}, {x0 + s, y0}, {x0 + s, y0 + s}, {x0, y0 + s}}}; }

TEST(Polygon, SignedAreaAndOrientation) {
  const Polygon2 ccw = square(0, 0, 2);
  EXPECT_DOUBLE_EQ(signed_area(ccw), 4.0);
  const Polygon2 cw = oriented(ccw, false);
  EXPECT_DOUBLE_EQ(signed_area(cw), -4.0);
  EXPECT_EQ(oriented(cw, true).vertices, oriented(ccw, true).vertices);
}

TEST(Polygon, SimplicityProblems) {
  EXPECT_TRUE(is_simple(square(0, 0, 1)));
  EXPECT_FALSE(simplicity_problem(square(0, 0, 1)).has_value());
  const Polygon2 bowtie{{{0, 0}, {1, 1}, {1, 0}, {0, 1}}};
  ASSERT_TRUE(simplicity_problem(bowtie).has_value());
  EXPECT_EQ(*simplicity_problem(bowtie), "self-intersecting at (0.5, 0.5) (edges 0 and 2)");
  EXPECT_EQ(*simplicity_problem(Polygon2{{{0, 0}, {1, 0}}}), "fewer than 3 vertices (2)");
  const auto rep = simplicity_problem(Polygon2{{{0, 0}, {1, 0}, {1, 0}, {0, 1}}});
  ASSERT_TRUE(rep.has_value());
  EXPECT_EQ(rep->rfind("repeated vertex 2", 0), 0u) << *rep;
  // A spike folding back along itself.
  const auto fold = simplicity_problem(Polygon2{{{0, 0}, {2, 0}, {1, 0}, {1, 1}}});
  ASSERT_TRUE(fold.has_value());
  EXPECT_EQ(fold->rfind("self-intersecting", 0), 0u) << *fold;
}

TEST(Polygon, ContainsWithBoundaryAndHoles) {
  const PolygonWithHoles2 p{square(0, 0, 10), {oriented(square(4, 4, 2), false)}};
  EXPECT_TRUE(contains(p, Eigen::Vector2d(1, 1)));
  EXPECT_TRUE(contains(p, Eigen::Vector2d(10, 5)));  // outer boundary
  EXPECT_FALSE(contains(p, Eigen::Vector2d(5, 5)));  // in the hole
  EXPECT_TRUE(contains(p, Eigen::Vector2d(4, 5)));   // hole boundary
  EXPECT_FALSE(contains(p, Eigen::Vector2d(11, 5)));
}

TEST(Polygon, BoxPolygonAndPolylineDistance) {
  const Polygon2 sq = square(0, 0, 10);
  EXPECT_TRUE(intersects(OrientedBox{{5, 5}, 0.3, 1, 1}, sq));    // box inside
  EXPECT_TRUE(intersects(OrientedBox{{5, 5}, 0.0, 20, 20}, sq));  // polygon inside box
  EXPECT_DOUBLE_EQ(distance(OrientedBox{{13, 5}, 0.0, 1, 1}, sq), 2.0);
  EXPECT_DOUBLE_EQ(distance(OrientedBox{{5, 5}, 0.0, 1, 1}, sq), 0.0);
  const Polyline2 line{{0, 3}, {10, 3}};
  EXPECT_DOUBLE_EQ(distance(OrientedBox{{5, 0}, 0.0, 2, 1}, line), 2.0);
  EXPECT_DOUBLE_EQ(distance(OrientedBox{{5, 2.5}, 0.0, 2, 1}, line), 0.0);
  EXPECT_DOUBLE_EQ(point_polyline_distance({12, 3}, line), 2.0);
  EXPECT_DOUBLE_EQ(point_segment_distance({5, 7}, {0, 3}, {10, 3}), 4.0);
}

// Property: orientation fixing is idempotent and reversal-invariant; the box-polygon distance is zero
// exactly when they intersect, and never more than the distance to any sampled boundary point.
TEST(PolygonProperty, OrientationIdempotentAndDistanceConsistent) {
  test::Rng rng(0x5eed0301);
  for (int c = 0; c < 300; ++c) {
    // A random star-shaped (hence simple) polygon.
    Polygon2 p;
    const int n = 3 + static_cast<int>(rng.bits() % 20);
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * 3.141592653589793 * (i + rng.uniform(0.1, 0.9)) / n;
      const double r = rng.uniform(1, 8);
      p.vertices.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    if (rng.bits() % 2) p = oriented(p, false);
    SCOPED_TRACE("case " + std::to_string(c));
    EXPECT_TRUE(is_simple(p));
    for (bool ccw : {true, false}) {
      const Polygon2 o = oriented(p, ccw);
      EXPECT_EQ(oriented(o, ccw).vertices, o.vertices);
      EXPECT_EQ(signed_area(o) > 0, ccw);
      EXPECT_NEAR(std::abs(signed_area(o)), std::abs(signed_area(p)), 1e-9);
    }
    const OrientedBox b = test::random_box(rng, 10, 2);
    const double d = distance(b, p);
    EXPECT_EQ(d == 0.0, intersects(b, p)) << test::repr(b);
    for (std::size_t i = 0; i < p.vertices.size(); ++i) {
      const auto& a = p.vertices[i];
      const auto& e = p.vertices[(i + 1) % p.vertices.size()];
      for (int k = 0; k <= 20; ++k) {
        const Eigen::Vector2d q = a + (e - a) * (k / 20.0);
        const Eigen::Vector2d r = q - b.center;
        const double dx = std::max(std::abs(r.dot(b.axis_x())) - b.half_length_m, 0.0);
        const double dy = std::max(std::abs(r.dot(b.axis_y())) - b.half_width_m, 0.0);
        EXPECT_LE(d, std::hypot(dx, dy) + 1e-12);
      }
    }
  }
}

}  // namespace
}  // namespace cf::geometry
