#include "cf/geometry/drivable.hpp"

#include <gmp.h>
#include <gtest/gtest.h>
#include <mpfr.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cf/geometry/error.hpp"
#include "cf/geometry/polygon.hpp"
#include "cf/geometry/tolerance.hpp"
#include "internal.hpp"
#include "property.hpp"
#include "weld.hpp"

namespace cf::geometry {
namespace {

using test::repr;

Polygon2 rect(double x0, double y0, double x1, double y1) { return Polygon2{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}; }

TEST(Drivable, InsideClearanceIsDistanceToBoundary) {
  const DrivableArea area({PolygonWithHoles2{rect(0, 0, 10, 10), {}}});
  EXPECT_DOUBLE_EQ(area.inset_clearance(OrientedBox{{5, 5}, 0, 1, 0.5}), 4.0);
  EXPECT_DOUBLE_EQ(area.inset_clearance(OrientedBox{{2, 5}, 0, 1, 0.5}), 1.0);
  EXPECT_DOUBLE_EQ(area.inset_clearance(OrientedBox{{9, 5}, 0, 1, 0.5}), 0.0);  // touching from inside
}

TEST(Drivable, OutsideClearanceIsMinusLargestExcursion) {
  const DrivableArea area({PolygonWithHoles2{rect(0, 0, 10, 10), {}}});
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{9.5, 5}, 0, 1, 0.5}), -0.5, 1e-12);
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{13, 5}, 0, 1, 0.5}), -4.0, 1e-12);
  // Corner excursion beyond both edges.
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{10, 10}, 0, 1, 1}), -std::sqrt(2.0), 1e-12);
}

// A box far off the map (1e20 m; found reading the grid's cell lookup for float-to-int casts): the cell index
// is clamped before it is converted, so the query is defined and gives the excursion of the far box (its
// nearest map point is a corner of the square, sqrt(2) 1e20 away up to the box's half-diagonal).
TEST(Drivable, ABoxFarOffTheMapIsFarOutside) {
  const DrivableArea area({PolygonWithHoles2{rect(0, 0, 10, 10), {}}});
  for (const Eigen::Vector2d c : {Eigen::Vector2d(1e20, 5), Eigen::Vector2d(-1e20, 5), Eigen::Vector2d(5, 1e20),
                                  Eigen::Vector2d(1e20, -1e20)}) {
    const double v = area.inset_clearance(OrientedBox{c, 0, 1, 0.5});
    double far = 0.0;  // the brute-force excursion of the box's farthest corner from the square
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-0.5, 0.5}) {
        const Eigen::Vector2d p = c + Eigen::Vector2d(sx, sy);
        const Eigen::Vector2d q(std::clamp(p.x(), 0.0, 10.0), std::clamp(p.y(), 0.0, 10.0));
        far = std::max(far, (p - q).norm());
      }
    EXPECT_NEAR(v, -far, 1e-12 * far) << repr(c);
  }
}

TEST(Drivable, HolesAndUnion) {
  // Two overlapping rectangles with an island; a box across the seam is inside.
  const DrivableArea area({PolygonWithHoles2{rect(0, 0, 10, 10), {}},
                           PolygonWithHoles2{oriented(rect(8, 0, 20, 10), false), {rect(14, 4, 16, 6)}}});
  ASSERT_EQ(area.polygons().size(), 1u);
  ASSERT_EQ(area.polygons()[0].holes.size(), 1u);
  EXPECT_NEAR(signed_area(area.polygons()[0].outer), 200.0, 1e-9);
  EXPECT_LT(signed_area(area.polygons()[0].holes[0]), 0.0);
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{10, 5}, 0, 2, 1}), 2.0, 1e-12);  // 2 m from the island
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{5, 5}, 0, 2, 1}), 3.0, 1e-12);
  EXPECT_NEAR(area.inset_clearance(OrientedBox{{11, 5}, 0, 2, 1}), 1.0, 1e-12);  // 1 m from the island
  EXPECT_LT(area.inset_clearance(OrientedBox{{15, 5}, 0, 0.5, 0.5}), 0.0);    // on the island
  // The box straddles the whole island without touching its boundary: not inside.
  EXPECT_LT(area.inset_clearance(OrientedBox{{15, 5}, 0, 2, 2}), -0.5);
}

TEST(Drivable, RejectsSelfIntersectionAndHandlesEmpty) {
  try {
    DrivableArea bad({PolygonWithHoles2{Polygon2{{{0, 0}, {1, 1}, {1, 0}, {0, 1}}}, {}}});
    FAIL() << "expected GeometryError";
  } catch (const GeometryError& e) {
    EXPECT_EQ(std::string(e.what()), "DrivableArea: polygon 0 outer ring: self-intersecting at (0.5, 0.5) (edges 0 and 2)");
  }
  const DrivableArea none({});
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.inset_clearance(OrientedBox{{0, 0}, 0, 1, 1}), -std::numeric_limits<double>::infinity());
}

// A wiggly road corridor (simple polygon) around y = 3 sin(x / 8), 8 m wide, with `n` vertices per side.
Polygon2 corridor(int n, double len_m) {
  Polygon2 p;
  for (int i = 0; i < n; ++i) {
    const double x = len_m * i / (n - 1);
    p.vertices.emplace_back(x, 3 * std::sin(x / 8) - 4);
  }
  for (int i = n - 1; i >= 0; --i) {
    const double x = len_m * i / (n - 1);
    p.vertices.emplace_back(x, 3 * std::sin(x / 8) + 4 + 0.5 * std::sin(x));
  }
  return p;
}

// The corridor with a rectangular island (hole) at x 40..44, the area of the property tests.
std::vector<PolygonWithHoles2> corridor_with_island(int n) {
  return {PolygonWithHoles2{corridor(n, 100), {rect(40, -2, 44, 0)}}};
}

// Brute-force reference: inside test on dense boundary samples of the box plus a linear scan of segments.
double brute_inset(const std::vector<PolygonWithHoles2>& polys, const OrientedBox& b) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segs;
  for (const auto& pw : polys) {
    auto add = [&](const Polygon2& r) {
      for (std::size_t i = 0; i < r.vertices.size(); ++i)
        segs.emplace_back(r.vertices[i], r.vertices[(i + 1) % r.vertices.size()]);
    };
    add(pw.outer);
    for (const auto& h : pw.holes) add(h);
  }
  auto in_area = [&](const Eigen::Vector2d& q) {
    for (const auto& pw : polys)
      if (contains(pw, q)) return true;
    return false;
  };
  auto dist_boundary = [&](const Eigen::Vector2d& q) {
    double m = 1e300;
    for (const auto& s : segs) m = std::min(m, point_segment_distance(q, s.first, s.second));
    return m;
  };
  double dmin = 1e300;
  for (const auto& s : segs) dmin = std::min(dmin, distance(b, Polyline2{s.first, s.second}));
  const int nl = std::max(1, static_cast<int>(std::ceil(2 * b.half_length_m / 0.1)));
  const int nw = std::max(1, static_cast<int>(std::ceil(2 * b.half_width_m / 0.1)));
  double worst = 0;
  bool all_in = true;
  for (int i = 0; i <= nl; ++i)
    for (int j = 0; j <= nw; ++j) {
      const Eigen::Vector2d q = b.center + (-b.half_length_m + 2 * b.half_length_m * i / nl) * b.axis_x() +
                                (-b.half_width_m + 2 * b.half_width_m * j / nw) * b.axis_y();
      if (!in_area(q)) all_in = false, worst = std::max(worst, dist_boundary(q));
    }
  if (all_in && dmin > 0) return dmin;
  return -worst;
}

// Properties: agrees with the brute force (exactly when inside); erosion-equivalent and monotone (a box
// inside a contained box has at least its clearance, so it stays contained for every margin); invariant
// under a rigid motion of area and box together.
TEST(DrivableProperty, MatchesBruteForceMonotoneAndRigidInvariant) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(120);
  const DrivableArea area(polys);
  ASSERT_EQ(area.polygons().size(), 1u);
  ASSERT_EQ(area.polygons()[0].holes.size(), 1u);
  const Eigen::Rotation2Dd R(1.1);
  const Eigen::Vector2d T(-345.6, 789.1);
  std::vector<PolygonWithHoles2> moved = polys;
  for (auto& pw : moved) {
    for (auto& v : pw.outer.vertices) v = R * v + T;
    for (auto& h : pw.holes)
      for (auto& v : h.vertices) v = R * v + T;
  }
  const DrivableArea area2(moved);
  test::Rng rng(0x5eed0401);
  int inside = 0, outside = 0;
  for (int c = 0; c < 400; ++c) {
    const OrientedBox b = test::random_box(rng, {-5, 105, -9, 9, -0.6, 0.6, 0.3, 2.5, 0.3, 1.2});
    SCOPED_TRACE("box " + repr(b));
    const double v = area.inset_clearance(b);
    const double ref = brute_inset(polys, b);
    if (ref > 0) {
      ++inside;
      EXPECT_NEAR(v, ref, 1e-12);
    } else {
      ++outside;
      EXPECT_NEAR(v, ref, 1e-9);
    }
    OrientedBox bm = b;
    bm.center = R * b.center + T;
    bm.yaw_rad = wrap_angle(b.yaw_rad + 1.1);
    EXPECT_NEAR(area2.inset_clearance(bm), v, 1e-6);
    // Monotone: a sub-box of a contained box stays contained, with at least the same clearance.
    if (v >= 0) {
      OrientedBox s = b;
      s.half_length_m *= rng.uniform(0.2, 1.0);
      s.half_width_m *= rng.uniform(0.2, 1.0);
      const double room_l = b.half_length_m - s.half_length_m, room_w = b.half_width_m - s.half_width_m;
      s.center += rng.uniform(-room_l, room_l) * b.axis_x() + rng.uniform(-room_w, room_w) * b.axis_y();
      EXPECT_GE(area.inset_clearance(s), v) << "sub-box " << repr(s);
    }
  }
  EXPECT_GT(inside, 80);
  EXPECT_GT(outside, 80);
}


// Property: the excursion of a box partly or wholly outside (found by branch and bound over the 0.1 m
// samples) is the full scan's maximum, for boxes up to 40 m from the area and up to 10 m long.
TEST(DrivableProperty, ExcursionOfFarAndLargeBoxesMatchesTheFullSampleScan) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(60);
  const DrivableArea area(polys);
  test::Rng rng(0x5eed0402);
  int far = 0, straddling = 0;
  for (int c = 0; c < 120; ++c) {
    const OrientedBox b = test::random_box(rng, {-40, 140, -40, 40, -3.1, 3.1, 0.3, 5.0, 0.3, 1.5});
    SCOPED_TRACE("box " + repr(b));
    const double ref = brute_inset(polys, b);
    if (ref > 0) continue;
    (ref < -5.0 ? far : straddling)++;
    EXPECT_NEAR(area.inset_clearance(b), ref, 1e-12);
  }
  EXPECT_GT(far, 30);
  EXPECT_GT(straddling, 5);
}


// Property: boxes poking slightly out of a finely sampled edge (excursions up to a few decimetres, where the
// branch and bound over the samples explores the blocks along the boundary and stops searches early) get the
// full scan's excursion, with and without a floor below it.
TEST(DrivableProperty, SlightExcursionsOverAFinelySampledEdgeMatchTheFullSampleScan) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(600);
  const DrivableArea area(polys);
  test::Rng rng(0x5eed0404);
  int outside = 0;
  for (int c = 0; c < 100; ++c) {
    // Centre near the lower edge y = 3 sin(x / 8) - 4, heading roughly along it.
    const double x = rng.uniform(5, 95);
    const double y = 3 * std::sin(x / 8) - 4 + rng.uniform(0.5, 1.6);
    const OrientedBox b{{x, y}, rng.uniform(-0.3, 0.3) + std::atan(3.0 / 8.0 * std::cos(x / 8)), rng.uniform(1.5, 2.5),
                        rng.uniform(0.8, 1.1)};
    SCOPED_TRACE("box " + repr(b));
    const double ref = brute_inset(polys, b);
    if (ref > 0) continue;
    ++outside;
    EXPECT_NEAR(area.inset_clearance(b), ref, 1e-12);
    const double floor = ref * rng.uniform(0.0, 2.0);
    const double v = area.inset_clearance(b, floor);
    if (ref < floor) EXPECT_NEAR(v, ref, 1e-12);
    else EXPECT_GE(v, floor);
  }
  EXPECT_GT(outside, 30);
}

// Property: with a floor, the clearance is exact below it and at least the floor otherwise.

// A floored query: the exact clearance where it is below the floor, else some value at or above the floor.
void expect_floored(double v, double full, double floor, int& exact, int& floored) {
  if (full < floor) {
    ++exact;
    EXPECT_EQ(v, full);
  } else {
    ++floored;
    EXPECT_GE(v, floor);
  }
}

TEST(DrivableProperty, FloorKeepsEveryClearanceBelowItExact) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(60);
  const DrivableArea area(polys);
  test::Rng rng(0x5eed0403);
  int exact = 0, floored = 0;
  for (int c = 0; c < 400; ++c) {
    const OrientedBox b = test::random_box(rng, {-20, 120, -20, 20, -3.1, 3.1, 0.3, 3.0, 0.3, 1.2});
    const double full = area.inset_clearance(b);
    const double floor = rng.uniform(-12.0, 1.0);
    SCOPED_TRACE("box " + repr(b) + " floor " + repr(floor));
    expect_floored(area.inset_clearance(b, floor), full, floor, exact, floored);
  }
  EXPECT_GT(exact, 80);
  EXPECT_GT(floored, 80);
}

// Property: a positive floor (the drivable-area rule passes the minimum so far) skips the boundary segments that
// cannot come nearer than it; boxes inside get their exact clearance (the same double as without a floor) when
// it is below the floor and a value >= floor otherwise, and boxes poking out the same value as without one.
TEST(DrivableProperty, PositiveFloorKeepsTheClearanceBelowItBitForBit) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(120);
  const DrivableArea area(polys);
  test::Rng rng(0x5eed0405);
  int exact = 0, floored = 0, outside = 0;
  for (int c = 0; c < 600; ++c) {
    const OrientedBox b = test::random_box(rng, {-5, 105, -9, 9, -0.6, 0.6, 0.3, 2.5, 0.3, 1.2});
    const double full = area.inset_clearance(b);
    const double floor = full > 0 ? full * rng.uniform(0.3, 1.7) : rng.uniform(1e-9, 3.0);
    SCOPED_TRACE("box " + repr(b) + " floor " + repr(floor));
    const double v = area.inset_clearance(b, floor);
    if (full < floor) {
      (full > 0 ? exact : outside)++;
      EXPECT_EQ(v, full);
    } else {
      ++floored;
      EXPECT_GE(v, floor);
    }
    EXPECT_EQ(std::min(v, floor), std::min(full, floor));  // what a running minimum sees
  }
  EXPECT_GT(exact, 50);
  EXPECT_GT(floored, 50);
  EXPECT_GT(outside, 40);
}

// Property: the boundary near a region (`near_boundary`, the drivable-area rule's once-per-rollout search)
// serves queries of boxes inside the region with floors up to its reach with the whole index's result: the same
// double below the floor, a value >= floor otherwise; boxes outside the region or floors above the reach fall
// back to the whole index. Regions along the corridor and around the island, some boxes poking out.
TEST(DrivableProperty, NearBoundaryKeepsTheClearanceBelowTheFloorBitForBit) {
  const std::vector<PolygonWithHoles2> polys = corridor_with_island(120);
  const DrivableArea area(polys);
  test::Rng rng(0x5eed1410);
  int exact = 0, floored = 0, served = 0, unserved = 0, with_leaves = 0;
  for (int g = 0; g < 300; ++g) {
    // A few boxes near each other; the region is their corners' box (as tight as the rule's may be).
    const double x0 = rng.uniform(-5.0, 100.0), y0 = rng.uniform(-9.0, 8.0), w = rng.uniform(0.0, 4.0);
    std::vector<OrientedBox> boxes;
    double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300, reach = 0.0;
    for (int c = 0; c < 6; ++c) {
      boxes.push_back(test::random_box(rng, {x0, x0 + w, y0, y0 + 1.0, -0.6, 0.6, 0.3, 2.5, 0.3, 1.2}));
      for (const auto& p : boxes.back().corners()) {
        lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
        lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
      }
      reach = std::max(reach, area.inset_clearance(boxes.back()));
    }
    reach = reach > 0.0 ? reach * rng.uniform(0.8, 1.2) : rng.uniform(0.1, 2.0);
    const double pad = 1e-9;
    const auto near = area.near_boundary(lo_x - pad, lo_y - pad, hi_x + pad, hi_y + pad, reach);
    with_leaves += near.leaves.empty() ? 0 : 1;
    // One box elsewhere (outside the region: the whole index serves it).
    boxes.push_back(test::random_box(rng, {-5, 105, -9, 9, -0.6, 0.6, 0.3, 2.5, 0.3, 1.2}));
    for (std::size_t c = 0; c < boxes.size(); ++c) {
      const OrientedBox& b = boxes[c];
      const double full = area.inset_clearance(b);
      const double floor = c % 4 == 3 ? reach * rng.uniform(1.0, 1.5) + 1e-3
                           : full > 0 && c % 2 == 0 ? full * rng.uniform(0.9, 1.1)
                                                     : reach * rng.uniform(0.0, 1.0);
      SCOPED_TRACE("box " + repr(b) + " floor " + repr(floor) + " reach " + repr(reach));
      const double v = area.inset_clearance(b, floor, near);
      (c < 6 && floor > 0.0 && floor <= reach ? served : unserved)++;
      expect_floored(v, full, floor, exact, floored);
      EXPECT_EQ(std::min(v, floor), std::min(area.inset_clearance(b, floor), floor));
    }
  }
  EXPECT_GT(exact, 400);
  EXPECT_GT(floored, 250);
  EXPECT_GT(served, 1000);
  EXPECT_GT(unserved, 400);
  EXPECT_GT(with_leaves, 150);
}

// A large star-shaped polygon (radius 50..80 m around the origin, `n` vertices, a random radius each) with a
// square hole: fine, spiky boundaries of the kind the issue-17 indexes are for.
std::vector<PolygonWithHoles2> random_star(test::Rng& rng, int n) {
  PolygonWithHoles2 pw;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * 3.141592653589793 * k / n, r = rng.uniform(50.0, 80.0);
    pw.outer.vertices.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  pw.holes.push_back(oriented(rect(-10, -10, 10, 10), false));
  return {pw};
}

// Property (issue 17): on 4,000- and 20,000-vertex boundaries the clearance of boxes inside is exactly (bit for
// bit) the minimum box-segment distance over every segment, and boxes poking out match the full brute force.
TEST(DrivableProperty, LargeRandomPolygonsMatchBruteForceOnASample) {
  test::Rng rng(0x5eed1704);
  for (const int n : {4000, 20000}) {
    const auto polys = random_star(rng, n);
    const DrivableArea area(polys);
    ASSERT_EQ(area.polygons().size(), 1u);
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segs;
    auto add = [&](const Polygon2& r) {
      for (std::size_t i = 0; i < r.vertices.size(); ++i) segs.emplace_back(r.vertices[i], r.vertices[(i + 1) % r.vertices.size()]);
    };
    add(area.polygons()[0].outer);
    for (const auto& h : area.polygons()[0].holes) add(h);
    int inside = 0, out = 0;
    for (int c = 0; c < 160; ++c) {
      const bool small = c % 4 == 0;  // small boxes anywhere (many straddle the boundary); others mid-ring
      const double rad = small ? rng.uniform(0.0, 85.0) : rng.uniform(15.0, 45.0), th = rng.uniform(-3.2, 3.2);
      const OrientedBox b{{rad * std::cos(th), rad * std::sin(th)}, rng.uniform(-3.2, 3.2),
                          small ? rng.uniform(0.1, 0.4) : rng.uniform(0.5, 3.0), small ? rng.uniform(0.1, 0.3) : rng.uniform(0.3, 1.2)};
      SCOPED_TRACE("n " + std::to_string(n) + " box " + repr(b));
      const double v = area.inset_clearance(b);
      const detail::BoxFrame fr(b);
      double d2 = 1e300;
      for (const auto& [sa, sb] : segs) {
        const Eigen::Vector2d ra = sa - b.center, rb = sb - b.center;
        d2 = std::min(d2, detail::local_segment_rect_distance2({ra.dot(fr.ax), ra.dot(fr.ay)}, {rb.dot(fr.ax), rb.dot(fr.ay)},
                                                               b.half_length_m, b.half_width_m));
      }
      if (contains(polys[0], b.center) && d2 > 0.0) {
        bool ring_inside = false;
        for (const auto& h : area.polygons()[0].holes)
          ring_inside = ring_inside || (std::abs((h.vertices[0] - b.center).dot(fr.ax)) <= b.half_length_m &&
                                        std::abs((h.vertices[0] - b.center).dot(fr.ay)) <= b.half_width_m);
        if (!ring_inside) {
          ++inside;
          EXPECT_EQ(v, std::sqrt(d2));
          continue;
        }
      }
      if (!small) continue;  // the sample brute force is run on the small boxes only (cost)
      ++out;
      const double ref = brute_inset(polys, b);
      // A boundary entering the box between samples (spikes thinner than the sample step) is -kCoincident_m.
      if (ref == 0.0) EXPECT_TRUE(v == 0.0 || v == -tolerance::kCoincident_m) << v;
      else EXPECT_NEAR(v, ref, 1e-12);
    }
    EXPECT_GT(inside, 60) << n;
    EXPECT_GT(out, 15) << n;
  }
}

}  // namespace
}  // namespace cf::geometry

namespace cf::geometry {
namespace {

// Adjacent polygons with a T-junction on their shared edge (B's left edge has a vertex at its middle, A's right
// edge does not) and a second pair offset by 0.4 mm (a digitising gap below the 1 mm weld tolerance), moved by
// random rigid motions with UTM-like offsets: the welded union never has a sliver gap, so a box straddling the
// shared edges keeps its clearance 1.5 m (to the top and bottom edges) in every frame.
TEST(DrivableProperty, WeldClosesMicroGapsUnderRigidMotion) {
  test::Rng rng(0x5eed0a01);
  for (int c = 0; c < 60; ++c) {
    const double th = rng.uniform(-3.14159, 3.14159);
    const Eigen::Rotation2Dd R(th);
    const Eigen::Vector2d T = c % 2 ? Eigen::Vector2d(5.0e5 + rng.uniform(0, 1e4), 4.3e6 + rng.uniform(0, 1e4))
                                    : Eigen::Vector2d(rng.uniform(-100, 100), rng.uniform(-100, 100));
    auto mv = [&](std::vector<Eigen::Vector2d> v) {
      for (auto& p : v) p = R * p + T;
      return Polygon2{v};
    };
    const Polygon2 a = mv({{0, 0}, {10, 0}, {10, 4}, {0, 4}});
    const Polygon2 b = mv({{10, 0}, {20, 0}, {20, 4}, {10, 4}, {10, 2}});
    const Polygon2 c2 = mv({{20.0004, 0}, {30, 0}, {30, 4}, {20.0004, 4}});  // 0.4 mm gap to b
    const DrivableArea area({PolygonWithHoles2{a, {}}, PolygonWithHoles2{b, {}}, PolygonWithHoles2{c2, {}}});
    SCOPED_TRACE("case " + std::to_string(c) + " angle " + repr(th) + " offset " + repr(T));
    ASSERT_EQ(area.polygons().size(), 1u);
    EXPECT_TRUE(area.polygons()[0].holes.empty());
    for (const double x : {10.0, 20.0, 20.0002}) {
      const OrientedBox box{R * Eigen::Vector2d(x, 2) + T, wrap_angle(th), 1.0, 0.5};
      EXPECT_NEAR(area.inset_clearance(box), 1.5, 1e-6) << "box at x = " << x;
    }
  }
}

}  // namespace
}  // namespace cf::geometry

namespace cf::geometry {
namespace {

/// True when no vertex of one polygon lies within 2 cm (twice the weld tolerance) of another polygon's boundary
/// unless exactly on one of its axis-parallel edges: then the weld leaves the region as it is.
bool weld_keeps_region(const std::vector<PolygonWithHoles2>& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    for (const auto& q : p[i].outer.vertices)
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (j == i) continue;
        const auto& v = p[j].outer.vertices;
        for (std::size_t k = 0; k < v.size(); ++k) {
          const Eigen::Vector2d &a = v[k], &b = v[(k + 1) % v.size()];
          if (point_segment_distance(q, a, b) > 2.0 * tolerance::kWeld_m) continue;
          const bool on = (a.y() == b.y() && q.y() == a.y() && q.x() >= std::min(a.x(), b.x()) && q.x() <= std::max(a.x(), b.x())) ||
                          (a.x() == b.x() && q.x() == a.x() && q.y() >= std::min(a.y(), b.y()) && q.y() <= std::max(a.y(), b.y()));
          if (!on) return false;
        }
      }
  return true;
}

// A union vertex where two input edges cross is converted to the double nearest its exact value: the crossing of
// B's edge y = (2x - 1) / 3 + c with A's right edge x = 1 is (1, 1/3 + c), and (3c + 1) / 3 in double arithmetic is
// that value correctly rounded (one IEEE division of exact integers).
TEST(DrivableCanonical, ConstructedVerticesAreCorrectlyRounded) {
  for (const double c : {0.0, 1000.0, -77.0, 4.3e6}) {
    const Polygon2 a = rect(0, c, 1, c + 1);
    const Polygon2 b{{{-1, c - 1}, {2, c - 1}, {2, c + 1}}};  // edge from (-1, c - 1) to (2, c + 1)
    const DrivableArea area({PolygonWithHoles2{a, {}}, PolygonWithHoles2{b, {}}});
    ASSERT_EQ(area.polygons().size(), 1u);
    const auto& v = area.polygons()[0].outer.vertices;
    const Eigen::Vector2d want(1.0, (3.0 * c + 1.0) / 3.0);
    EXPECT_NE(std::find(v.begin(), v.end(), want), v.end()) << "c = " << repr(c);
  }
}

/// The double nearest y0 + (a - x0) (y1 - y0) / (x1 - x0) (exact rational of the doubles), by GMP and MPFR
/// (round to nearest at 53 bits): an oracle independent of the library's rounding.
double crossing_y_nearest(double a, double x0, double y0, double x1, double y1) {
  mpq_t q, t, u;
  mpq_inits(q, t, u, nullptr);
  mpq_set_d(q, a);
  mpq_set_d(t, x0);
  mpq_sub(q, q, t);  // a - x0
  mpq_set_d(t, y1);
  mpq_set_d(u, y0);
  mpq_sub(t, t, u);  // y1 - y0
  mpq_mul(q, q, t);
  mpq_set_d(t, x1);
  mpq_set_d(u, x0);
  mpq_sub(t, t, u);  // x1 - x0
  mpq_div(q, q, t);
  mpq_set_d(t, y0);
  mpq_add(q, q, t);
  mpfr_t m;
  mpfr_init2(m, 53);
  mpfr_set_q(m, q, MPFR_RNDN);
  const double r = mpfr_get_d(m, MPFR_RNDN);
  mpfr_clear(m);
  mpq_clears(q, t, u, nullptr);
  return r;
}

// Random crossings of a triangle's edges with a box's right edge x = a: both crossing vertices of the union are
// the doubles nearest the exact crossings (GMP/MPFR oracle), at small and at UTM-like coordinates.
TEST(DrivableCanonical, RandomCrossingsMatchAnIndependentCorrectRounding) {
  test::Rng rng(0x5eed0c02);
  for (int c = 0; c < 200; ++c) {
    const double a = c % 2 ? rng.uniform(-50, 50) : rng.uniform(5.0e5, 6.0e5);
    const double yc = c % 2 ? rng.uniform(-50, 50) : rng.uniform(4.3e6, 4.4e6);
    const Polygon2 box = rect(a - 2.0, yc - 5.0, a, yc + 5.0);
    const Eigen::Vector2d p0(a - rng.uniform(0.5, 1.5), yc + rng.uniform(-1, 1));
    const Eigen::Vector2d p1(a + rng.uniform(0.5, 3.0), yc + rng.uniform(1.5, 3.0));
    const Eigen::Vector2d p2(p1.x(), yc - rng.uniform(1.5, 3.0));
    const DrivableArea area({PolygonWithHoles2{box, {}}, PolygonWithHoles2{Polygon2{{p0, p2, p1}}, {}}});
    ASSERT_EQ(area.polygons().size(), 1u);
    const auto& v = area.polygons()[0].outer.vertices;
    for (const Eigen::Vector2d& q : {p1, p2}) {
      const Eigen::Vector2d want(a, crossing_y_nearest(a, p0.x(), p0.y(), q.x(), q.y()));
      EXPECT_NE(std::find(v.begin(), v.end(), want), v.end())
          << "case " << c << ": crossing " << repr(want) << " of " << repr(p0) << " - " << repr(q) << " with x = " << repr(a);
    }
  }
}

// Random unions: the union's rings are a function of the region only. The same polygons in any order, with
// extra polygons inside others, with axis-parallel rectangles split into two overlapping halves, give the same
// vertex lists bit for bit; no ring has a vertex strictly between its neighbours on one line; each ring starts
// at its lexicographically smallest vertex.
TEST(DrivableCanonical, SameRegionGivesIdenticalRings) {
  test::Rng rng(0x5eed0c01);
  int tested = 0;
  for (int c = 0; c < 60; ++c) {
    const Eigen::Vector2d off = c % 2 ? Eigen::Vector2d(5.0e5, 4.3e6) : Eigen::Vector2d(0, 0);
    std::vector<PolygonWithHoles2> base, variant;
    for (int k = 0; k < 12; ++k) {
      const double x0 = rng.uniform(0, 40), y0 = rng.uniform(0, 40), w = rng.uniform(2, 12), h = rng.uniform(2, 12);
      if (k % 3 == 0) {  // rotated box (kept whole)
        const OrientedBox b{off + Eigen::Vector2d(x0, y0), rng.uniform(-3, 3), 0.5 * w, 0.5 * h};
        const auto cs = b.corners();
        const PolygonWithHoles2 p{Polygon2{{cs.begin(), cs.end()}}, {}};
        base.push_back(p);
        variant.push_back(p);
        continue;
      }
      const double X0 = off.x() + x0, Y0 = off.y() + y0, X1 = X0 + w, Y1 = Y0 + h;
      base.push_back({rect(X0, Y0, X1, Y1), {}});
      const double m0 = X0 + rng.uniform(0.2, 0.45) * w, m1 = X0 + rng.uniform(0.55, 0.8) * w;
      variant.push_back({rect(X0, Y0, m1, Y1), {}});
      variant.push_back({rect(m0, Y0, X1, Y1), {}});
      variant.push_back({rect(m0, Y0 + 0.25 * h, m1, Y1 - 0.25 * h), {}});  // inside the others
    }
    for (std::size_t i = variant.size(); i > 1; --i) std::swap(variant[i - 1], variant[rng.bits() % i]);
    // The weld (1 cm snapping) would make the regions differ: only inputs it leaves alone.
    if (!weld_keeps_region(base) || !weld_keeps_region(variant)) continue;
    ++tested;
    SCOPED_TRACE("case " + std::to_string(c));
    const DrivableArea a(base), b(variant);
    ASSERT_EQ(a.polygons().size(), b.polygons().size());
    for (std::size_t i = 0; i < a.polygons().size(); ++i) {
      const auto& p = a.polygons()[i];
      const auto& q = b.polygons()[i];
      EXPECT_EQ(p.outer.vertices, q.outer.vertices) << "polygon " << i;
      ASSERT_EQ(p.holes.size(), q.holes.size());
      for (std::size_t h = 0; h < p.holes.size(); ++h) EXPECT_EQ(p.holes[h].vertices, q.holes[h].vertices);
      std::vector<const Polygon2*> rings{&p.outer};
      for (const auto& h : p.holes) rings.push_back(&h);
      for (const Polygon2* r : rings) {
        const auto& v = r->vertices;
        const std::size_t n = v.size();
        for (std::size_t k = 0; k < n; ++k) {
          const Eigen::Vector2d &u = v[(k + n - 1) % n], &w = v[(k + 1) % n];
          const bool straight = detail::cross2(v[k] - u, w - v[k]) == 0.0 && (v[k] - u).dot(w - v[k]) > 0.0;
          // Exactly collinear doubles only when the exact corners were (rounding can make near-collinear
          // exact corners collinear, never the reverse for input vertices): axis-parallel runs must be gone.
          if (u.y() == v[k].y() && v[k].y() == w.y()) EXPECT_FALSE(straight) << "ring vertex " << repr(v[k]);
          if (u.x() == v[k].x() && v[k].x() == w.x()) EXPECT_FALSE(straight) << "ring vertex " << repr(v[k]);
          EXPECT_FALSE(std::make_pair(v[k].x(), v[k].y()) < std::make_pair(v[0].x(), v[0].y()));
        }
      }
    }
  }
  EXPECT_GE(tested, 30);
}

}  // namespace
}  // namespace cf::geometry
