#pragma once
// Footprint vs polylines (lane markings, road edges, stop lines).

#include <cstdint>
#include <limits>
#include <optional>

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
};

/// Footprint rollout vs a polyline: the minimum distance over the dense states and the first contact,
/// tunnelling-free between dense states.
PolylineContact polyline_contact(const Rollout& ego, const Polyline2& line);

/// Signed side of a point w.r.t. a polyline: > 0 left of the nearest segment's direction, < 0 right.
double side_of(const Polyline2& line, const Eigen::Vector2d& q);

}  // namespace cf::geometry
