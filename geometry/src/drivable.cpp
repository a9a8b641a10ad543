// Drivable area: CGAL union once per scene (cgal_polygon.cpp), then per-pose queries on two indexes of the
// boundary segments, both built in O(n log n): an AABB tree (segment_tree.hpp) for the nearest boundary segment
// (point and box distance), a uniform grid for crossing-number point location.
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
#include "segment_tree.hpp"

namespace cf::geometry {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Sample spacing (m) of the box points whose distance from the area defines a negative clearance.
constexpr double kSampleStep_m = 0.1;
/// Slack (m) of every pruning bound of the nearest-segment searches, far above rounding: this much, plus 64 ulps
/// of the largest coordinate involved (`Impl::slack_m`, `slack_at`), so the argument holds at map coordinates in
/// the millions of metres as well.
constexpr double kCandSlack_m = 1e-9;
double slack_at(double magnitude_m) {
  return kCandSlack_m + 64.0 * std::numeric_limits<double>::epsilon() * std::abs(magnitude_m);
}

}  // namespace

using Segment = detail::TreeSegment;

struct DrivableArea::Impl {
  std::vector<PolygonWithHoles2> polygons;
  // The boundary segments in an AABB tree: the nearest-segment queries (point and box distance).
  detail::SegmentTree tree;
  struct Ring {
    Eigen::Vector2d vertex;  // any vertex, to test whether a whole ring lies inside a box
    detail::Aabb box;
  };
  std::vector<Ring> rings;
  // Uniform grid over the boundary's bounding box for point location: cell (i, j) lists the segments that
  // pass through it (a conservative rasterisation, a few cells per segment), at most kCellsPerSegment cells
  // per segment in all.
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double cell_m = 1.0;
  double slack_m = kCandSlack_m;  // slack_at(the largest boundary coordinate)
  int nx = 0, ny = 0;
  std::vector<int> cell_start;  // CSR offsets, size nx*ny+1
  std::vector<int> cell_segs;
  // Per cell: 0 outside, 1 inside (no segment meets the cell), 2 mixed.
  std::vector<unsigned char> status;

  const std::vector<Segment>& segs() const { return tree.segments(); }

  /// DrivableArea::inset_clearance, with the boundary search over `near`'s leaves where it serves the query.
  double inset_clearance(const OrientedBox& box, double floor, const NearBoundary* near) const;

  // Clamped as doubles, then converted: a query far off the map (x = 1e20) is the border cell, and the
  // conversion of an out-of-range double to int (undefined behaviour) never happens.
  static int cell_of(double offset, double cell, int n) {
    return static_cast<int>(std::clamp(std::floor(offset / cell), 0.0, static_cast<double>(n - 1)));
  }
  int col(double x) const { return cell_of(x - origin.x(), cell_m, nx); }
  int row(double y) const { return cell_of(y - origin.y(), cell_m, ny); }

  void build() {
    std::vector<Segment> all_segs;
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
          all_segs.push_back(s);
        }
        rings.push_back(ring);
      };
      add_ring(pw.outer);
      for (const auto& h : pw.holes) add_ring(h);
    }
    if (all_segs.empty()) return;
    tree = detail::SegmentTree(std::move(all_segs));
    build_grid();
    build_status();
  }

  /// Cells of about two mean segment lengths, but never more than kCellsPerSegment cells per segment
  /// (a finely sampled boundary gets cells larger than its segments).
  void build_grid() {
    constexpr double kCellsPerSegment = 4.0;
    const auto& sg = segs();
    detail::Aabb all;
    double total_len = 0.0;
    for (const auto& s : sg) {
      all.add(s.box);
      total_len += (s.b - s.a).norm();
    }
    const double n = static_cast<double>(sg.size());
    const Eigen::Vector2d ext = all.hi - all.lo;
    cell_m = std::max({2.0 * total_len / n, 1e-3, std::sqrt(std::max(ext.x(), 1e-3) * std::max(ext.y(), 1e-3) / (kCellsPerSegment * n))});
    origin = all.lo;
    slack_m = slack_at(std::max({std::abs(all.lo.x()), std::abs(all.lo.y()), std::abs(all.hi.x()), std::abs(all.hi.y())}));
    nx = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_m)) + 1);
    ny = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_m)) + 1);
    // Per row the segment passes through, the cells of its x-range within the row's y-range, both widened by
    // `pad` (far above the rounding of the crossing abscissa inside_until computes, far below a cell).
    const double pad = slack_m + 1e-6 * cell_m;
    Buckets cells = build_buckets(sg.size(), static_cast<std::size_t>(nx) * ny, [&](std::size_t k, auto&& add) {
      const Segment& s = sg[k];
      const double dy = s.b.y() - s.a.y();
      for (int j = row(s.box.lo.y() - pad); j <= row(s.box.hi.y() + pad); ++j) {
        double x0 = s.box.lo.x(), x1 = s.box.hi.x();
        if (dy != 0.0) {
          const double y0 = std::max(s.box.lo.y(), origin.y() + j * cell_m - pad);
          const double y1 = std::min(s.box.hi.y(), origin.y() + (j + 1) * cell_m + pad);
          auto x_at = [&](double y) { return s.a.x() + (y - s.a.y()) * (s.b.x() - s.a.x()) / dy; };
          const double xa = x_at(y0), xb = x_at(y1);
          x0 = std::max(s.box.lo.x(), std::min(xa, xb));
          x1 = std::min(s.box.hi.x(), std::max(xa, xb));
        }
        for (int i = col(x0 - pad); i <= col(x1 + pad); ++i) add(static_cast<std::size_t>(j) * nx + i);
      }
    });
    cell_start = std::move(cells.start);
    cell_segs = std::move(cells.items);
  }

  /// Status of the segment-free cells: the crossing parity of the +x ray from the cell centre, one sweep per
  /// row from the right (each crossing of the row's centre line counted in the cell holding it, as
  /// inside_until counts it), O(cells + listed segments).
  void build_status() {
    status.assign(static_cast<std::size_t>(nx) * ny, 2);
    const auto& sg = segs();
    for (int j = 0; j < ny; ++j) {
      const double y = 0.5 * ((origin.y() + j * cell_m) + (origin.y() + (j + 1) * cell_m));
      bool parity = false;
      for (int i = nx - 1; i >= 0; --i) {
        const std::size_t c = static_cast<std::size_t>(j) * nx + i;
        if (cell_start[c] == cell_start[c + 1]) {
          status[c] = parity ? 1 : 0;
          continue;
        }
        for (int k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          const Segment& s = sg[static_cast<std::size_t>(cell_segs[static_cast<std::size_t>(k)])];
          if ((s.a.y() > y) == (s.b.y() > y)) continue;
          const double x = s.a.x() + (y - s.a.y()) * (s.b.x() - s.a.x()) / (s.b.y() - s.a.y());
          if (col(x) == i) parity = !parity;
        }
      }
    }
  }

  /// Distance d from p to the nearest boundary segment (the minimum of point_segment_distance over all of them).
  /// With `below_m` (> 0): d when d < below_m (the same double), else some value >= below_m. With `stop_m`
  /// (>= 0): d when d > stop_m, else some value in [d, stop_m] (the search stops at the first segment within
  /// stop_m).
  double point_boundary_distance(const Eigen::Vector2d& p, double below_m = kInf, double stop_m = -1.0) const {
    double best = kInf;
    tree.minimum([&](const detail::Aabb& b) { return b.distance2_to(p); },
                 [&](const Segment& s) {
                   best = std::min(best, point_segment_distance(p, s.a, s.b));
                   return best <= stop_m ? 0.0 : best;  // 0 ends the search
                 },
                 std::max(slack_m, slack_at(std::max(std::abs(p.x()), std::abs(p.y())))), below_m);
    return best;
  }

  /// The largest excursion(p) (the distance of p from the area, 0 inside) over the (nl+1) x (nw+1) samples p = c + u_i ax + v_j ay of a box with half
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
    // A sample's excursion, exact when it is above `above` (the maximum so far), else some value <= above: the
    // maximum is the same double.
    auto sample = [&](int i, int j, double above) {
      const Eigen::Vector2d p = c + u_at(i) * ax + v_at(j) * ay;
      return inside(p) ? 0.0 : point_boundary_distance(p, kInf, above);
    };
    // The corners first: a box poking out of the area usually has its farthest sample there.
    double worst = lower;
    for (const auto& [i, j] : {std::pair{0, 0}, std::pair{nl, 0}, std::pair{0, nw}, std::pair{nl, nw}})
      worst = std::max(worst, sample(i, j, worst));
    const double slack = std::max(slack_m, slack_at(std::max(std::abs(c.x()), std::abs(c.y())) + hl + hw));
    struct Block {
      int i0, i1, j0, j1;
      double bound;
    };
    // A block's bound is sd(q) + r + slack (q its centre, r its radius). A block whose bound is <= worst is
    // dropped unexplored, and then only that fact matters, not the bound's value: for a centre inside the area
    // (bound = (-d + r) + slack, non-increasing in the distance d also in floating point) the boundary is
    // searched only for a distance below the one that drops the block (a nearer segment gives the exact
    // distance; none proves the drop). Every block that is kept gets the exact bound, so the blocks explored,
    // their order and the result are those of the exact bounds.
    auto make_block = [&](int i0, int i1, int j0, int j1) {
      const double uc = 0.5 * (u_at(i0) + u_at(i1)), vc = 0.5 * (v_at(j0) + v_at(j1));
      const double hu = 0.5 * (u_at(i1) - u_at(i0)), hv = 0.5 * (v_at(j1) - v_at(j0));
      const Eigen::Vector2d q = c + uc * ax + vc * ay;
      const double r = std::sqrt(hu * hu + hv * hv);
      if (!inside(q)) {
        // bound = (d + r) + slack, non-decreasing in d: the search may stop at a distance that drops the block.
        const double stop = worst - r - 2.0 * slack;
        const double d = point_boundary_distance(q, kInf, stop);
        if (d > stop) return Block{i0, i1, j0, j1, d + r + slack};  // the search ran to the end: exact
        const double at_most = d + r + slack;                      // d >= the distance: at least the bound
        if (at_most <= worst) return Block{i0, i1, j0, j1, at_most};
        return Block{i0, i1, j0, j1, point_boundary_distance(q) + r + slack};
      }
      const double drop_at = r + 2.0 * slack - worst;  // a distance at least this drops the block (with margin)
      if (drop_at > 0.0) {
        const double d = point_boundary_distance(q, drop_at);
        if (d < drop_at) return Block{i0, i1, j0, j1, -d + r + slack};  // exact
      }
      const double at_most = -std::max(drop_at, 0.0) + r + slack;  // the bound for any distance >= max(drop_at, 0)
      if (at_most <= worst) return Block{i0, i1, j0, j1, at_most};
      return Block{i0, i1, j0, j1, -point_boundary_distance(q) + r + slack};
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
          for (int j = b.j0; j <= b.j1; ++j) worst = std::max(worst, sample(i, j, worst));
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
  /// in the one cell holding the crossing point, so segments listed in several cells count once. The ray
  /// stops at the first segment-free cell of the row, whose precomputed status (constant over the cell)
  /// replaces the rest of the ray.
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
        const Segment& s = segs()[static_cast<std::size_t>(cell_segs[static_cast<std::size_t>(k)])];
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
}
DrivableArea::~DrivableArea() = default;
DrivableArea::DrivableArea(DrivableArea&&) noexcept = default;
DrivableArea& DrivableArea::operator=(DrivableArea&&) noexcept = default;

bool DrivableArea::empty() const { return impl_->tree.empty(); }
const std::vector<PolygonWithHoles2>& DrivableArea::polygons() const { return impl_->polygons; }

DrivableArea::NearBoundary DrivableArea::near_boundary(double lo_x, double lo_y, double hi_x, double hi_y,
                                                       double reach_m) const {
  const Impl& a = *impl_;
  NearBoundary near;
  if (a.tree.empty() || !(reach_m > 0.0) || !std::isfinite(reach_m) || !(lo_x <= hi_x) || !(lo_y <= hi_y)) return near;
  near.lo_x = lo_x, near.lo_y = lo_y, near.hi_x = hi_x, near.hi_y = hi_y;
  near.reach_m = reach_m;
  // At least the slack of any box inside the region (inset_clearance checks it): |centre| + hl + hw is at most
  // the largest region coordinate plus the region's width and height.
  const double extent = std::max({std::abs(lo_x), std::abs(lo_y), std::abs(hi_x), std::abs(hi_y)}) + (hi_x - lo_x) + (hi_y - lo_y);
  near.slack_m = std::max(a.slack_m, slack_at(extent));
  detail::Aabb region;
  region.add(Eigen::Vector2d(lo_x, lo_y));
  region.add(Eigen::Vector2d(hi_x, hi_y));
  const double lim = reach_m + near.slack_m;
  a.tree.leaves_within([&](const detail::Aabb& b) { return region.distance2(b); }, lim * lim, near.leaves);
  return near;
}

double DrivableArea::inset_clearance(const OrientedBox& box, double floor) const {
  return impl_->inset_clearance(box, floor, nullptr);
}

double DrivableArea::inset_clearance(const OrientedBox& box, double floor, const NearBoundary& near) const {
  return impl_->inset_clearance(box, floor, &near);
}

double DrivableArea::Impl::inset_clearance(const OrientedBox& box, double floor, const NearBoundary* near) const {
  const Impl& a = *this;
  if (a.tree.empty()) return -kInf;
  const detail::BoxFrame frame(box);  // axes evaluated once (same values as axis_x() / axis_y() / corners())
  const Eigen::Vector2d ax = frame.ax, ay = frame.ay;
  const double hl = box.half_length_m, hw = box.half_width_m;
  detail::Aabb q;
  for (const auto& c : frame.corners()) q.add(c);
  // Exact nearest boundary distance: the minimum of the box-frame segment-rectangle distance over every
  // segment the tree cannot rule out (the world AABB distance is a lower bound of it, up to rounding far
  // below the slack).
  // With a positive floor only a distance below it is wanted: segments that cannot come nearer than
  // min(d_min, floor) are skipped, so d_min is exact when it is below the floor and otherwise some value
  // >= floor (> 0, so every test of d_min below takes the same branch as with the exact distance, and a box
  // found inside returns a value >= floor, as the contract allows).
  const double cap = floor > 0.0 ? floor : kInf;
  double d2_min = kInf, d_min = kInf;
  const double slack = std::max(a.slack_m, slack_at(std::max(std::abs(box.center.x()), std::abs(box.center.y())) + hl + hw));
  auto lower2 = [&](const detail::Aabb& b) { return q.distance2(b); };
  auto visit = [&](const Segment& s) {
    const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
    const Eigen::Vector2d la(ra.dot(ax), ra.dot(ay)), lb(rb.dot(ax), rb.dot(ay));
    const double lim = std::min(d_min, cap) + slack;
    if (detail::local_segment_bbox_rect_distance2(la, lb, hl, hw) > lim * lim) return std::min(d_min, cap);
    const double d2 = detail::local_segment_rect_distance2(la, lb, hl, hw);
    if (d2 < d2_min) d2_min = d2, d_min = std::sqrt(d2);
    return std::min(d_min, cap);
  };
  // `near` serves the search when every segment outside its leaves is pruned by the whole index's search too:
  // the box's AABB inside its region (so no AABB distance from the box is below the region's), a floor within
  // its reach and a slack within its slack (so the search's limit, at most floor + slack, stays within the
  // leaves' limit).
  if (near != nullptr && floor > 0.0 && floor <= near->reach_m && slack <= near->slack_m && q.lo.x() >= near->lo_x &&
      q.lo.y() >= near->lo_y && q.hi.x() <= near->hi_x && q.hi.y() <= near->hi_y)
    a.tree.minimum_over(near->leaves, lower2, visit, slack, cap);
  else
    a.tree.minimum(lower2, visit, slack, cap);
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
  const bool enters = a.tree.any_overlapping(q, [&](const Segment& s) {
    const Eigen::Vector2d ra = s.a - box.center, rb = s.b - box.center;
    const Eigen::Vector2d la(ra.dot(ax), ra.dot(ay)), lb(rb.dot(ax), rb.dot(ay));
    // Clip to the closed rectangle, then test the clipped chord's midpoint against the open one.
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector2d d = lb - la;
    const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
    const double qq[4] = {la.x() + hl, hl - la.x(), la.y() + hw, hw - la.y()};
    for (int k = 0; k < 4; ++k) {
      if (p[k] == 0.0) {
        if (qq[k] < 0.0) return false;
      } else {
        const double r = qq[k] / p[k];
        if (p[k] < 0.0) t0 = std::max(t0, r);
        else t1 = std::min(t1, r);
        if (t0 > t1) return false;
      }
    }
    const Eigen::Vector2d m = la + 0.5 * (t0 + t1) * d;
    return std::abs(m.x()) < hl && std::abs(m.y()) < hw;
  });
  if (enters) return -tolerance::kCoincident_m;
  return 0.0;
}

}  // namespace cf::geometry
