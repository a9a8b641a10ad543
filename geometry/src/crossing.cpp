// Footprint rollout vs a polyline: minimum distance over the dense states and swept first contact.
#include "cf/geometry/crossing.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "cf/geometry/polygon.hpp"
#include "internal.hpp"
#include "sweep.hpp"

namespace cf::geometry {

namespace {
/// side_of's scan: segments offered in index order, zero-length ones ignored, the first strict minimum
/// distance decides the sign.
struct SideScan {
  const Eigen::Vector2d& q;
  double best = std::numeric_limits<double>::infinity();
  double sign = 0.0;
  void offer(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    if (d.squaredNorm() == 0.0) return;
    const double dist = point_segment_distance(q, a, b);
    if (dist < best) {
      best = dist;
      const double c = detail::cross2(d, q - a);
      sign = (c > 0.0) - (c < 0.0);
    }
  }
  double result() const { return sign == 0.0 ? 0.0 : sign * best; }
};

/// Segments per run of IndexedPolyline::chunk_.
constexpr std::size_t kChunk = 8;
/// Chunks per run of IndexedPolyline::super_.
constexpr std::size_t kSuper = 8;
/// Slack (m) on every pruning bound, far above the rounding of the bounds themselves: a pruned segment is
/// farther than the current minimum by more than this, so pruning never changes a minimum.
constexpr double kPruneSlack_m = 1e-6;
/// An interval between dense states is not refined when every leaf hull of its refinement provably stays
/// farther than this from the line (see polyline_contact).
constexpr double kSweepSkip_m = 1e-3;

using Box = IndexedPolyline::Box;

Box box_of(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return Box{std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()), std::max(a.y(), b.y())};
}
void grow(Box& into, const Box& b) {
  into.lox = std::min(into.lox, b.lox);
  into.loy = std::min(into.loy, b.loy);
  into.hix = std::max(into.hix, b.hix);
  into.hiy = std::max(into.hiy, b.hiy);
}
/// Exactly detail::Aabb::overlaps / distance2 against the box (same expressions).
bool overlaps(const detail::Aabb& q, const Box& b) {
  return q.lo.x() <= b.hix && b.lox <= q.hi.x() && q.lo.y() <= b.hiy && b.loy <= q.hi.y();
}
double distance2(const detail::Aabb& q, const Box& b) {
  const double dx = std::max(0.0, std::max(b.lox - q.hi.x(), q.lo.x() - b.hix));
  const double dy = std::max(0.0, std::max(b.loy - q.hi.y(), q.lo.y() - b.hiy));
  return dx * dx + dy * dy;
}
double distance2(const Eigen::Vector2d& p, const Box& b) {
  const double dx = std::max(0.0, std::max(b.lox - p.x(), p.x() - b.hix));
  const double dy = std::max(0.0, std::max(b.loy - p.y(), p.y() - b.hiy));
  return dx * dx + dy * dy;
}
double squared_limit(double d) {
  const double l = d + kPruneSlack_m;
  return l * l;
}

}  // namespace

double side_of(const Polyline2& line, const Eigen::Vector2d& q) {
  SideScan scan{q};
  for (std::size_t i = 0; i + 1 < line.size(); ++i) scan.offer(line[i], line[i + 1]);
  return scan.result();
}

IndexedPolyline::IndexedPolyline(Polyline2 line) : line_(std::move(line)) {
  const std::size_t n = line_.size();
  if (n == 0) return;
  const std::size_t nseg = n == 1 ? 1 : n - 1;
  seg_.reserve(nseg);
  for (std::size_t i = 0; i < nseg; ++i) seg_.push_back(box_of(line_[i], n == 1 ? line_[0] : line_[i + 1]));
  all_ = seg_.front();
  for (std::size_t c = 0; c < nseg; c += kChunk) {
    Box b = seg_[c];
    for (std::size_t i = c + 1; i < std::min(nseg, c + kChunk); ++i) grow(b, seg_[i]);
    chunk_.push_back(b);
    grow(all_, b);
  }
  for (std::size_t c = 0; c < chunk_.size(); c += kSuper) {
    Box b = chunk_[c];
    for (std::size_t i = c + 1; i < std::min(chunk_.size(), c + kSuper); ++i) grow(b, chunk_[i]);
    super_.push_back(b);
  }
}

template <typename SkipBox, typename Visit>
void IndexedPolyline::for_chunks(SkipBox&& skip, Visit&& visit) const {
  for (std::size_t s = 0; s < super_.size(); ++s) {
    if (skip(super_[s])) continue;
    for (std::size_t c = s * kSuper; c < std::min(chunk_.size(), (s + 1) * kSuper); ++c)
      if (!skip(chunk_[c]) && !visit(c)) return;
  }
}

double IndexedPolyline::side_of(const Eigen::Vector2d& q) const {
  if (line_.size() < 2) return 0.0;
  const std::size_t nseg = seg_.size();
  // Upper bound: the nearest non-degenerate segment of the chunk whose box is nearest.
  std::size_t c_near = 0;
  double c_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < chunk_.size(); ++c) {
    const double d2 = distance2(q, chunk_[c]);
    if (d2 < c_d2) c_d2 = d2, c_near = c;
  }
  SideScan bound{q};
  for (std::size_t i = c_near * kChunk; i < std::min(nseg, (c_near + 1) * kChunk); ++i) bound.offer(line_[i], line_[i + 1]);
  const double lim2 = squared_limit(bound.best);
  // Then exactly side_of's scan (index order, first strict minimum) over the segments that can reach it.
  SideScan scan{q};
  for_chunks([&](const Box& b) { return distance2(q, b) > lim2; },
             [&](std::size_t c) {
               for (std::size_t i = c * kChunk; i < std::min(nseg, (c + 1) * kChunk); ++i)
                 if (distance2(q, seg_[i]) <= lim2) scan.offer(line_[i], line_[i + 1]);
               return true;
             });
  return scan.result();
}

PolylineContact polyline_contact(const Rollout& ego, const Polyline2& line) {
  return polyline_contact(ego, IndexedPolyline(line));
}

PolylineContact polyline_contact(const Rollout& ego, const IndexedPolyline& line, double within_m) {
  PolylineContact res;
  const auto& es = ego.states;
  const Polyline2& pts = line.line_;
  if (es.empty() || pts.empty()) return res;
  const std::size_t nseg = line.seg_.size();
  auto seg_a = [&](std::size_t i) -> const Eigen::Vector2d& { return pts[i]; };
  auto seg_b = [&](std::size_t i) -> const Eigen::Vector2d& { return pts.size() == 1 ? pts[0] : pts[i + 1]; };

  // Exact distance of one dense footprint from the line: the minimum over segments of the box-frame
  // segment-rectangle distance, exactly as distance(box, line) computes it. `warm` (the previous state's
  // nearest segment) gives the first bound; segments and runs whose boxes are farther are skipped.
  std::size_t warm = 0;
  auto state_distance = [&](const OrientedBox& box) {
    const detail::BoxFrame fr(box);
    detail::Aabb bb;
    for (const auto& c : fr.corners()) bb.add(c);
    auto local = [&](std::size_t i, Eigen::Vector2d& la, Eigen::Vector2d& lb) {
      const Eigen::Vector2d ra = seg_a(i) - fr.center, rb = seg_b(i) - fr.center;
      la = Eigen::Vector2d(ra.dot(fr.ax), ra.dot(fr.ay));
      lb = Eigen::Vector2d(rb.dot(fr.ax), rb.dot(fr.ay));
    };
    Eigen::Vector2d la, lb;
    local(warm, la, lb);
    double best2 = detail::local_segment_rect_distance2(la, lb, fr.hl, fr.hw);
    std::size_t best_i = warm;
    double lim2 = squared_limit(std::sqrt(best2));
    // Chunks in index order, skipping those whose box is beyond lim2 (lim2 only shrinks, so a run skipped by
    // its enclosing box holds only chunks that would each have been skipped: the same segments are visited).
    if (best2 > 0.0) {
      line.for_chunks([&](const Box& b) { return distance2(bb, b) > lim2; },
                      [&](std::size_t c) {
                        for (std::size_t i = c * kChunk; i < std::min(nseg, (c + 1) * kChunk); ++i) {
                          if (i == warm || distance2(bb, line.seg_[i]) > lim2) continue;
                          local(i, la, lb);
                          if (detail::local_segment_bbox_rect_distance2(la, lb, fr.hl, fr.hw) > lim2) continue;
                          const double d2 = detail::local_segment_rect_distance2(la, lb, fr.hl, fr.hw);
                          if (d2 < best2) {
                            best2 = d2, best_i = i;
                            if (best2 == 0.0) break;
                            lim2 = squared_limit(std::sqrt(best2));
                          }
                        }
                        return best2 > 0.0;
                      });
    }
    warm = best_i;
    return std::sqrt(best2);
  };

  // One pass over the dense states: each state's distance (the minimum, the first state within `within_m`),
  // then the swept test of the interval ending at it, until the first contact.
  //
  // The swept test refines an interval down to kRefine_us leaves and reports the first leaf whose swept hull
  // may meet a segment. It is skipped when no leaf hull can:
  //  - every point of the box moves by at most D = |dc| + r |dyaw| + |dhl| + |dhw| over the interval (r the
  //    larger half-diagonal), linearly in time, so every intermediate box is at least (d0 + d1 - D) / 2 from
  //    the line;
  //  - a leaf's hull (of its two end boxes) lies within lambda * D of its first box (lambda = leaf /
  //    interval), and its inflation radius is at most the interval's sagitta r (1 - cos(dyaw / 2));
  //  - so the bound below is a lower bound of every leaf hull's distance from every segment, beyond its
  //    inflation (the sagitta taken as r dyaw^2 / 8 >= r (1 - cos(dyaw / 2)), no cosine per state: a bound
  //    at most smaller, so an interval is skipped only where it was before, and refining one that the exact
  //    sagitta would have skipped finds no contact either, by the argument here). may_intersect rejects a
  //    leaf when one of its axes (hull edge normals, segment normals, centroid axis) shows a gap above the
  //    inflation; the hull of two rectangles has interior angles of at least 90 degrees, so some edge or
  //    segment normal shows at least 1/sqrt(2) of the Euclidean gap, and a gap above kSweepSkip_m (1 mm, about
  //    10^4 times the sagitta of a 1 ms leaf at any realistic yaw rate) is always rejected. Skipping therefore
  //    changes nothing.
  std::vector<std::size_t> near;  // segments whose box meets the interval's box (the only ones tested)
  double prev_d = 0.0;
  double prev_hd = detail::half_diagonal(es.front().box);  // half_diagonal(es[k - 1].box)
  for (std::size_t k = 0; k < es.size(); ++k) {
    const double hd = k == 0 ? prev_hd : detail::half_diagonal(es[k].box);
    const double d = state_distance(es[k].box);
    res.min_distance_m = std::min(res.min_distance_m, d);
    if (!res.first_within_us && d <= within_m) res.first_within_us = es[k].t_us;
    if (k == 0) {
      if (d == 0.0) res.first_contact_us = es[0].t_us;
    } else if (!res.first_contact_us) {
      const OrientedBox &e0 = es[k - 1].box, &e1 = es[k].box;
      const double r = std::max(prev_hd, hd);
      const double dyaw = std::abs(wrap_angle(e1.yaw_rad - e0.yaw_rad));
      const double move = (e1.center - e0.center).norm() + r * dyaw + std::abs(e1.half_length_m - e0.half_length_m) +
                          std::abs(e1.half_width_m - e0.half_width_m);
      const double span = static_cast<double>(es[k].t_us - es[k - 1].t_us);
      const double leaf = span > 0.0 ? std::min(1.0, static_cast<double>(tolerance::kRefine_us) / span) : 1.0;
      const double bound = 0.5 * (prev_d + d - move) - leaf * move - 0.125 * r * dyaw * dyaw;
      if (!(bound > kSweepSkip_m)) {
        detail::Aabb ia;
        ia.add_disk(e0.center, prev_hd);
        ia.add_disk(e1.center, hd);
        if (overlaps(ia, line.all_)) {
          near.clear();
          line.for_chunks([&](const Box& b) { return !overlaps(ia, b); },
                          [&](std::size_t c) {
                            for (std::size_t i = c * kChunk; i < std::min(nseg, (c + 1) * kChunk); ++i)
                              if (overlaps(ia, line.seg_[i])) near.push_back(i);
                            return true;
                          });
          if (!near.empty()) {  // else may_hit would be false on the whole interval: no contact in it
            auto may_hit = [&](double f0, double f1) {
              const auto h = detail::swept_hull(detail::lerp_box(e0, e1, f0), detail::lerp_box(e0, e1, f1));
              for (const std::size_t i : near)
                if (detail::may_intersect(h, seg_a(i), seg_b(i))) return true;
              return false;
            };
            res.first_contact_us = detail::refine_contact(es[k - 1].t_us, es[k].t_us, may_hit);
          }
        }
      }
    }
    prev_d = d;
    prev_hd = hd;
  }
  res.start_left = line.side_of(es.front().box.center) > 0.0;
  res.centre_crossed = (line.side_of(es.back().box.center) > 0.0) != res.start_left;
  return res;
}

}  // namespace cf::geometry
