// Drivable area: CGAL union once per scene (cgal_polygon.cpp), then a uniform grid over the boundary segments
// for per-pose queries (nearest boundary segment, crossing-number point location).
#include "cf/geometry/buckets.hpp"
#include "cf/geometry/drivable.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "cf/geometry/error.hpp"
#include "cf/geometry/tolerance.hpp"
#include "cf/geometry/polygon.hpp"
#include "cgal_polygon.hpp"
#include "internal.hpp"

namespace cf::geometry {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Sample spacing (m) of the box points whose distance from the area defines a negative clearance.
constexpr double kSampleStep_m = 0.1;
/// Slack (m) of the per-cell candidate lists and of every pruning bound over them, far above rounding: this
/// much, plus 64 ulps of the largest coordinate involved (`Impl::slack_m`, `slack_at`), so the argument holds
/// at map coordinates in the millions of metres as well.
constexpr double kCandSlack_m = 1e-9;
double slack_at(double magnitude_m) {
  return kCandSlack_m + 64.0 * std::numeric_limits<double>::epsilon() * std::abs(magnitude_m);
}

struct Segment {
  Eigen::Vector2d a, b;
  detail::Aabb box;
};

/// Per-thread "visited in this query" marks for the segments of one area: a query starts a new generation,
/// so nothing is cleared between queries (the marks are reset only when the generation counter wraps).
class SeenStamps {
 public:
  void begin(std::size_t n) {
    if (stamp_.size() < n) stamp_.resize(n, 0);
    if (++gen_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      gen_ = 1;
    }
  }
  /// True the first time segment i is seen in this query.
  bool first_visit(std::size_t i) {
    if (stamp_[i] == gen_) return false;
    stamp_[i] = gen_;
    return true;
  }

 private:
  std::vector<std::uint32_t> stamp_;
  std::uint32_t gen_ = 0;
};

SeenStamps& seen_stamps(std::size_t n) {
  thread_local SeenStamps s;
  s.begin(n);
  return s;
}
}  // namespace

struct DrivableArea::Impl {
  std::vector<PolygonWithHoles2> polygons;
  std::vector<Segment> segs;
  struct Ring {
    Eigen::Vector2d vertex;  // any vertex, to test whether a whole ring lies inside a box
    detail::Aabb box;
  };
  std::vector<Ring> rings;
  // Uniform grid over the boundary's bounding box; cell (i, j) lists the segments whose AABB meets it.
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double cell_m = 1.0;
  double slack_m = kCandSlack_m;  // slack_at(the largest boundary coordinate)
  int nx = 0, ny = 0;
  std::vector<int> cell_start;  // CSR offsets, size nx*ny+1
  std::vector<int> cell_segs;
  // Per cell: the segments that can be nearest to some point of the cell (mindist(cell, s) <= min over s' of
  // maxdist(cell, s')), so the nearest boundary segment to any box is among its cells' candidates.
  std::vector<int> cand_start;
  std::vector<int> cand_segs;
  // Per cell: 0 outside, 1 inside (no segment meets the cell), 2 mixed.
  std::vector<unsigned char> status;
  // Per cell: distance from the cell to the nearest segment (a lower bound for every point of the cell).
  std::vector<double> cell_lb;
  // Per cell: the segment nearest to the cell centre (a warm start for box queries).
  std::vector<int> cell_near;

  detail::Aabb cell_box(int i, int j) const {
    detail::Aabb b;
    b.add(Eigen::Vector2d(origin.x() + i * cell_m, origin.y() + j * cell_m));
    b.add(Eigen::Vector2d(origin.x() + (i + 1) * cell_m, origin.y() + (j + 1) * cell_m));
    return b;
  }
  static double rect_segment_distance(const detail::Aabb& r, const Segment& s) {
    const Eigen::Vector2d c = 0.5 * (r.lo + r.hi), h = 0.5 * (r.hi - r.lo);
    return detail::local_segment_rect_distance(s.a - c, s.b - c, h.x(), h.y());
  }

  void build_candidates() {
    const std::size_t ncell = static_cast<std::size_t>(nx) * ny;
    cand_start.assign(ncell + 1, 0);
    status.assign(ncell, 2);
    cell_lb.assign(ncell, 0.0);
    cell_near.assign(ncell, 0);
    std::vector<int> found;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * nx + i;
        const detail::Aabb r = cell_box(i, j);
        const Eigen::Vector2d corner[4] = {r.lo, r.hi, {r.lo.x(), r.hi.y()}, {r.hi.x(), r.lo.y()}};
        // Upper bound of the nearest-segment distance over the cell: min over segments of the max corner
        // distance (point-segment distance is convex, so its maximum over the cell is at a corner).
        const double ub = nearest(r, [&](const Segment& sg, double) {
          double m = 0.0;
          for (const auto& p : corner) m = std::max(m, point_segment_distance(p, sg.a, sg.b));
          return m;
        });
        cell_lb[c] = nearest(r, [&](const Segment& sg, double) { return rect_segment_distance(r, sg); });
        {
          const Eigen::Vector2d mid = 0.5 * (r.lo + r.hi);
          detail::Aabb mq;
          mq.add(mid);
          double bd = kInf;
          nearest(mq, [&](const Segment& sg, double) {
            const double d = point_segment_distance(mid, sg.a, sg.b);
            if (d < bd) bd = d, cell_near[c] = static_cast<int>(&sg - segs.data());
            return d;
          });
        }
        // The slack keeps every segment that can be nearest despite the rounding of ub and of the distances.
        const double lim = ub + slack_m;
        found.clear();
        const int k = static_cast<int>(std::ceil(lim / cell_m));
        for (int jj = std::max(0, j - k); jj <= std::min(ny - 1, j + k); ++jj)
          for (int ii = std::max(0, i - k); ii <= std::min(nx - 1, i + k); ++ii) {
            const std::size_t cc = static_cast<std::size_t>(jj) * nx + ii;
            for (int q = cell_start[cc]; q < cell_start[cc + 1]; ++q) {
              const int si = cell_segs[static_cast<std::size_t>(q)];
              if (rect_segment_distance(r, segs[static_cast<std::size_t>(si)]) <= lim) found.push_back(si);
            }
          }
        std::sort(found.begin(), found.end());
        found.erase(std::unique(found.begin(), found.end()), found.end());
        cand_segs.insert(cand_segs.end(), found.begin(), found.end());
        cand_start[c + 1] = static_cast<int>(cand_segs.size());
        if (cell_start[c] == cell_start[c + 1]) status[c] = inside_full(0.5 * (r.lo + r.hi)) ? 1 : 0;
      }
  }

  int col(double x) const { return std::clamp(static_cast<int>(std::floor((x - origin.x()) / cell_m)), 0, nx - 1); }
  int row(double y) const { return std::clamp(static_cast<int>(std::floor((y - origin.y()) / cell_m)), 0, ny - 1); }

  void build() {
    for (const auto& pw : polygons) {
      auto add_ring = [&](const Polygon2& r) {
        Ring ring;
        ring.vertex = r.vertices.front();
        const std::size_t n = r.vertices.size();
        for (std::size_t i = 0; i < n; ++i) {
          Segment s{r.vertices[i], r.vertices[(i + 1) % n], {}};
          s.box.add(s.a);
          s.box.add(s.b);
          ring.box.add(s.a);
          segs.push_back(s);
        }
        rings.push_back(ring);
      };
      add_ring(pw.outer);
      for (const auto& h : pw.holes) add_ring(h);
    }
    if (segs.empty()) return;
    detail::Aabb all;
    double total_len = 0.0;
    for (const auto& s : segs) {
      all.add(s.box);
      total_len += (s.b - s.a).norm();
    }
    // About two mean segment lengths per cell, capped at ~4M cells.
    const Eigen::Vector2d ext = all.hi - all.lo;
    cell_m = std::max({2.0 * total_len / static_cast<double>(segs.size()), 1e-3,
                       std::sqrt(std::max(ext.x(), 1e-3) * std::max(ext.y(), 1e-3) / 4.0e6)});
    origin = all.lo;
    slack_m = slack_at(std::max({std::abs(all.lo.x()), std::abs(all.lo.y()), std::abs(all.hi.x()), std::abs(all.hi.y())}));
    nx = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_m)) + 1);
    ny = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_m)) + 1);
    Buckets cells = build_buckets(segs.size(), static_cast<std::size_t>(nx) * ny, [&](std::size_t k, auto&& add) {
      const auto& s = segs[k];
      for (int j = row(s.box.lo.y()); j <= row(s.box.hi.y()); ++j)
        for (int i = col(s.box.lo.x()); i <= col(s.box.hi.x()); ++i) add(static_cast<std::size_t>(j) * nx + i);
    });
    cell_start = std::move(cells.start);
    cell_segs = std::move(cells.items);
  }

  /// Minimum of dist(query, segment) over all boundary segments, searching grid rings outwards from the
  /// query's AABB `q` until no unvisited cell can hold a closer segment. `dist(seg, best)` may return any
  /// value >= best when the segment cannot improve on `best`.
  template <class Dist>
  double nearest(const detail::Aabb& q, const Dist& dist) const {
    double best = kInf;
    int i0 = col(q.lo.x()), i1 = col(q.hi.x()), j0 = row(q.lo.y()), j1 = row(q.hi.y());
    auto visit = [&](int i, int j) {
      const std::size_t c = static_cast<std::size_t>(j) * nx + i;
      for (int k = cell_start[c]; k < cell_start[c + 1]; ++k) {
        const Segment& s = segs[static_cast<std::size_t>(cell_segs[static_cast<std::size_t>(k)])];
        if (q.distance(s.box) >= best) continue;
        best = std::min(best, dist(s, best));
      }
    };
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) visit(i, j);
    for (;;) {
      if (best == 0.0) return best;
      // Every unvisited segment lies outside the visited cell rectangle (sides at the grid edge are closed).
      double margin = kInf;
      if (i0 > 0) margin = std::min(margin, q.lo.x() - (origin.x() + i0 * cell_m));
      if (i1 < nx - 1) margin = std::min(margin, origin.x() + (i1 + 1) * cell_m - q.hi.x());
      if (j0 > 0) margin = std::min(margin, q.lo.y() - (origin.y() + j0 * cell_m));
      if (j1 < ny - 1) margin = std::min(margin, origin.y() + (j1 + 1) * cell_m - q.hi.y());
      if (best <= margin) return best;  // also returns when the whole grid has been visited (margin = inf)
      const int ni0 = std::max(0, i0 - 1), ni1 = std::min(nx - 1, i1 + 1);
      const int nj0 = std::max(0, j0 - 1), nj1 = std::min(ny - 1, j1 + 1);
      for (int j = nj0; j <= nj1; ++j)
        for (int i = ni0; i <= ni1; ++i)
          if (i < i0 || i > i1 || j < j0 || j > j1) visit(i, j);
      i0 = ni0, i1 = ni1, j0 = nj0, j1 = nj1;
    }
  }

  /// Distance from p to the nearest boundary segment. Inside the grid: the minimum over the candidates of
  /// p's cell (they include every segment that can be nearest to a point of the cell); outside it: the
  /// ring search. Either way the minimum of point_segment_distance over a set holding the nearest segment.
  double point_boundary_distance(const Eigen::Vector2d& p) const {
    const double fx = (p.x() - origin.x()) / cell_m, fy = (p.y() - origin.y()) / cell_m;
    if (fx >= 0.0 && fy >= 0.0 && fx < nx && fy < ny) {
      const std::size_t c = static_cast<std::size_t>(row(p.y())) * nx + col(p.x());
      double best = kInf;
      for (int k = cand_start[c]; k < cand_start[c + 1]; ++k) {
        const Segment& s = segs[static_cast<std::size_t>(cand_segs[static_cast<std::size_t>(k)])];
        if (s.box.distance2_to(p) > (best + slack_m) * (best + slack_m)) continue;
        best = std::min(best, point_segment_distance(p, s.a, s.b));
      }
      return best;
    }
    detail::Aabb q;
    q.add(p);
    return nearest(q, [&](const Segment& s, double) { return point_segment_distance(p, s.a, s.b); });
  }

  /// Distance of p from the area (0 inside).
  double excursion(const Eigen::Vector2d& p) const { return inside(p) ? 0.0 : point_boundary_distance(p); }

  /// The largest excursion(p) over the (nl+1) x (nw+1) samples p = c + u_i ax + v_j ay of a box with half
  /// extents hl, hw (u_i = -hl + 2 hl i / nl, v_j likewise; nl, nw the smallest counts giving a spacing of at
  /// most kSampleStep_m). Exactly the maximum over every sample, found by branch and bound: the signed
  /// distance to the boundary (negative inside) is 1-Lipschitz, so no sample of a block of the sample grid
  /// within radius r of a point q exceeds sd(q) + r; blocks whose bound cannot beat the best sample found so
  /// far are not sampled. A pruned sample is strictly below the result (the bound carries a slack far above
  /// rounding, see slack_at), so the result is the same double as a full scan.
  ///
  /// With `lower` > 0 only a maximum above it is wanted: the search starts from it, and the result is `lower`
  /// when no sample exceeds it (else the exact maximum, as without it).
  double max_sample_excursion(const Eigen::Vector2d& c, const Eigen::Vector2d& ax, const Eigen::Vector2d& ay,
                              double hl, double hw, double lower = 0.0) const {
    const int nl = std::max(1, static_cast<int>(std::ceil(2.0 * hl / kSampleStep_m)));
    const int nw = std::max(1, static_cast<int>(std::ceil(2.0 * hw / kSampleStep_m)));
    auto u_at = [&](int i) { return -hl + 2.0 * hl * i / nl; };
    auto v_at = [&](int j) { return -hw + 2.0 * hw * j / nw; };
    auto sample = [&](int i, int j) { return excursion(c + u_at(i) * ax + v_at(j) * ay); };
    // The corners first: a box poking out of the area usually has its farthest sample there.
    double worst = std::max({lower, sample(0, 0), sample(nl, 0), sample(0, nw), sample(nl, nw)});
    const double slack = std::max(slack_m, slack_at(std::max(std::abs(c.x()), std::abs(c.y())) + hl + hw));
    struct Block {
      int i0, i1, j0, j1;
      double bound;
    };
    auto make_block = [&](int i0, int i1, int j0, int j1) {
      const double uc = 0.5 * (u_at(i0) + u_at(i1)), vc = 0.5 * (v_at(j0) + v_at(j1));
      const double hu = 0.5 * (u_at(i1) - u_at(i0)), hv = 0.5 * (v_at(j1) - v_at(j0));
      const Eigen::Vector2d q = c + uc * ax + vc * ay;
      const double d = point_boundary_distance(q);
      const double sd = inside(q) ? -d : d;
      return Block{i0, i1, j0, j1, sd + std::sqrt(hu * hu + hv * hv) + slack};
    };
    // Depth-first, the child with the larger bound first; blocks of at most kLeaf samples are scanned.
    constexpr int kLeaf = 4;
    Block stack[64];
    int top = 0;
    stack[top++] = make_block(0, nl, 0, nw);
    while (top > 0) {
      const Block b = stack[--top];
      if (b.bound <= worst) continue;
      const int ni = b.i1 - b.i0 + 1, nj = b.j1 - b.j0 + 1;
      if (static_cast<long long>(ni) * nj <= kLeaf) {
        for (int i = b.i0; i <= b.i1; ++i)
          for (int j = b.j0; j <= b.j1; ++j) worst = std::max(worst, sample(i, j));
        continue;
      }
      Block lo, hi;
      if (ni >= nj) {
        const int m = b.i0 + (ni - 1) / 2;
        lo = make_block(b.i0, m, b.j0, b.j1);
        hi = make_block(m + 1, b.i1, b.j0, b.j1);
      } else {
        const int m = b.j0 + (nj - 1) / 2;
        lo = make_block(b.i0, b.i1, b.j0, m);
        hi = make_block(b.i0, b.i1, m + 1, b.j1);
      }
      if (lo.bound > hi.bound) std::swap(lo, hi);
      if (lo.bound > worst) stack[top++] = lo;
      if (hi.bound > worst) stack[top++] = hi;
    }
    return worst;
  }

  /// Crossing-number point location along the +x ray through the point's grid row; each crossing is counted
  /// in the one cell holding the crossing point, so segments listed in several cells count once.
  bool inside_full(const Eigen::Vector2d& p) const { return inside_until(p, nx, false); }

  /// As inside_full, but stops the ray at the first segment-free cell of the row, whose precomputed status
  /// (constant over the cell) replaces the rest of the ray.
  bool inside(const Eigen::Vector2d& p) const {
    if (p.y() < origin.y() || p.y() > origin.y() + ny * cell_m || p.x() > origin.x() + nx * cell_m) return false;
    if (p.x() < origin.x()) return false;
    const int j = row(p.y());
    for (int i = col(p.x()); i < nx; ++i) {
      const unsigned char st = status[static_cast<std::size_t>(j) * nx + i];
      if (st != 2) return inside_until(p, i, st == 1);
    }
    return inside_until(p, nx, false);
  }

  /// Crossings of the +x ray from p within columns [col(p), stop), XOR-ed onto `beyond` (the status of the
  /// region after them).
  bool inside_until(const Eigen::Vector2d& p, int stop, bool beyond) const {
    if (p.y() < origin.y() || p.y() > origin.y() + ny * cell_m || p.x() > origin.x() + nx * cell_m) return false;
    const int j = row(p.y());
    bool in = beyond;
    for (int i = col(p.x()); i < stop; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx + i;
      for (int k = cell_start[c]; k < cell_start[c + 1]; ++k) {
        const Segment& s = segs[static_cast<std::size_t>(cell_segs[static_cast<std::size_t>(k)])];
        if ((s.a.y() > p.y()) == (s.b.y() > p.y())) continue;
        const double x = s.a.x() + (p.y() - s.a.y()) * (s.b.x() - s.a.x()) / (s.b.y() - s.a.y());
        if (x > p.x() && col(x) == i) in = !in;
      }
    }
    return in;
  }
};

DrivableArea::DrivableArea(const std::vector<PolygonWithHoles2>& polygons) : impl_(std::make_unique<Impl>()) {
  impl_->polygons = detail::union_polygons(polygons);
  impl_->build();
  if (!impl_->segs.empty()) impl_->build_candidates();
}
DrivableArea::~DrivableArea() = default;
DrivableArea::DrivableArea(DrivableArea&&) noexcept = default;
DrivableArea& DrivableArea::operator=(DrivableArea&&) noexcept = default;

bool DrivableArea::empty() const { return impl_->segs.empty(); }
const std::vector<PolygonWithHoles2>& DrivableArea::polygons() const { return impl_->polygons; }

double DrivableArea::inset_clearance(const OrientedBox& box, double floor) const {
  const Impl& a = *impl_;
  if (a.segs.empty()) return -kInf;
  const detail::BoxFrame frame(box);  // axes evaluated once (same values as axis_x() / axis_y() / corners())
  const Eigen::Vector2d ax = frame.ax, ay = frame.ay;
  const double hl = box.half_length_m, hw = box.half_width_m;
  detail::Aabb q;
  for (const auto& c : frame.corners()) q.add(c);
  // Exact nearest boundary distance: the nearest segment is among the candidates of the cells the box meets.
  double d_min = kInf, d2_min = kInf;
  if (q.lo.x() > a.origin.x() + a.nx * a.cell_m || q.hi.x() < a.origin.x() || q.lo.y() > a.origin.y() + a.ny * a.cell_m ||
      q.hi.y() < a.origin.y()) {
    d_min = a.nearest(q, [&](const Segment& s, double) {
      const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
      return detail::local_segment_rect_distance({ra.dot(ax), ra.dot(ay)}, {rb.dot(ax), rb.dot(ay)}, hl, hw);
    });
  } else {
    const int i0 = a.col(q.lo.x()), i1 = a.col(q.hi.x()), j0 = a.row(q.lo.y()), j1 = a.row(q.hi.y());
    // Visit the cells in increasing order of their lower bound; stop once no cell can improve d_min.
    constexpr int kMaxCells = 64;
    struct CellOrder {
      double lb;
      int c;
    };
    CellOrder order[kMaxCells];  // uninitialised: only the first n entries are written and read
    const int ncell = (i1 - i0 + 1) * (j1 - j0 + 1);
    int n = 0;
    // Neighbouring cells share most of their candidates: each segment is evaluated once per query (a
    // per-thread stamp per segment, so nothing is cleared per query). The minimum does not depend on how
    // often or in which order a segment is visited.
    SeenStamps& seen = seen_stamps(a.segs.size());
    auto visit = [&](std::size_t c) {
      for (int k = a.cand_start[c]; k < a.cand_start[c + 1]; ++k) {
        const int si = a.cand_segs[static_cast<std::size_t>(k)];
        if (!seen.first_visit(static_cast<std::size_t>(si))) continue;
        const Segment& s = a.segs[static_cast<std::size_t>(si)];
        if (q.distance2(s.box) >= d2_min) continue;
        const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
        const Eigen::Vector2d la(ra.dot(ax), ra.dot(ay)), lb(rb.dot(ax), rb.dot(ay));
        if (detail::local_segment_bbox_rect_distance2(la, lb, hl, hw) >= d2_min) continue;
        d2_min = std::min(d2_min, detail::local_segment_rect_distance2(la, lb, hl, hw));
        d_min = std::sqrt(d2_min);
      }
    };
    {
      // Warm start: the segment nearest to the centre of the box centre's cell gives a tight upper bound.
      const Segment& s = a.segs[static_cast<std::size_t>(
          a.cell_near[static_cast<std::size_t>(a.row(box.center.y())) * a.nx + a.col(box.center.x())])];
      const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
      d2_min = detail::local_segment_rect_distance2({ra.dot(ax), ra.dot(ay)}, {rb.dot(ax), rb.dot(ay)}, hl, hw);
      d_min = std::sqrt(d2_min);
    }
    if (ncell <= kMaxCells) {
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const int c = j * a.nx + i;
          order[static_cast<std::size_t>(n++)] = {a.cell_lb[static_cast<std::size_t>(c)], c};
        }
      std::sort(order, order + n, [](const CellOrder& x, const CellOrder& y) { return x.lb < y.lb || (x.lb == y.lb && x.c < y.c); });
      for (int k = 0; k < n && order[static_cast<std::size_t>(k)].lb < d_min; ++k)
        visit(static_cast<std::size_t>(order[static_cast<std::size_t>(k)].c));
    } else {
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          if (a.cell_lb[static_cast<std::size_t>(j) * a.nx + i] < d_min) visit(static_cast<std::size_t>(j) * a.nx + i);
    }
  }
  auto in_box = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d r = p - box.center;
    return std::abs(r.dot(ax)) <= hl && std::abs(r.dot(ay)) <= hw;
  };
  if (d_min > 0.0) {
    // No boundary point touches the box: it is inside iff its centre is and no whole ring lies within it.
    bool inside = a.inside(box.center);
    if (inside)
      for (const auto& r : a.rings)
        if (r.box.overlaps(q) && in_box(r.vertex)) {
          inside = false;
          break;
        }
    if (inside) return d_min;
  }
  // Part of the box may be outside: the largest distance from the area over box samples at <= 0.1 m.
  // Below a negative floor only a larger excursion matters: the search starts from it.
  const double lower = floor < -tolerance::kCoincident_m ? -floor : 0.0;
  const double worst = a.max_sample_excursion(box.center, ax, ay, hl, hw, lower);
  if (lower > 0.0 && worst <= lower) return floor;  // no sample is farther out than -floor: clearance >= floor
  // Excursions below kCoincident_m are rounding noise of the sample positions (a box touching from inside).
  if (worst > tolerance::kCoincident_m) return -worst;
  if (d_min > 0.0) return -tolerance::kCoincident_m;  // e.g. a hole smaller than the sample step inside the box
  // The box touches the boundary and every sample is inside: inside iff no boundary segment enters the
  // box interior (a chord of a convex body meets the interior iff its midpoint does).
  for (const auto& s : a.segs) {
    if (!s.box.overlaps(q)) continue;
    const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
    const Eigen::Vector2d la(ra.dot(ax), ra.dot(ay)), lb(rb.dot(ax), rb.dot(ay));
    // Clip to the closed rectangle, then test the clipped chord's midpoint against the open one.
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector2d d = lb - la;
    bool hit = true;
    const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
    const double qq[4] = {la.x() + hl, hl - la.x(), la.y() + hw, hw - la.y()};
    for (int k = 0; k < 4 && hit; ++k) {
      if (p[k] == 0.0) {
        if (qq[k] < 0.0) hit = false;
      } else {
        const double r = qq[k] / p[k];
        if (p[k] < 0.0) t0 = std::max(t0, r);
        else t1 = std::min(t1, r);
        if (t0 > t1) hit = false;
      }
    }
    if (!hit) continue;
    const Eigen::Vector2d m = la + 0.5 * (t0 + t1) * d;
    if (std::abs(m.x()) < hl && std::abs(m.y()) < hw) return -tolerance::kCoincident_m;
  }
  return 0.0;
}

}  // namespace cf::geometry
