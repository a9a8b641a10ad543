#pragma once
// Footprint rollout: a timestamped trajectory of a reference point -> oriented boxes on a dense time grid.

#include <cstdint>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/geometry/box.hpp"
#include "cf/geometry/tolerance.hpp"

namespace cf::geometry {

/// One dense state of a rolled-out footprint.
struct RolloutState {
  std::int64_t t_us = 0;
  OrientedBox box;
  double speed_mps = 0.0;   ///< signed speed along the heading
  bool is_sample = false;   ///< true on the coarse sample times (multiples of sample_us)
};

/// A rolled-out footprint: dense states every `substep_us` from t = 0 to the horizon (inclusive).
struct Rollout {
  std::int64_t substep_us = tolerance::kDefaultSubstep_us;
  std::vector<RolloutState> states;
};

struct RolloutOptions {
  std::int64_t horizon_us = 4'000'000;  ///< paper: 4.0 s
  std::int64_t sample_us = 500'000;     ///< paper: 0.5 s
  std::int64_t substep_us = tolerance::kDefaultSubstep_us;  ///< dense step, must divide sample_us
};

/// Rolls out a footprint along a trajectory given by aligned arrays (reference-point poses, speeds) at
/// strictly increasing times. Poses are linearly interpolated (yaw along the shortest arc) at every dense
/// time; times outside the trajectory are clamped to its ends. Throws GeometryError on empty/unsorted input.
Rollout rollout_footprint(const std::vector<std::int64_t>& t_us, const std::vector<Pose2>& ref_poses,
                          const std::vector<double>& speed_mps, double length_m, double width_m,
                          double ref_to_center_m, const RolloutOptions& opt = {});

}  // namespace cf::geometry
