// Everything that needs CGAL: simplicity checks (Epick predicates) and the Boolean union of drivable
// polygons (Epeck, because the constructed intersection vertices feed further predicates).
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <map>
#include <memory>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <string>
#include <tuple>

#include "cf/base/polygon_cache.hpp"
#include "cf/geometry/error.hpp"
#include "cf/geometry/tolerance.hpp"
#include "cf/geometry/polygon.hpp"
#include "cgal_convert.hpp"
#include "cgal_polygon.hpp"
#include "internal.hpp"
#include "weld.hpp"

namespace cf::geometry {

std::optional<std::string> simplicity_problem(const Polygon2& p) {
  const auto& v = p.vertices;
  const std::size_t n = v.size();
  if (n < 3) return "fewer than 3 vertices (" + std::to_string(n) + ")";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % n];
    if (!std::isfinite(a.x()) || !std::isfinite(a.y())) return "non-finite vertex " + std::to_string(i);
    if ((a - b).norm() <= tolerance::kCoincident_m)
      return "repeated vertex " + std::to_string((i + 1) % n) + " at " + detail::fmt_point(b);
  }
  const auto poly = detail::to_cgal<detail::Epick>(p);
  if (poly.is_simple()) return std::nullopt;
  // Locate the first offending pair of edges for the message (O(n^2), only on failure).
  using Seg = detail::Epick::Segment_2;
  using Pt = detail::Epick::Point_2;
  auto seg = [&](std::size_t i) {
    return Seg(Pt(v[i].x(), v[i].y()), Pt(v[(i + 1) % n].x(), v[(i + 1) % n].y()));
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      const Seg si = seg(i), sj = seg(j);
      const auto inter = CGAL::intersection(si, sj);
      if (!inter) continue;
      Eigen::Vector2d at;
      if (const Pt* q = boost::get<Pt>(&*inter)) {
        if (adjacent) continue;  // adjacent edges share their common vertex
        at = {CGAL::to_double(q->x()), CGAL::to_double(q->y())};
      } else if (const Seg* s = boost::get<Seg>(&*inter)) {
        // Collinear overlap (also for adjacent edges that fold back).
        const Pt q = adjacent ? (s->source() == si.target() || s->source() == si.source() ? s->target() : s->source())
                              : s->source();
        at = {CGAL::to_double(q.x()), CGAL::to_double(q.y())};
      } else {
        continue;
      }
      return "self-intersecting at " + detail::fmt_point(at) + " (edges " + std::to_string(i) + " and " +
             std::to_string(j) + ")";
    }
  }
  return "self-intersecting";
}

bool is_simple(const Polygon2& p) { return !simplicity_problem(p).has_value(); }

namespace detail {

namespace {

/// Deterministic total order of output rings: lexicographic on the (canonical) vertex lists.
bool ring_less(const Polygon2& a, const Polygon2& b) {
  return std::lexicographical_compare(a.vertices.begin(), a.vertices.end(), b.vertices.begin(), b.vertices.end(),
                                      [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
                                        return std::make_pair(p.x(), p.y()) < std::make_pair(q.x(), q.y());
                                      });
}

using EPoint = Epeck::Point_2;

/// Exact ring (outer CCW or hole CW) in canonical form: no vertex strictly between its neighbours on one line
/// (so the corners of the region only, whatever subdivisions the arrangement kept), the requested orientation,
/// starting at the lexicographically smallest vertex (among repeated occurrences of it, at the rotation whose
/// vertex sequence is smallest). All predicates exact: the result is a function of the exact ring's point set.
/// K is Epeck for the union's rings, or Epick for a ring of input doubles (whose predicates are then exact too).
template <class K>
std::vector<typename K::Point_2> canonical_ring(const CGAL::Polygon_2<K>& ring, bool ccw) {
  using Point = typename K::Point_2;
  std::vector<Point> v(ring.vertices_begin(), ring.vertices_end());
  bool changed = true;
  while (changed && v.size() > 3) {
    changed = false;
    std::vector<Point> kept;
    kept.reserve(v.size());
    const std::size_t n = v.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point& prev = kept.empty() ? v[(i + n - 1) % n] : kept.back();
      const Point& next = v[(i + 1) % n];
      if (CGAL::collinear(prev, v[i], next) && CGAL::collinear_are_strictly_ordered_along_line(prev, v[i], next)) {
        changed = true;
        continue;
      }
      kept.push_back(v[i]);
    }
    v = std::move(kept);
  }
  if (v.size() < 3) return v;
  // The start: the smallest vertex; a vertex visited twice (a pinch) starts the smaller rotation.
  bool repeated = false;
  auto smallest = [&] {
    std::size_t best = 0;
    repeated = false;
    for (std::size_t i = 1; i < v.size(); ++i) {
      const auto c = CGAL::compare_xy(v[i], v[best]);
      if (c == CGAL::SMALLER) {
        best = i;
        repeated = false;
      } else if (c == CGAL::EQUAL) {
        repeated = true;
        for (std::size_t k = 1; k < v.size(); ++k) {
          const auto d = CGAL::compare_xy(v[(i + k) % v.size()], v[(best + k) % v.size()]);
          if (d == CGAL::EQUAL) continue;
          if (d == CGAL::SMALLER) best = i;
          break;
        }
      }
    }
    return best;
  };
  std::size_t best = smallest();
  // Orientation: the turn at the smallest vertex (a convex corner of the ring), exactly; at a pinch or spike
  // there, the sign of the exact signed area.
  CGAL::Orientation turn = CGAL::COLLINEAR;
  if (!repeated) turn = CGAL::orientation(v[(best + v.size() - 1) % v.size()], v[best], v[(best + 1) % v.size()]);
  if (turn == CGAL::COLLINEAR) {  // a pinch or a spike at the smallest vertex
    Epeck::FT area2 = 0;  // exact for either kernel (Epick's coordinates are doubles)
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::size_t j = (i + 1) % v.size();
      area2 += Epeck::FT(v[i].x()) * Epeck::FT(v[j].y()) - Epeck::FT(v[i].y()) * Epeck::FT(v[j].x());
    }
    turn = CGAL::sign(area2) == CGAL::POSITIVE ? CGAL::LEFT_TURN : CGAL::RIGHT_TURN;
  }
  if ((turn == CGAL::LEFT_TURN) != ccw) {
    std::reverse(v.begin(), v.end());
    best = smallest();
  }
  std::rotate(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(best), v.end());
  return v;
}

Polygon2 rounded_ring(const std::vector<EPoint>& ring) {
  Polygon2 r;
  r.vertices.reserve(ring.size());
  for (const auto& p : ring) r.vertices.emplace_back(correctly_rounded(p.x()), correctly_rounded(p.y()));
  return r;
}

/// A ring of input doubles (Epick points hold them exactly) as doubles.
Polygon2 rounded_ring(const std::vector<Epick::Point_2>& ring) {
  Polygon2 r;
  r.vertices.reserve(ring.size());
  for (const auto& p : ring) r.vertices.emplace_back(p.x(), p.y());
  return r;
}

}  // namespace

double correctly_rounded(const Epeck::FT& v) {
  const auto approx = CGAL::to_interval(v);
  if (approx.first == approx.second) return approx.first;  // an input coordinate (or any exactly known double)
  const auto& e = v.exact();
  using ET = std::decay_t<decltype(e)>;
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  double d = CGAL::to_interval(e).first;
  while (ET(d) > e) d = std::nextafter(d, -kInfD);
  while (ET(std::nextafter(d, kInfD)) <= e) d = std::nextafter(d, kInfD);
  if (ET(d) == e) return d;
  const double up = std::nextafter(d, kInfD);  // d < e < up
  const ET twice = e + e, mid2 = ET(d) + ET(up);
  if (twice < mid2) return d;
  if (twice > mid2) return up;
  return (std::bit_cast<std::uint64_t>(d) & 1u) == 0 ? d : up;  // a tie: the even significand
}

namespace {

using EPolygon = CGAL::Polygon_with_holes_2<Epeck>;

/// The input validated (every ring simple) and welded (shared edges bit for bit); a ring the weld made
/// non-simple keeps its input shape.
std::vector<PolygonWithHoles2> welded_input(const std::vector<PolygonWithHoles2>& polygons) {
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    if (auto why = simplicity_problem(polygons[i].outer))
      throw GeometryError("DrivableArea: polygon " + std::to_string(i) + " outer ring: " + *why);
    for (std::size_t h = 0; h < polygons[i].holes.size(); ++h)
      if (auto why = simplicity_problem(polygons[i].holes[h]))
        throw GeometryError("DrivableArea: polygon " + std::to_string(i) + " hole " + std::to_string(h) + ": " + *why);
  }
  std::vector<PolygonWithHoles2> welded = weld_polygons(polygons, tolerance::kWeld_m);
  for (std::size_t i = 0; i < welded.size(); ++i) {
    auto keep = [](Polygon2& w, const Polygon2& in) {
      if (w.vertices != in.vertices && simplicity_problem(w)) w = in;
    };
    keep(welded[i].outer, polygons[i].outer);
    for (std::size_t h = 0; h < welded[i].holes.size(); ++h) keep(welded[i].holes[h], polygons[i].holes[h]);
  }
  return welded;
}

/// One welded polygon as exact pieces (its holes subtracted).
void add_exact(const PolygonWithHoles2& pw, std::vector<EPolygon>& out) {
  if (pw.holes.empty()) {
    out.emplace_back(to_cgal<Epeck>(oriented(pw.outer, true)));
    return;
  }
  CGAL::Polygon_set_2<Epeck> piece(to_cgal<Epeck>(oriented(pw.outer, true)));
  for (const auto& hole : pw.holes) piece.difference(to_cgal<Epeck>(oriented(hole, true)));
  piece.polygons_with_holes(std::back_inserter(out));
}

/// Exact union of exact pieces. Aggregated (CGAL's divide-and-conquer join over all pieces at once): joining
/// the pieces one by one re-sweeps the growing arrangement for every piece, quadratic in their number.
std::vector<EPolygon> exact_union(const std::vector<EPolygon>& pieces) {
  CGAL::Polygon_set_2<Epeck> all;
  if (!pieces.empty()) all.join(pieces.begin(), pieces.end());
  std::vector<EPolygon> out;
  all.polygons_with_holes(std::back_inserter(out));
  return out;
}

// Pre-merged groups: the cached exact unions are shared between threads (CGAL's lazy numbers are reference
// counted atomically and evaluated under std::call_once only when CGAL_HAS_THREADS is defined).
#ifndef CGAL_HAS_THREADS
#error "cf_geometry shares exact CGAL objects between threads: CGAL_HAS_THREADS must be defined"
#endif

/// Tile side (m) of the pre-merge groups: a polygon belongs to the tile holding its bounding-box centre, a rule
/// that does not depend on the crop, so crops that overlap share the groups of their common interior. It
/// affects speed only: any grouping gives the same exact region, and the output is a function of the region.
constexpr double kGroupTile_m = 128.0;

/// Exact unions of welded polygon groups, shared by every scene and thread. A key is the group's welded polygons
/// (compared vertex for vertex on a hash match), so a hit is the union of exactly these polygons. Bounded: at most
/// kGroupCacheVertices input vertices in all (about 150 bytes of exact objects each); the least recently used go
/// first.
constexpr std::size_t kGroupCacheVertices = 400'000;
using GroupCache = cf::PolygonCache<std::vector<EPolygon>>;

GroupCache& group_cache() {
  static GroupCache cache(std::numeric_limits<std::size_t>::max(), kGroupCacheVertices);
  return cache;
}

/// The exact pieces of the welded polygons grouped by tile: a group of one polygon as it is, a larger group as
/// its (cached) exact union.
void group_union_pieces(const std::vector<PolygonWithHoles2>& welded, std::vector<EPolygon>& pieces) {
  GroupCache& cache = group_cache();
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> tiles;
  for (std::size_t i = 0; i < welded.size(); ++i) {
    Eigen::Vector2d lo = welded[i].outer.vertices.front(), hi = lo;
    for (const auto& v : welded[i].outer.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    auto tile = [](double c) { return static_cast<long long>(std::clamp(std::floor(c / kGroupTile_m), -1e15, 1e15)); };
    tiles[{tile(0.5 * (lo.x() + hi.x())), tile(0.5 * (lo.y() + hi.y()))}].push_back(i);
  }
  std::vector<PolygonWithHoles2> group;
  for (const auto& [key, members] : tiles) {
    if (members.size() == 1) {
      add_exact(welded[members.front()], pieces);
      continue;
    }
    group.clear();
    for (std::size_t i : members) group.push_back(welded[i]);
    const auto merged = cache.get(group, [&] {
      std::vector<EPolygon> exact;
      for (const auto& pw : group) add_exact(pw, exact);
      return std::make_shared<const std::vector<EPolygon>>(exact_union(exact));
    });
    pieces.insert(pieces.end(), merged->begin(), merged->end());
  }
}

/// The exact union as doubles: canonical rings, correctly rounded, sliver holes dropped, in a total order.
std::vector<PolygonWithHoles2> canonical_output(const std::vector<EPolygon>& out) {
  std::vector<PolygonWithHoles2> r;
  r.reserve(out.size());
  for (const auto& pw : out) {
    PolygonWithHoles2 q;
    q.outer = rounded_ring(canonical_ring(pw.outer_boundary(), true));
    for (auto h = pw.holes_begin(); h != pw.holes_end(); ++h) q.holes.push_back(rounded_ring(canonical_ring(*h, false)));
    // Sliver holes (mean width 2 area / perimeter below the weld tolerance) are rounding artefacts of nearly
    // coincident edges the weld did not pair up: dropped, so they never depend on the frame.
    std::erase_if(q.holes, [](const Polygon2& h) {
      double perim = 0.0;
      for (std::size_t i = 0; i < h.vertices.size(); ++i) perim += (h.vertices[(i + 1) % h.vertices.size()] - h.vertices[i]).norm();
      return !(2.0 * std::abs(signed_area(h)) >= tolerance::kWeld_m * perim);
    });
    std::sort(q.holes.begin(), q.holes.end(), ring_less);
    r.push_back(std::move(q));
  }
  std::sort(r.begin(), r.end(), [](const PolygonWithHoles2& a, const PolygonWithHoles2& b) { return ring_less(a.outer, b.outer); });
  return r;
}

}  // namespace

GroupCacheStats group_cache_stats() {
  const auto s = group_cache().stats();
  return {s.hits, s.misses};
}

std::vector<PolygonWithHoles2> union_polygons(const std::vector<PolygonWithHoles2>& polygons, UnionPath path) {
  const std::vector<PolygonWithHoles2> welded = welded_input(polygons);
  // One simple ring without holes is its own union (a disk: one outer ring, no hole, the same points), so its
  // canonical form is the union's without the arrangement sweep, which at 100,000 vertices was 80 % of a drivable
  // area's construction and grew faster than n log n (lazy exact nodes per vertex out of cache).
  if (path == UnionPath::kGrouped && welded.size() == 1 && welded.front().holes.empty()) {
    PolygonWithHoles2 q;
    q.outer = rounded_ring(canonical_ring(to_cgal<Epick>(welded.front().outer), true));
    return {std::move(q)};
  }
  std::vector<EPolygon> pieces;
  pieces.reserve(welded.size());
  if (path == UnionPath::kDirect) {
    for (const auto& pw : welded) add_exact(pw, pieces);
  } else {
    group_union_pieces(welded, pieces);
  }
  return canonical_output(exact_union(pieces));
}

}  // namespace detail
}  // namespace cf::geometry
