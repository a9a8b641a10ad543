#include "cf/geometry/frenet.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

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

/// The plain scan over every segment (FrenetFrame::project before its run boxes): the first segment with the
/// smallest distance, the end segments extended.
FrenetPoint brute_project(const Polyline2& line, const Eigen::Vector2d& q) {
  const std::size_t n = line.size() - 1;
  double best = std::numeric_limits<double>::infinity(), bt = 0.0;
  std::size_t bi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    double t = (q - line[i]).dot(d) / d.squaredNorm();
    t = std::clamp(t, i == 0 ? -std::numeric_limits<double>::infinity() : 0.0,
                   i + 1 == n ? std::numeric_limits<double>::infinity() : 1.0);
    const double dist = std::sqrt((line[i] + t * d - q).squaredNorm());
    if (dist < best) best = dist, bi = i, bt = t;
  }
  std::vector<double> s(1, 0.0);  // cumulative arc length, as the frame keeps it
  for (std::size_t i = 0; i < n; ++i) s.push_back(s.back() + (line[i + 1] - line[i]).norm());
  const Eigen::Vector2d d = line[bi + 1] - line[bi];
  const double len = s[bi + 1] - s[bi];
  const Eigen::Vector2d u = d / len, w = q - line[bi];
  FrenetPoint fp;
  fp.s_m = s[bi] + bt * len;
  fp.d_m = (u.x() * w.y() - u.y() * w.x() >= 0.0 ? 1.0 : -1.0) * best;
  return fp;
}

/// Random polylines: a wandering walk (turns up to +-2 rad, so the line comes back near itself), on a grid
/// half of the time so that distances tie exactly.
Polyline2 random_line(test::Rng& rng, int n, bool grid) {
  Polyline2 line{{rng.uniform(-50, 50), rng.uniform(-50, 50)}};
  double h = rng.uniform(-3.14, 3.14);
  while (static_cast<int>(line.size()) < n) {
    h += rng.uniform(-2.0, 2.0);
    const double len = rng.uniform(0.2, 6.0);
    Eigen::Vector2d p = line.back() + len * Eigen::Vector2d(std::cos(h), std::sin(h));
    if (grid) p = p.array().round();
    if ((p - line.back()).norm() > 1e-3) line.push_back(p);
  }
  return line;
}

// Property: the run-box search returns the plain scan's projection bit for bit (s, d), ties included (grid
// lines and grid queries make equal distances to several segments), from any start segment, and
// farther_than(q, r) is exactly
// |project(q).d_m| > r, also for r at, just below and just above that distance. The last 20 lines have
// 1,000-3,000 vertices (many groups of runs).
TEST(FrenetProperty, IndexedProjectionEqualsThePlainScan) {
  test::Rng rng(0x5eed0602);
  int ties = 0;
  for (int c = 0; c < 320; ++c) {
    const bool grid = c % 2 == 0;
    const int n = c < 300 ? 2 + static_cast<int>(rng.uniform(0, 200)) : 1000 + static_cast<int>(rng.uniform(0, 2000));
    const Polyline2 line = random_line(rng, n, grid);
    const FrenetFrame f(line);
    for (int k = 0; k < 60; ++k) {
      Eigen::Vector2d q(rng.uniform(-120, 120), rng.uniform(-120, 120));
      if (k % 3 == 0) q = line[static_cast<std::size_t>(rng.uniform(0, static_cast<double>(line.size())))] +
                          Eigen::Vector2d(rng.uniform(-4, 4), rng.uniform(-4, 4));
      if (grid && k % 2 == 0) q = (2.0 * q).array().round() / 2.0;
      const FrenetPoint want = brute_project(line, q), got = f.project(q);
      const std::string where = "line " + std::to_string(c) + " (" + std::to_string(line.size()) +
                                " vertices) q " + test::repr(q);
      ASSERT_EQ(got.s_m, want.s_m) << where;
      ASSERT_EQ(got.d_m, want.d_m) << where;
      // From any start segment (none, the right one, a random one, out of range) the same projection.
      for (std::size_t start : {FrenetFrame::kNoSegment, std::size_t{0}, line.size() - 2,
                                static_cast<std::size_t>(rng.uniform(0, static_cast<double>(line.size() - 1))),
                                line.size() + 5}) {
        const std::size_t from = start;
        const FrenetPoint hinted = f.project(q, start);
        ASSERT_EQ(hinted.s_m, want.s_m) << where << " from segment " << from;
        ASSERT_EQ(hinted.d_m, want.d_m) << where << " from segment " << from;
        ASSERT_LT(start, line.size() - 1);
        const FrenetPoint again = f.project(q, start);  // from its own segment
        ASSERT_EQ(again.s_m, want.s_m) << where;
      }
      const double a = std::abs(want.d_m);
      for (const double r : {a, std::nextafter(a, 0.0), std::nextafter(a, 1e300), 0.5 * a, a + 1.0, rng.uniform(0, 10)})
        ASSERT_EQ(f.farther_than(q, r), a > r) << where << " r " << test::repr(r);
      // A tie: some other segment at exactly the same distance.
      int at_best = 0;
      for (std::size_t i = 0; i + 1 < line.size(); ++i)
        at_best += point_segment_distance(q, line[i], line[i + 1]) == a ? 1 : 0;
      ties += at_best > 1 ? 1 : 0;
    }
  }
  EXPECT_GT(ties, 50);  // the tie-breaking (first segment) is exercised
}

// Property: descend_distance is an upper bound of the nearest distance |project(q).d_m| (it is the distance to
// one segment, brute-force measured here), from any start segment; the segment it returns is a local minimum
// along the line, and for a point near the line with the nearest segment as start it is exact.
TEST(FrenetProperty, DescendDistanceIsAnUpperBoundOfTheProjection) {
  test::Rng rng(0x5eed0603);
  int exact = 0;
  for (int c = 0; c < 200; ++c) {
    const Polyline2 line = random_line(rng, 2 + static_cast<int>(rng.uniform(0, 120)), c % 2 == 0);
    const FrenetFrame f(line);
    const std::size_t nseg = line.size() - 1;
    for (int k = 0; k < 40; ++k) {
      Eigen::Vector2d q(rng.uniform(-120, 120), rng.uniform(-120, 120));
      if (k % 2 == 0) q = line[static_cast<std::size_t>(rng.uniform(0, static_cast<double>(line.size())))] +
                          Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3));
      const double want = std::abs(brute_project(line, q).d_m);
      for (std::size_t start : {FrenetFrame::kNoSegment, std::size_t{0}, nseg - 1,
                                static_cast<std::size_t>(rng.uniform(0, static_cast<double>(nseg))), nseg + 3}) {
        std::size_t seg = start;
        const double got = f.descend_distance(q, seg);
        ASSERT_LT(seg, nseg);
        ASSERT_GE(got, want) << "line " << c << " q " << test::repr(q) << " from " << start;
        std::size_t again = seg;  // a local minimum: descending from it stays there with the same value
        ASSERT_EQ(f.descend_distance(q, again), got);
        ASSERT_EQ(again, seg);
      }
      std::size_t nearest = FrenetFrame::kNoSegment;
      f.project(q, nearest);
      const double from_nearest = f.descend_distance(q, nearest);
      ASSERT_NEAR(from_nearest, want, 1e-9 * (1.0 + want));
      exact += from_nearest == want ? 1 : 0;
    }
  }
  EXPECT_GT(exact, 4000);  // most of the 8,000 queries: the same value bit for bit
}

}  // namespace
}  // namespace cf::geometry
