#include "cf/scene/convex_hull.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

namespace cf::scene {
namespace {

using P = Eigen::Vector2d;

double cross(const P& o, const P& a, const P& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// Brute force: (a, b) is a counter-clockwise hull edge when no point lies right of the line a->b and every
/// point on the line lies within the segment. Returns the edge endpoints.
std::set<std::pair<double, double>> brute_force_vertices(const std::vector<P>& pts) {
  std::set<std::pair<double, double>> out;
  for (const P& a : pts)
    for (const P& b : pts) {
      if (a == b) continue;
      bool edge = true;
      for (const P& q : pts) {
        const double c = cross(a, b, q);
        if (c < 0.0) edge = false;
        if (c == 0.0 && ((q - a).dot(b - a) < 0.0 || (q - b).dot(a - b) < 0.0)) edge = false;
        if (!edge) break;
      }
      if (edge) {
        out.insert({a.x(), a.y()});
        out.insert({b.x(), b.y()});
      }
    }
  return out;
}

TEST(ConvexHull, MatchesBruteForceOnIntegerGrids) {
  // Integer coordinates keep every cross product exact; small grids make duplicates and collinear points common.
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 400; ++trial) {
    std::uniform_int_distribution<int> n_dist(1, 25), c_dist(-4 - trial % 8, 4 + trial % 8);
    std::vector<P> pts;
    const int n = n_dist(rng);
    for (int i = 0; i < n; ++i) pts.emplace_back(c_dist(rng), c_dist(rng));
    const std::vector<P> h = convex_hull(pts);
    std::set<std::pair<double, double>> distinct;
    for (const P& p : pts) distinct.insert({p.x(), p.y()});
    if (distinct.size() < 3 || brute_force_vertices(pts).empty()) {
      // Fewer than three distinct points, or all collinear (no edge with a point strictly left).
      EXPECT_LE(h.size(), distinct.size()) << "trial " << trial;
      continue;
    }
    std::set<std::pair<double, double>> got;
    for (const P& p : h) got.insert({p.x(), p.y()});
    EXPECT_EQ(got.size(), h.size()) << "trial " << trial << ": repeated hull vertex";
    EXPECT_EQ(got, brute_force_vertices(pts)) << "trial " << trial;
    for (std::size_t i = 0; i < h.size(); ++i)  // strictly convex, counter-clockwise
      EXPECT_GT(cross(h[i], h[(i + 1) % h.size()], h[(i + 2) % h.size()]), 0.0) << "trial " << trial;
    for (const P& q : pts)  // every input point inside or on the hull
      for (std::size_t i = 0; i < h.size(); ++i) EXPECT_GE(cross(h[i], h[(i + 1) % h.size()], q), 0.0);
  }
}

TEST(ConvexHull, StartsAtTheLowestXThenY) {
  const std::vector<P> h = convex_hull({P(2, 0), P(0, 1), P(0, 0), P(1, 2), P(1, 1)});
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0], P(0, 0));
  EXPECT_EQ(h[1], P(2, 0));
}

TEST(ConvexHull, MergeToleranceJoinsNearlyEqualPoints) {
  // (1e-10, -1e-10) pokes out below the edge (0,0)-(1,0): a vertex of its own unless merged with (0,0)
  // (its neighbour in x order).
  const std::vector<P> pts{P(0, 0), P(1e-10, -1e-10), P(1, 0), P(0.5, 1)};
  EXPECT_EQ(convex_hull(pts).size(), 4u);
  EXPECT_EQ(convex_hull(pts, 1e-9).size(), 3u);
  EXPECT_EQ(convex_hull({P(3, 3), P(3, 3)}).size(), 1u);
  EXPECT_EQ(convex_hull({P(3, 3), P(3, 3 + 1e-12)}, 1e-9).size(), 1u);
  EXPECT_EQ(convex_hull({P(3, 3), P(3, 3 + 1e-12)}).size(), 2u);
}

}  // namespace
}  // namespace cf::scene
