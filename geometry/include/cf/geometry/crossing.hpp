#pragma once
// Footprint vs polylines (lane markings, road edges, stop lines).

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/geometry/rollout.hpp"

namespace cf::geometry {

struct PolylineContact {
  double min_distance_m = std::numeric_limits<double>::infinity();  ///< footprint to line over the rollout
  std::optional<std::int64_t> first_contact_us;  ///< first dense time the footprint touches the line (swept)
  /// Side of the line (left of the polyline direction) where the box centre was at the first state.
  bool start_left = false;
  /// Whether the box centre ends on the other side of the line than it started.
  bool centre_crossed = false;
  /// With the IndexedPolyline overload: the first dense state whose footprint is within `within_m` of the
  /// line (distance(state box, line) <= within_m); unset when none is (or within_m is -inf).
  std::optional<std::int64_t> first_within_us;
};

/// A polyline indexed for repeated footprint queries (built once, e.g. per scene): the bounding box of every
/// segment and of every run of consecutive segments, so queries skip the far parts of long lines. The
/// queries return exactly (bit for bit) what the unindexed functions below return.
class IndexedPolyline {
 public:
  IndexedPolyline() = default;
  explicit IndexedPolyline(Polyline2 line);
  const Polyline2& line() const { return line_; }
  /// side_of(line(), q), exactly.
  double side_of(const Eigen::Vector2d& q) const;

  struct Box {
    double lox, loy, hix, hiy;
  };

 private:
  friend PolylineContact polyline_contact(const Rollout&, const IndexedPolyline&, double);
  /// visit(c) for every chunk c in index order whose box and enclosing run box are not skip(box)-ed, until
  /// visit returns false.
  template <typename SkipBox, typename Visit>
  void for_chunks(SkipBox&& skip, Visit&& visit) const;
  Polyline2 line_;
  std::vector<Box> seg_;    ///< per segment (a single point is one degenerate segment)
  std::vector<Box> chunk_;  ///< per run of kChunk consecutive segments
  std::vector<Box> super_;  ///< per run of kSuper consecutive chunks (long lines: the chunk scan skips whole runs)
  Box all_{0, 0, -1, -1};
};

/// Footprint rollout vs a polyline: the minimum distance over the dense states and the first contact,
/// tunnelling-free between dense states.
PolylineContact polyline_contact(const Rollout& ego, const Polyline2& line);
/// The same on an indexed polyline (identical min_distance_m, first_contact_us, start_left, centre_crossed),
/// plus first_within_us for `within_m`.
PolylineContact polyline_contact(const Rollout& ego, const IndexedPolyline& line,
                                 double within_m = -std::numeric_limits<double>::infinity());

/// Signed side of a point w.r.t. a polyline: > 0 left of the nearest segment's direction, < 0 right.
double side_of(const Polyline2& line, const Eigen::Vector2d& q);

}  // namespace cf::geometry
