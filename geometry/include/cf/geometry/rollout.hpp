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

/// The box between two consecutive dense states, at fraction f of the interval (0 <= f <= 1): centre
/// linear, yaw along the shortest arc, extents linear. This is the motion model of every continuous-time
/// query of cf_geometry (swept contact, exact minima between dense states). f = 0 gives `a` and f = 1 gives
/// `b` exactly.
OrientedBox interpolate_box(const OrientedBox& a, const OrientedBox& b, double f);

/// The rollout's state at any time 0 <= t_us <= horizon (clamped outside): the box interpolated between
/// the dense states around t (interpolate_box), the speed linearly. Exactly states[k] at t = k * substep_us.
/// Precondition: non-empty rollout (throws GeometryError otherwise).
RolloutState state_at(const Rollout& r, std::int64_t t_us);

}  // namespace cf::geometry
