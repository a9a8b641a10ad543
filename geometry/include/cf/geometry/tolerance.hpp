#pragma once
// Named numerical tolerances of cf_geometry (with units). Rules contain no private epsilons: they use these.

namespace cf::geometry::tolerance {

/// Two points closer than this are the same point (m).
inline constexpr double kCoincident_m = 1e-9;
/// Interval below which a swept-contact refinement stops bisecting (1 ms, the brute-force reference step).
inline constexpr long long kRefine_us = 1000;
/// Continuous-time minima between dense states (clearance) are found by branch and bound to this accuracy
/// (m): the reported minimum is an attained distance, at most this much above the true minimum.
inline constexpr double kContinuousMin_m = 1e-6;
/// traffic.stop_line: the ego "moves forward" towards a line when its front-edge gap shrinks by more than
/// this (m) while a stop is required (an ego standing still within the margin passes).
inline constexpr double kStopLineForward_m = 1e-3;
/// Lane membership and "at the line" tests are boundary-inclusive: a point within this distance (m) of a lane's
/// outline counts as inside that lane (a centre on a shared lane line is in both), a front edge this close to a
/// stop line is at it, whatever the frame.
inline constexpr double kOnBoundary_m = 1e-6;
/// Drivable polygons are welded before their union: vertices within this distance (m) of a vertex or an
/// edge of another polygon are snapped onto it, so rounding never opens a gap between adjacent polygons.
/// 1 cm: map coordinates carry centimetre precision (SUMO writes net coordinates with 2 decimals, and its lane
/// and junction shapes, rounded separately, leave gaps of up to a few mm).
inline constexpr double kWeld_m = 1e-2;
/// Default sub-step of the dense rollout between 0.5 s samples (s); the sweep is exact at contact anyway.
inline constexpr long long kDefaultSubstep_us = 100000;

}  // namespace cf::geometry::tolerance
