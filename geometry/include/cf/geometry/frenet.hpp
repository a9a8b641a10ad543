#pragma once
// Frenet frame along a polyline (lane centreline, route).

#include <vector>

#include "cf/base/pose.hpp"

namespace cf::geometry {

struct FrenetPoint {
  double s_m = 0.0;  ///< arc length of the projection from the polyline start (may be < 0 or > length when
                     ///< the point projects beyond an end: the end segments are extended)
  double d_m = 0.0;  ///< signed lateral offset, positive to the LEFT of the travel direction
};

/// A polyline with cumulative arc length. Precondition: >= 2 vertices, consecutive vertices distinct
/// (throws GeometryError otherwise).
class FrenetFrame {
 public:
  explicit FrenetFrame(Polyline2 line);
  double length_m() const { return s_.back(); }
  const Polyline2& polyline() const { return line_; }
  /// Nearest projection (global over all segments; of equally near segments the first). Long polylines are
  /// searched through bounding boxes of runs of segments, with the result of the plain scan bit for bit.
  FrenetPoint project(const Eigen::Vector2d& q) const;
  /// The same projection, starting from a segment near q: `segment` in, a hint (kNoSegment or any index:
  /// only the speed depends on it); out, the segment holding the projection. For a sequence of nearby points
  /// (a moving box's corners), pass each one's segment on to the next.
  FrenetPoint project(const Eigen::Vector2d& q, std::size_t& segment) const;
  static constexpr std::size_t kNoSegment = static_cast<std::size_t>(-1);
  /// |project(q).d_m| > r_m, without the projection where the run boxes decide it (the same answer).
  bool farther_than(const Eigen::Vector2d& q, double r_m) const;
  /// Point at arc length s with lateral offset d (extrapolates linearly beyond the ends).
  Eigen::Vector2d point_at(double s_m, double d_m = 0.0) const;
  /// Heading (rad) of the polyline at arc length s.
  double heading_at(double s_m) const;
  /// True when every segment has the same heading (bit for bit): heading_at() then returns that value for
  /// any s.
  bool constant_heading() const { return constant_heading_; }
  /// heading_at(project(q).s_m), without the projection when the heading is constant (identical result).
  double heading_at_projection(const Eigen::Vector2d& q) const {
    return constant_heading_ ? heading_at(0.0) : heading_at(project(q).s_m);
  }
  /// Signed curvature (1/m) estimated at arc length s from neighbouring segments' headings.
  double curvature_at(double s_m) const;
  /// Number of segments (vertices - 1); segment i runs from polyline()[i] to polyline()[i + 1].
  std::size_t segments() const { return seg_d_.size(); }
  /// The segment holding arc length s (the one point_at and heading_at use): i with s in [s_i, s_i+1), the end
  /// segments beyond the ends. Non-decreasing in s.
  std::size_t segment_at(double s_m) const;
  /// Arc length of vertex i.
  double vertex_s(std::size_t i) const { return s_[i]; }
  /// An upper bound of |project(q).d_m| without the global search: the distance from q to a segment reached from
  /// `segment` (in: any index or kNoSegment; out: that segment) by walking to a nearer neighbour while there is
  /// one (the end segments extended, as project() measures them).
  double descend_distance(const Eigen::Vector2d& q, std::size_t& segment) const;

 private:
  /// Squared distance from q to segment i (the end segments extended) and its parameter t.
  double segment_distance2(std::size_t i, const Eigen::Vector2d& q, double& t) const;
  /// Nearest segment over [i0, i1): lowers (best, bi, bt) where a segment is nearer, or as near with a lower
  /// index, so the result does not depend on the order in which ranges are scanned.
  void scan(std::size_t i0, std::size_t i1, const Eigen::Vector2d& q, double& best, std::size_t& bi, double& bt) const;
  Polyline2 line_;
  std::vector<double> s_;
  // Per segment i: line_[i + 1] - line_[i] and its squared norm (the values project() would compute).
  std::vector<Eigen::Vector2d> seg_d_;
  std::vector<double> seg_d2_;
  bool constant_heading_ = false;
  // Bounding boxes of runs of interior segments (none for short lines): a run whose box is farther from q than
  // the nearest segment so far cannot hold the nearest one.
  struct Run {
    Eigen::Vector2d lo, hi;
    std::size_t begin = 0, end = 0;  // segments [begin, end)
  };
  std::vector<Run> runs_;
  // Bounding boxes of groups of consecutive runs (runs [begin, end)): a group whose box is beyond the bound
  // holds only runs that are, so long lines skip whole groups.
  std::vector<Run> groups_;
};

/// `line` without consecutive vertices closer than 1e-6 m (FrenetFrame's precondition).
Polyline2 dedupe_polyline(const Polyline2& line);

}  // namespace cf::geometry
