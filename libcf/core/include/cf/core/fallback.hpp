#pragma once
// The conservative fallback target (Section 3.4, end of Algorithm 1): along the valid route-aligned lane, a
// monotonically decreasing speed profile that stops the ego at the nearest safe stopping position within
// the horizon. Non-executable tuples are supervised with it; the generator checks it with the rule engine
// like any candidate and records the result.

#include <optional>
#include <string>

#include "cf/core/planner.hpp"
#include "cf/core/scene_cues.hpp"

namespace cf::core {

/// The fallback and where/why it stops.
struct Fallback {
  Candidate candidate;        ///< class_id "fallback"; intent: route lane, no target lane
  std::string stop_reason;    ///< "stop line s1", "obstacle o1", ..., or "free road"
  /// Reference-point arc length on the route path where it aims to stand still (the hold point, or the
  /// free-road comfortable stopping distance).
  double stop_s_m = 0.0;
  /// Front-bumper arc length the stop must not pass: the limit (stop line, conflict entry, obstacle rear)
  /// minus its required margin (1.0 m for stop lines, PlannerOptions for the others); nullopt on the free
  /// road.
  std::optional<double> limit_s_m;
};

/// Builds the fallback. Path: the route path, settling onto its centreline (the route-aligned lane).
/// Speed: a = min(0, stop law to the nearest hold point (stop line with the 1.0 m margin, conflict area,
/// obstacle / stopped leader with a gap), IDM behind a moving leader); without any, a comfortable stop
/// at clamp(v0 / free_stop_time, free_stop_min_decel, decel_max). Acceleration is never positive, so the
/// speed is non-increasing.
Fallback build_fallback(const SceneCues& cues, const PlannerOptions& options = {});

}  // namespace cf::core
