// Vertex-vertex and vertex-edge snapping of adjacent polygons (see weld.hpp).
#include "weld.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "cf/geometry/buckets.hpp"
#include "cf/geometry/polygon.hpp"
#include "internal.hpp"

namespace cf::geometry::detail {

namespace {

struct VertexRef {
  std::size_t poly, ring, index;  // ring 0 = outer, h + 1 = hole h
};

Polygon2& ring_of(std::vector<PolygonWithHoles2>& p, std::size_t poly, std::size_t ring) {
  return ring == 0 ? p[poly].outer : p[poly].holes[ring - 1];
}

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

/// Step 1: vertices of different polygons within tol share the coordinates of the cluster's first vertex.
void snap_vertices(std::vector<PolygonWithHoles2>& p, const std::vector<VertexRef>& refs, double tol) {
  const std::size_t n = refs.size();
  auto at = [&](std::size_t i) -> Eigen::Vector2d& { return ring_of(p, refs[i].poly, refs[i].ring).vertices[refs[i].index]; };
  std::vector<std::size_t> by_x(n);
  std::iota(by_x.begin(), by_x.end(), 0);
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) {
    return std::make_tuple(at(a).x(), at(a).y(), a) < std::make_tuple(at(b).x(), at(b).y(), b);
  });
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t i = by_x[s];
    for (std::size_t t = s + 1; t < n && at(by_x[t]).x() - at(i).x() <= tol; ++t) {
      const std::size_t j = by_x[t];
      if (refs[i].poly == refs[j].poly || (at(i) - at(j)).norm() > tol) continue;
      const std::size_t ri = find_root(parent, i), rj = find_root(parent, j);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);  // the root is the cluster's first vertex
    }
  }
  std::vector<Eigen::Vector2d> orig(n);
  for (std::size_t i = 0; i < n; ++i) orig[i] = at(i);
  for (std::size_t i = 0; i < n; ++i) at(i) = orig[find_root(parent, i)];
}

/// Step 2: vertices within tol of an edge (strictly between its ends) of another polygon are inserted into it.
void insert_on_edges(std::vector<PolygonWithHoles2>& p, const std::vector<VertexRef>& refs, double tol) {
  struct Edge {
    std::size_t poly, ring, index;  // edge from vertex index to index + 1 (cyclic)
    Eigen::Vector2d a, b;
    Aabb box;
  };
  std::vector<Edge> edges;
  Aabb all;
  for (std::size_t pi = 0; pi < p.size(); ++pi)
    for (std::size_t r = 0; r <= p[pi].holes.size(); ++r) {
      const auto& v = ring_of(p, pi, r).vertices;
      for (std::size_t i = 0; i < v.size(); ++i) {
        Edge e{pi, r, i, v[i], v[(i + 1) % v.size()], {}};
        e.box.add(e.a);
        e.box.add(e.b);
        e.box.lo -= Eigen::Vector2d(tol, tol);
        e.box.hi += Eigen::Vector2d(tol, tol);
        all.add(e.box);
        edges.push_back(e);
      }
    }
  if (edges.empty()) return;
  // Uniform grid over the edges' boxes (about one edge per cell).
  const int side = static_cast<int>(std::clamp(std::ceil(std::sqrt(static_cast<double>(edges.size()))), 1.0, 512.0));
  const Eigen::Vector2d span = all.hi - all.lo;
  const double inv_x = span.x() > 0 ? side / span.x() : 0.0, inv_y = span.y() > 0 ? side / span.y() : 0.0;
  auto cell = [&](double v, double lo, double inv) { return std::clamp(static_cast<int>(std::floor((v - lo) * inv)), 0, side - 1); };
  const auto grid = build_buckets(edges.size(), static_cast<std::size_t>(side) * side, [&](std::size_t i, auto&& add) {
    const Aabb& b = edges[i].box;
    for (int y = cell(b.lo.y(), all.lo.y(), inv_y); y <= cell(b.hi.y(), all.lo.y(), inv_y); ++y)
      for (int x = cell(b.lo.x(), all.lo.x(), inv_x); x <= cell(b.hi.x(), all.lo.x(), inv_x); ++x)
        add(static_cast<std::size_t>(y) * side + static_cast<std::size_t>(x));
  });
  // Inserts per edge: (parameter along the edge, vertex).
  std::vector<std::vector<std::pair<double, Eigen::Vector2d>>> inserts(edges.size());
  for (const VertexRef& ref : refs) {
    const Eigen::Vector2d q = ring_of(p, ref.poly, ref.ring).vertices[ref.index];
    if (!(q.x() >= all.lo.x() && q.x() <= all.hi.x() && q.y() >= all.lo.y() && q.y() <= all.hi.y())) continue;
    const std::size_t c = static_cast<std::size_t>(cell(q.y(), all.lo.y(), inv_y)) * side + cell(q.x(), all.lo.x(), inv_x);
    for (int k = grid.start[c]; k < grid.start[c + 1]; ++k) {
      const Edge& e = edges[static_cast<std::size_t>(grid.items[static_cast<std::size_t>(k)])];
      if (e.poly == ref.poly || q == e.a || q == e.b) continue;
      if (q.x() < e.box.lo.x() || q.x() > e.box.hi.x() || q.y() < e.box.lo.y() || q.y() > e.box.hi.y()) continue;
      const Eigen::Vector2d d = e.b - e.a;
      const double len2 = d.squaredNorm();
      if (!(len2 > 0.0)) continue;
      const double t = (q - e.a).dot(d) / len2;
      if (!(t > 0.0 && t < 1.0) || point_segment_distance(q, e.a, e.b) > tol) continue;
      inserts[static_cast<std::size_t>(&e - edges.data())].emplace_back(t, q);
    }
  }
  // Rebuild the rings that received vertices.
  std::size_t ei = 0;
  for (std::size_t pi = 0; pi < p.size(); ++pi)
    for (std::size_t r = 0; r <= p[pi].holes.size(); ++r) {
      auto& v = ring_of(p, pi, r).vertices;
      std::vector<Eigen::Vector2d> out;
      bool changed = false;
      for (std::size_t i = 0; i < v.size(); ++i, ++ei) {
        out.push_back(v[i]);
        auto& ins = inserts[ei];
        if (ins.empty()) continue;
        changed = true;
        std::sort(ins.begin(), ins.end(), [](const auto& a, const auto& b) {
          return std::make_tuple(a.first, a.second.x(), a.second.y()) < std::make_tuple(b.first, b.second.x(), b.second.y());
        });
        for (const auto& [t, q] : ins)
          if (out.back() != q) out.push_back(q);
      }
      if (changed) v = std::move(out);
    }
}

void drop_repeats(Polygon2& ring) {
  auto& v = ring.vertices;
  v.erase(std::unique(v.begin(), v.end()), v.end());
  while (v.size() > 1 && v.front() == v.back()) v.pop_back();
}

}  // namespace

std::vector<PolygonWithHoles2> weld_polygons(const std::vector<PolygonWithHoles2>& polygons, double tol_m) {
  std::vector<PolygonWithHoles2> p = polygons;
  if (p.size() < 2) return p;
  std::vector<VertexRef> refs;
  for (std::size_t pi = 0; pi < p.size(); ++pi)
    for (std::size_t r = 0; r <= p[pi].holes.size(); ++r)
      for (std::size_t i = 0; i < ring_of(p, pi, r).vertices.size(); ++i) refs.push_back({pi, r, i});
  snap_vertices(p, refs, tol_m);
  for (auto& pw : p) {
    drop_repeats(pw.outer);
    for (auto& h : pw.holes) drop_repeats(h);
  }
  refs.clear();
  for (std::size_t pi = 0; pi < p.size(); ++pi)
    for (std::size_t r = 0; r <= p[pi].holes.size(); ++r)
      for (std::size_t i = 0; i < ring_of(p, pi, r).vertices.size(); ++i) refs.push_back({pi, r, i});
  insert_on_edges(p, refs, tol_m);
  return p;
}

}  // namespace cf::geometry::detail
