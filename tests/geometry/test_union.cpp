// The drivable union's grouped path (cached exact unions of tile groups, then their union) against the direct
// aggregated union: the same region, so the same canonical vertex lists, bit for bit. On random crops of the
// label corpus networks (tests/data/geometry/*_drivable.txt) and on random polygon sets.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cf/geometry/polygon.hpp"
#include "cgal_polygon.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

using detail::UnionPath;

std::vector<PolygonWithHoles2> read_polygons(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<PolygonWithHoles2> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::size_t rings = 0;
    ls >> rings;
    PolygonWithHoles2 p;
    for (std::size_t r = 0; r < rings; ++r) {
      std::size_t n = 0;
      ls >> n;
      Polygon2 ring;
      for (std::size_t i = 0; i < n; ++i) {
        std::string x, y;
        ls >> x >> y;
        ring.vertices.emplace_back(std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr));
      }
      (r == 0 ? p.outer : p.holes.emplace_back()) = ring;
    }
    out.push_back(std::move(p));
  }
  return out;
}

void expect_same(const std::vector<PolygonWithHoles2>& a, const std::vector<PolygonWithHoles2>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].outer.vertices, b[i].outer.vertices) << "polygon " << i;
    ASSERT_EQ(a[i].holes.size(), b[i].holes.size()) << "polygon " << i;
    for (std::size_t h = 0; h < a[i].holes.size(); ++h) EXPECT_EQ(a[i].holes[h].vertices, b[i].holes[h].vertices);
  }
}

/// The polygons (in map order) with a vertex within `radius_m` of `c`: a crop like the SUMO selector's.
std::vector<PolygonWithHoles2> crop(const std::vector<PolygonWithHoles2>& map, const Eigen::Vector2d& c, double radius_m) {
  std::vector<PolygonWithHoles2> out;
  for (const auto& p : map)
    for (const auto& v : p.outer.vertices)
      if ((v - c).norm() <= radius_m) {
        out.push_back(p);
        break;
      }
  return out;
}

// Random 80 m crops of the corpus networks, many of them overlapping (centres drawn near a few anchors, so
// later crops find earlier crops' groups in the cache): grouped == direct on every crop, and the cache is used.
TEST(UnionGrouped, CorpusCropsMatchTheDirectUnion) {
  for (const char* net : {"grid", "spider"}) {
    const auto map = read_polygons(std::string(CF_TEST_DATA_DIR) + "/geometry/" + net + "_drivable.txt");
    ASSERT_GT(map.size(), 100u) << net;
    Eigen::Vector2d lo = map.front().outer.vertices.front(), hi = lo;
    for (const auto& p : map)
      for (const auto& v : p.outer.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    test::Rng rng(0x5eed0d01);
    const auto before = detail::group_cache_stats();
    std::vector<Eigen::Vector2d> anchors;
    for (int k = 0; k < 4; ++k) anchors.emplace_back(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
    for (int c = 0; c < 24; ++c) {
      const Eigen::Vector2d& a = anchors[static_cast<std::size_t>(c) % anchors.size()];
      const Eigen::Vector2d centre = a + Eigen::Vector2d(rng.uniform(-30, 30), rng.uniform(-30, 30));
      const auto polys = crop(map, centre, 80.0);
      if (polys.empty()) continue;
      SCOPED_TRACE(std::string(net) + " crop " + std::to_string(c) + " at " + test::repr(centre) + ", " +
                   std::to_string(polys.size()) + " polygons");
      expect_same(detail::union_polygons(polys, UnionPath::kGrouped), detail::union_polygons(polys, UnionPath::kDirect));
    }
    const auto after = detail::group_cache_stats();
    EXPECT_GT(after.hits, before.hits) << net << ": no crop reused a cached group";
    EXPECT_GT(after.misses, before.misses) << net;
  }
}

// Random polygon sets over several tiles (lane-like strips, rotated boxes, a ring with a hole), given twice in
// different orders and as subsets: grouped == direct each time, including on cache hits.
TEST(UnionGrouped, RandomPolygonSetsMatchTheDirectUnion) {
  test::Rng rng(0x5eed0d02);
  for (int c = 0; c < 30; ++c) {
    std::vector<PolygonWithHoles2> all;
    const Eigen::Vector2d off = c % 3 == 0 ? Eigen::Vector2d(5.0e5, 4.3e6) : Eigen::Vector2d(rng.uniform(-500, 500), 0);
    for (int k = 0; k < 40; ++k) {
      const OrientedBox b{off + Eigen::Vector2d(rng.uniform(0, 300), rng.uniform(0, 300)), rng.uniform(-3.1, 3.1),
                          rng.uniform(1, 40), rng.uniform(1, 4)};
      const auto cs = b.corners();
      all.push_back({Polygon2{{cs.begin(), cs.end()}}, {}});
    }
    const Eigen::Vector2d h = off + Eigen::Vector2d(rng.uniform(0, 300), rng.uniform(0, 300));
    all.push_back({Polygon2{{h + Eigen::Vector2d(-20, -20), h + Eigen::Vector2d(20, -20), h + Eigen::Vector2d(20, 20), h + Eigen::Vector2d(-20, 20)}},
                   {Polygon2{{h + Eigen::Vector2d(-5, -5), h + Eigen::Vector2d(-5, 5), h + Eigen::Vector2d(5, 5), h + Eigen::Vector2d(5, -5)}}}});
    SCOPED_TRACE("case " + std::to_string(c));
    expect_same(detail::union_polygons(all, UnionPath::kGrouped), detail::union_polygons(all, UnionPath::kDirect));
    // A subset: the polygons in the left 200 m (the groups entirely inside it are cache hits).
    std::vector<PolygonWithHoles2> part;
    for (const auto& p : all)
      if (p.outer.vertices.front().x() < off.x() + 200.0) part.push_back(p);
    if (!part.empty())
      expect_same(detail::union_polygons(part, UnionPath::kGrouped), detail::union_polygons(part, UnionPath::kDirect));
    expect_same(detail::union_polygons(all, UnionPath::kGrouped), detail::union_polygons(all, UnionPath::kDirect));
  }
}

// A single ring without holes takes the canonical form of itself (no arrangement): the same vertex lists as CGAL's
// union, bit for bit. Random simple rings: star polygons (angles strictly increasing, so simple) of 3-400 vertices
// in either orientation from any start, some at UTM-like offsets, with exactly collinear vertices inserted on
// axis-parallel runs (which the canonical form drops), grid-snapped coordinates (many equal x or y, exercising the
// lexicographic start), and the corpus maps' largest rings.
TEST(UnionSingleRing, EqualsTheDirectUnionBitForBit) {
  test::Rng rng(0x51a61e);
  int collinear_dropped = 0;
  for (int c = 0; c < 400; ++c) {
    const Eigen::Vector2d off = c % 4 == 0 ? Eigen::Vector2d(5.0e5 + rng.uniform(0, 1), 4.3e6) : Eigen::Vector2d(rng.uniform(-50, 50), 0);
    const int n = 3 + static_cast<int>(rng.uniform(0, c % 5 == 0 ? 400 : 40));
    const bool snap = c % 3 == 1;
    Polygon2 ring;
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * 3.141592653589793 * (k + rng.uniform(0.1, 0.9)) / n;
      const double r = rng.uniform(5, 60);
      Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
      if (snap) p = (p * 4.0).array().round() / 4.0;
      ring.vertices.push_back(off + p);
    }
    // Dedupe snapped neighbours (a ring needs distinct consecutive vertices), and keep only simple rings.
    Polygon2 clean;
    for (const auto& v : ring.vertices)
      if (clean.vertices.empty() || (v - clean.vertices.back()).norm() > 1e-6) clean.vertices.push_back(v);
    while (clean.vertices.size() > 1 && (clean.vertices.front() - clean.vertices.back()).norm() <= 1e-6) clean.vertices.pop_back();
    if (!is_simple(clean)) continue;
    // Exactly collinear extra vertices: a rectangle's side split at an exact midpoint.
    if (c % 2 == 0) {
      const double x0 = off.x() - 80, x1 = off.x() - 70, y0 = off.y() - 5, y1 = off.y() + 5;  // left of every star
      Polygon2 rect{{{x0, y0}, {x1, y0}, {x1, 0.5 * (y0 + y1)}, {x1, y1}, {0.5 * (x0 + x1), y1}, {x0, y1}}};
      if (c % 4 == 2) std::reverse(rect.vertices.begin(), rect.vertices.end());
      const auto got = detail::union_polygons({{rect, {}}}, UnionPath::kGrouped);
      ASSERT_EQ(got.size(), 1u);
      EXPECT_EQ(got[0].outer.vertices.size(), 4u);
      collinear_dropped += got[0].outer.vertices.size() == 4u;
      expect_same(got, detail::union_polygons({{rect, {}}}, UnionPath::kDirect));
    }
    if (rng.uniform(0, 1) < 0.5) std::reverse(clean.vertices.begin(), clean.vertices.end());
    std::rotate(clean.vertices.begin(), clean.vertices.begin() + static_cast<std::ptrdiff_t>(rng.uniform(0, clean.vertices.size() - 1)),
                clean.vertices.end());
    SCOPED_TRACE("case " + std::to_string(c) + ", " + std::to_string(clean.vertices.size()) + " vertices");
    expect_same(detail::union_polygons({{clean, {}}}, UnionPath::kGrouped), detail::union_polygons({{clean, {}}}, UnionPath::kDirect));
  }
  EXPECT_GT(collinear_dropped, 0);
  for (const char* name : {"grid", "spider"}) {
    const auto map = read_polygons(std::string(CF_TEST_DATA_DIR) + "/geometry/" + name + "_drivable.txt");
    ASSERT_FALSE(map.empty());
    std::size_t largest = 0;
    for (std::size_t i = 0; i < map.size(); ++i)
      if (map[i].outer.vertices.size() > map[largest].outer.vertices.size()) largest = i;
    const std::vector<PolygonWithHoles2> one{{map[largest].outer, {}}};
    SCOPED_TRACE(name);
    expect_same(detail::union_polygons(one, UnionPath::kGrouped), detail::union_polygons(one, UnionPath::kDirect));
  }
}

// Two threads union the same overlapping crops at once (sharing the cached exact groups): every result equals the
// direct union computed beforehand.
TEST(UnionGrouped, ConcurrentCropsShareTheCacheSafely) {
  const auto map = read_polygons(std::string(CF_TEST_DATA_DIR) + "/geometry/spider_drivable.txt");
  ASSERT_FALSE(map.empty());
  const Eigen::Vector2d c0 = map[map.size() / 2].outer.vertices.front();
  std::vector<std::vector<PolygonWithHoles2>> crops, want;
  for (int k = 0; k < 8; ++k) {
    crops.push_back(crop(map, c0 + Eigen::Vector2d(10.0 * k, -5.0 * k), 80.0));
    want.push_back(detail::union_polygons(crops.back(), UnionPath::kDirect));
  }
  std::vector<std::vector<PolygonWithHoles2>> got[2];
  auto work = [&](int t) {
    for (int r = 0; r < 2; ++r)
      for (std::size_t k = 0; k < crops.size(); ++k) got[t].push_back(detail::union_polygons(crops[(k + 3 * t) % crops.size()], UnionPath::kGrouped));
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (int t = 0; t < 2; ++t)
    for (std::size_t i = 0; i < got[t].size(); ++i) {
      SCOPED_TRACE("thread " + std::to_string(t) + " result " + std::to_string(i));
      expect_same(got[t][i], want[(i % crops.size() + 3 * static_cast<std::size_t>(t)) % crops.size()]);
    }
}

}  // namespace
}  // namespace cf::geometry
