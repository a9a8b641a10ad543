#pragma once
// Named numerical tolerances of cf_geometry (with units). Rules contain no private epsilons: they use these.

namespace cf::geometry::tolerance {

/// Two points closer than this are the same point (m).
inline constexpr double kCoincident_m = 1e-9;
/// Interval below which a swept-contact refinement stops bisecting (1 ms, the brute-force reference step).
inline constexpr long long kRefine_us = 1000;
/// Default sub-step of the dense rollout between 0.5 s samples (s); the sweep is exact at contact anyway.
inline constexpr long long kDefaultSubstep_us = 100000;

}  // namespace cf::geometry::tolerance
