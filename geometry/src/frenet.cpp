// Frenet frame along a polyline: global nearest projection, end segments extended.
#include "cf/geometry/frenet.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <string>

#include "cf/geometry/error.hpp"
#include "cf/geometry/tolerance.hpp"
#include "internal.hpp"

namespace cf::geometry {

namespace {
/// Segments per run box, and the shortest line that gets run boxes (a plain scan is as fast below it).
constexpr std::size_t kRun = 8;
/// Runs per group box (FrenetFrame::groups_).
constexpr std::size_t kGroup = 8;
constexpr std::size_t kMinIndexed = 24;
/// A run box this much farther than the best distance cannot hold a segment at or below it: far above the
/// rounding of a point-segment distance, so the pruned search returns the plain scan's segment.
constexpr double kRunSlack_m = 1e-6;

/// Squared distance from q to the box [lo, hi] (compared with a squared bound: no square root).
double box_distance2(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const Eigen::Vector2d& q) {
  const double dx = std::max({0.0, lo.x() - q.x(), q.x() - hi.x()});
  const double dy = std::max({0.0, lo.y() - q.y(), q.y() - hi.y()});
  return dx * dx + dy * dy;
}
}  // namespace

FrenetFrame::FrenetFrame(Polyline2 line) : line_(std::move(line)) {
  if (line_.size() < 2)
    throw GeometryError("FrenetFrame: need >= 2 vertices, got " + std::to_string(line_.size()));
  s_.reserve(line_.size());
  s_.push_back(0.0);
  for (std::size_t i = 1; i < line_.size(); ++i) {
    if (!line_[i].allFinite()) throw GeometryError("FrenetFrame: non-finite vertex " + std::to_string(i));
    const double len = (line_[i] - line_[i - 1]).norm();
    if (len <= tolerance::kCoincident_m)
      throw GeometryError("FrenetFrame: vertices " + std::to_string(i - 1) + " and " + std::to_string(i) +
                          " coincide at " + detail::fmt_point(line_[i]));
    s_.push_back(s_.back() + len);
  }
  seg_d_.reserve(line_.size() - 1);
  seg_d2_.reserve(line_.size() - 1);
  for (std::size_t i = 0; i + 1 < line_.size(); ++i) {
    const Eigen::Vector2d d = line_[i + 1] - line_[i];
    seg_d_.push_back(d);
    seg_d2_.push_back(d.squaredNorm());
  }
  // heading_at(s) is atan2 of the segment holding s: the same value for every s when all segments agree.
  constant_heading_ = true;
  const double h0 = std::atan2(seg_d_[0].y(), seg_d_[0].x());
  for (const auto& d : seg_d_) {
    const double h = std::atan2(d.y(), d.x());
    if (!(std::bit_cast<std::uint64_t>(h) == std::bit_cast<std::uint64_t>(h0))) constant_heading_ = false;
  }
  // The end segments are rays (never in a run); the interior ones in runs of kRun.
  const std::size_t n = seg_d_.size();
  if (n >= kMinIndexed) {
    for (std::size_t b = 1; b + 1 < n; b += kRun) {
      Run r;
      r.begin = b;
      r.end = std::min(b + kRun, n - 1);
      r.lo = r.hi = line_[b];
      for (std::size_t i = b + 1; i <= r.end; ++i) {
        r.lo = r.lo.cwiseMin(line_[i]);
        r.hi = r.hi.cwiseMax(line_[i]);
      }
      runs_.push_back(r);
    }
    for (std::size_t b = 0; b < runs_.size(); b += kGroup) {
      Run g;
      g.begin = b;
      g.end = std::min(b + kGroup, runs_.size());
      g.lo = runs_[b].lo;
      g.hi = runs_[b].hi;
      for (std::size_t r = b + 1; r < g.end; ++r) {
        g.lo = g.lo.cwiseMin(runs_[r].lo);
        g.hi = g.hi.cwiseMax(runs_[r].hi);
      }
      groups_.push_back(g);
    }
  }
}

std::size_t FrenetFrame::segment_at(double s_m) const {
  // Segment i covers [s_[i], s_[i+1]); beyond the ends the end segments are used.
  const auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  const auto i = static_cast<std::ptrdiff_t>(it - s_.begin()) - 1;
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(line_.size()) - 2));
}

namespace {
/// FrenetFrame::segment_distance2 on its tables, inlined into the scans (the hot loops of every projection).
[[gnu::always_inline]] inline double segment_distance2_of(const Polyline2& line, const std::vector<Eigen::Vector2d>& seg_d,
                                                          const std::vector<double>& seg_d2, std::size_t i,
                                                          const Eigen::Vector2d& q, double& t) {
  const std::size_t n = seg_d.size();
  const Eigen::Vector2d& d = seg_d[i];
  t = (q - line[i]).dot(d) / seg_d2[i];
  // The end segments extend beyond the polyline's ends.
  const double lo = (i == 0) ? -std::numeric_limits<double>::infinity() : 0.0;
  const double hi = (i + 1 == n) ? std::numeric_limits<double>::infinity() : 1.0;
  t = std::clamp(t, lo, hi);
  const Eigen::Vector2d r = line[i] + t * d - q;
  return r.squaredNorm();
}
}  // namespace

double FrenetFrame::segment_distance2(std::size_t i, const Eigen::Vector2d& q, double& t) const {
  return segment_distance2_of(line_, seg_d_, seg_d2_, i, q, t);
}

namespace {
/// FrenetFrame::scan on its tables, inlined into project().
[[gnu::always_inline]] inline void scan_of(const Polyline2& line, const std::vector<Eigen::Vector2d>& seg_d,
                                           const std::vector<double>& seg_d2, std::size_t i0, std::size_t i1,
                                           const Eigen::Vector2d& q, double& best, std::size_t& bi, double& bt) {
  // A squared distance above best^2 (1 + 1e-10) has a (correctly rounded) root above best: skipping its
  // square root cannot change the result.
  double skip2 = best * best * (1.0 + 1e-10);
  for (std::size_t i = i0; i < i1; ++i) {
    double t = 0.0;
    const double d2 = segment_distance2_of(line, seg_d, seg_d2, i, q, t);
    if (d2 > skip2) continue;
    const double dist = std::sqrt(d2);
    if (dist < best || (dist == best && i < bi)) {
      best = dist;
      skip2 = best * best * (1.0 + 1e-10);
      bi = i;
      bt = t;
    }
  }
}
}  // namespace

void FrenetFrame::scan(std::size_t i0, std::size_t i1, const Eigen::Vector2d& q, double& best, std::size_t& bi,
                       double& bt) const {
  scan_of(line_, seg_d_, seg_d2_, i0, i1, q, best, bi, bt);
}

FrenetPoint FrenetFrame::project(const Eigen::Vector2d& q) const {
  std::size_t segment = kNoSegment;
  return project(q, segment);
}

FrenetPoint FrenetFrame::project(const Eigen::Vector2d& q, std::size_t& segment) const {
  const std::size_t n = seg_d_.size();
  double best = std::numeric_limits<double>::infinity(), bt = 0.0;
  std::size_t bi = 0;
  if (runs_.empty()) {
    scan_of(line_, seg_d_, seg_d2_, 0, n, q, best, bi, bt);
  } else {
    // The end rays and one run first for a good bound (the run holding the hinted segment, else the run with
    // the nearest box), then every other run whose box is not beyond the bound. Scanned segments keep the
    // (distance, index) minimum, so the order does not matter.
    scan_of(line_, seg_d_, seg_d2_, 0, 1, q, best, bi, bt);
    scan_of(line_, seg_d_, seg_d2_, n - 1, n, q, best, bi, bt);
    std::size_t first = 0;
    if (segment >= 1 && segment + 1 < n) {
      first = std::min((segment - 1) / kRun, runs_.size() - 1);
    } else {
      double first_d2 = std::numeric_limits<double>::infinity();
      for (std::size_t r = 0; r < runs_.size(); ++r) {
        const double d2 = box_distance2(runs_[r].lo, runs_[r].hi, q);
        if (d2 < first_d2) first_d2 = d2, first = r;
      }
    }
    const auto beyond = [&](const Run& r) {
      const double lim = best + kRunSlack_m;
      return box_distance2(r.lo, r.hi, q) > lim * lim;
    };
    if (!beyond(runs_[first])) scan_of(line_, seg_d_, seg_d2_, runs_[first].begin, runs_[first].end, q, best, bi, bt);
    // The bound only shrinks, so a group beyond it holds only runs that would each be skipped.
    for (const Run& g : groups_) {
      if (beyond(g)) continue;
      for (std::size_t r = g.begin; r < g.end; ++r)
        if (r != first && !beyond(runs_[r])) scan_of(line_, seg_d_, seg_d2_, runs_[r].begin, runs_[r].end, q, best, bi, bt);
    }
  }
  segment = bi;
  const Eigen::Vector2d d = line_[bi + 1] - line_[bi];
  const double len = s_[bi + 1] - s_[bi];
  const double c = detail::cross2(d / len, q - line_[bi]);
  FrenetPoint fp;
  fp.s_m = s_[bi] + bt * len;
  fp.d_m = (c >= 0.0 ? 1.0 : -1.0) * best;
  return fp;
}

bool FrenetFrame::farther_than(const Eigen::Vector2d& q, double r_m) const {
  // |d_m| is the nearest segment's distance: it exceeds r iff every segment's does. A run whose box is beyond
  // r by more than rounding holds none at or below r.
  const std::size_t n = seg_d_.size();
  auto within = [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      double t = 0.0;
      if (std::sqrt(segment_distance2_of(line_, seg_d_, seg_d2_, i, q, t)) <= r_m) return true;
    }
    return false;
  };
  if (runs_.empty()) return !within(0, n);
  if (within(0, 1) || within(n - 1, n)) return false;
  const double lim = r_m + kRunSlack_m;
  for (const Run& g : groups_) {
    if (box_distance2(g.lo, g.hi, q) > lim * lim) continue;  // so is every run of the group
    for (std::size_t k = g.begin; k < g.end; ++k) {
      const Run& r = runs_[k];
      if (!(box_distance2(r.lo, r.hi, q) > lim * lim) && within(r.begin, r.end)) return false;
    }
  }
  return true;
}

double FrenetFrame::descend_distance(const Eigen::Vector2d& q, std::size_t& segment) const {
  const std::size_t n = seg_d_.size();
  std::size_t i = segment < n ? segment : 0;
  double t = 0.0;
  double d2 = segment_distance2_of(line_, seg_d_, seg_d2_, i, q, t);
  // Forward first (a moving box's corners usually move on along the line); after a forward step the segment
  // behind is farther, so the backward walk would stop at once.
  bool moved = false;
  for (std::size_t j = i + 1; j < n; ++j) {
    const double e2 = segment_distance2_of(line_, seg_d_, seg_d2_, j, q, t);
    if (!(e2 < d2)) break;
    i = j, d2 = e2, moved = true;
  }
  for (std::size_t j = i; !moved && j-- > 0;) {
    const double e2 = segment_distance2_of(line_, seg_d_, seg_d2_, j, q, t);
    if (!(e2 < d2)) break;
    i = j, d2 = e2;
  }
  segment = i;
  return std::sqrt(d2);
}

Eigen::Vector2d FrenetFrame::point_at(double s_m, double d_m) const {
  const std::size_t i = segment_at(s_m);
  const Eigen::Vector2d dir = (line_[i + 1] - line_[i]) / (s_[i + 1] - s_[i]);
  return line_[i] + (s_m - s_[i]) * dir + d_m * Eigen::Vector2d(-dir.y(), dir.x());
}

double FrenetFrame::heading_at(double s_m) const {
  const std::size_t i = segment_at(s_m);
  const Eigen::Vector2d d = line_[i + 1] - line_[i];
  return std::atan2(d.y(), d.x());
}

double FrenetFrame::curvature_at(double s_m) const {
  // Turning angle at each interior vertex over the mean length of its two segments, interpolated linearly
  // along the segment holding s; the end vertices copy their neighbour (0 for a single segment).
  const std::size_t nv = line_.size();
  if (nv < 3) return 0.0;
  auto heading = [&](std::size_t i) {
    const Eigen::Vector2d d = line_[i + 1] - line_[i];
    return std::atan2(d.y(), d.x());
  };
  auto vertex_k = [&](std::size_t v) {
    v = std::clamp<std::size_t>(v, 1, nv - 2);
    const double turn = wrap_angle(heading(v) - heading(v - 1));
    return turn / (0.5 * (s_[v + 1] - s_[v - 1]));
  };
  const std::size_t i = segment_at(s_m);
  const double f = std::clamp((s_m - s_[i]) / (s_[i + 1] - s_[i]), 0.0, 1.0);
  return (1.0 - f) * vertex_k(i) + f * vertex_k(i + 1);
}

Polyline2 dedupe_polyline(const Polyline2& line) {
  Polyline2 out;
  for (const auto& p : line)
    if (out.empty() || (p - out.back()).norm() > 1e-6) out.push_back(p);
  return out;
}

}  // namespace cf::geometry
