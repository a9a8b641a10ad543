// detail::SegmentTree (the AABB tree behind DrivableArea's nearest-segment queries): its branch-and-bound
// minimum and its overlap test equal the linear scans bit for bit, on random segment soups with long and
// short segments and on axis-aligned grids full of exact ties.
#include "segment_tree.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cf/geometry/polygon.hpp"
#include "property.hpp"

namespace cf::geometry::detail {
namespace {

using test::repr;

TreeSegment seg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  TreeSegment s{a, b, {}};
  s.box.add(a);
  s.box.add(b);
  return s;
}

std::vector<TreeSegment> soup(test::Rng& rng, int n) {
  std::vector<TreeSegment> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d a(rng.uniform(-500, 500), rng.uniform(-200, 200));
    const double len = i % 50 == 0 ? rng.uniform(50, 400) : rng.uniform(0, 3);  // a few long ones
    const double th = rng.uniform(-3.2, 3.2);
    out.push_back(seg(a, a + len * Eigen::Vector2d(std::cos(th), std::sin(th))));
  }
  return out;
}

double tree_point_distance(const SegmentTree& t, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  t.minimum([&](const Aabb& b) { return b.distance2_to(p); },
            [&](const TreeSegment& s) { return best = std::min(best, point_segment_distance(p, s.a, s.b)); }, 1e-9);
  return best;
}

TEST(SegmentTree, EmptyAndSingleSegment) {
  const SegmentTree none(std::vector<TreeSegment>{});
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(tree_point_distance(none, {0, 0}), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(none.any_overlapping(Aabb{{-1, -1}, {1, 1}}, [](const TreeSegment&) { return true; }));
  const SegmentTree one({seg({0, 0}, {10, 0})});
  EXPECT_EQ(one.segments().size(), 1u);
  EXPECT_EQ(tree_point_distance(one, {5, 3}), 3.0);
  EXPECT_EQ(tree_point_distance(one, {13, 4}), 5.0);
}

// Property: the nearest-segment distance of random points equals the linear scan's double; the tree holds
// every input segment once.
TEST(SegmentTreeProperty, PointMinimumEqualsTheLinearScan) {
  test::Rng rng(0x5eed1701);
  const auto segs = soup(rng, 5000);
  const SegmentTree tree(segs);
  ASSERT_EQ(tree.segments().size(), segs.size());
  for (int c = 0; c < 300; ++c) {
    const Eigen::Vector2d p(rng.uniform(-700, 700), rng.uniform(-400, 400));
    double ref = std::numeric_limits<double>::infinity();
    for (const auto& s : segs) ref = std::min(ref, point_segment_distance(p, s.a, s.b));
    EXPECT_EQ(tree_point_distance(tree, p), ref) << "point " << repr(p);
  }
}

// Property: with a limit below_m the minimum is the linear scan's whenever that is below the limit, and never
// below the limit otherwise (the search may then stop early); limits around the true minimum are included.
TEST(SegmentTreeProperty, MinimumBelowALimitIsExactBelowIt) {
  test::Rng rng(0x5eed1704);
  const auto segs = soup(rng, 5000);
  const SegmentTree tree(segs);
  int below = 0, above = 0;
  for (int c = 0; c < 600; ++c) {
    const Eigen::Vector2d p(rng.uniform(-700, 700), rng.uniform(-400, 400));
    double ref = std::numeric_limits<double>::infinity();
    for (const auto& s : segs) ref = std::min(ref, point_segment_distance(p, s.a, s.b));
    const double limits[] = {ref * rng.uniform(0.0, 1.0), ref, std::nextafter(ref, 0.0), std::nextafter(ref, 1e9),
                             ref * rng.uniform(1.0, 3.0), 1e-12};
    for (const double lim : limits) {
      double best = std::numeric_limits<double>::infinity();
      tree.minimum([&](const Aabb& b) { return b.distance2_to(p); },
                   [&](const TreeSegment& s) { return best = std::min(best, point_segment_distance(p, s.a, s.b)); },
                   1e-9, lim);
      if (ref < lim) {
        ++below;
        EXPECT_EQ(best, ref) << "point " << repr(p) << " limit " << lim;
      } else {
        ++above;
        EXPECT_GE(best, lim) << "point " << repr(p) << " limit " << lim;
      }
    }
  }
  EXPECT_GT(below, 600);
  EXPECT_GT(above, 600);
}

// Property: on an axis-aligned grid of unit segments (many segments at exactly the same distance) the minimum
// is still the linear scan's, for points on and off the grid lines.
TEST(SegmentTreeProperty, TiesOnAGridKeepTheExactMinimum) {
  std::vector<TreeSegment> segs;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      segs.push_back(seg({i, j}, {i + 1, j}));
      segs.push_back(seg({i, j}, {i, j + 1}));
    }
  const SegmentTree tree(segs);
  test::Rng rng(0x5eed1702);
  for (int c = 0; c < 400; ++c) {
    Eigen::Vector2d p(rng.uniform(-5, 45), rng.uniform(-5, 45));
    if (c % 3 == 0) p = p.array().round();            // on grid vertices
    else if (c % 3 == 1) p.x() = std::round(p.x()) + 0.5;  // equidistant from two vertical lines
    double ref = std::numeric_limits<double>::infinity();
    for (const auto& s : segs) ref = std::min(ref, point_segment_distance(p, s.a, s.b));
    EXPECT_EQ(tree_point_distance(tree, p), ref) << "point " << repr(p);
  }
}

// Property: any_overlapping finds a segment exactly when the linear scan over the overlapping boxes does.
TEST(SegmentTreeProperty, AnyOverlappingEqualsTheLinearScan) {
  test::Rng rng(0x5eed1703);
  const auto segs = soup(rng, 3000);
  const SegmentTree tree(segs);
  int hits = 0;
  for (int c = 0; c < 300; ++c) {
    Aabb q;
    const Eigen::Vector2d lo(rng.uniform(-600, 600), rng.uniform(-300, 300));
    q.add(lo);
    q.add(lo + Eigen::Vector2d(rng.uniform(0, 8), rng.uniform(0, 8)));
    // A predicate that holds for some segments only: those starting left of the query's centre.
    auto pred = [&](const TreeSegment& s) { return s.a.x() < 0.5 * (q.lo.x() + q.hi.x()); };
    bool ref = false;
    for (const auto& s : segs) ref = ref || (s.box.overlaps(q) && pred(s));
    EXPECT_EQ(tree.any_overlapping(q, pred), ref);
    hits += ref;
  }
  EXPECT_GT(hits, 20);
}

}  // namespace
}  // namespace cf::geometry::detail
