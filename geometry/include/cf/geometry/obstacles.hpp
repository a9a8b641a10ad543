#pragma once
// Moving obstacles vs a rolled-out ego: overlap, clearance and swept (tunnelling-free) contact.
// The obstacle field is built once per scene (broad phase) and reused by every candidate.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "cf/geometry/box.hpp"
#include "cf/geometry/rollout.hpp"

namespace cf::geometry {

/// One obstacle's box track on the same dense time grid as the ego rollout (states[k] at t = k*substep).
struct BoxTrack {
  std::vector<OrientedBox> boxes;
  std::vector<Eigen::Vector2d> velocity_mps;  ///< world-frame velocity at each state (for TTC)
};

struct ClearanceResult {
  double min_distance_m = std::numeric_limits<double>::infinity();  ///< over all tracks and times
  int track = -1;                       ///< index of the closest track, -1 when none
  std::int64_t t_us = 0;                ///< time of the minimum
  /// First time any (filtered) track overlaps the ego, from the swept test between dense states (refined
  /// to tolerance::kRefine_us), or nullopt.
  std::optional<std::int64_t> first_contact_us;
  int contact_track = -1;
};

/// Broad-phase structure over all obstacle tracks of a scene.
class ObstacleField {
 public:
  ObstacleField(std::vector<BoxTrack> tracks, std::int64_t substep_us);
  ~ObstacleField();
  ObstacleField(ObstacleField&&) noexcept;
  ObstacleField& operator=(ObstacleField&&) noexcept;

  std::size_t size() const;
  const BoxTrack& track(std::size_t i) const;

  /// Minimum distance between the ego rollout and the tracks (only those with mask[i] != 0 when a mask is
  /// given), plus the first swept contact. The minimum is taken in continuous time: over the dense states
  /// exactly, and between them (both boxes moving by interpolate_box) by branch and bound (Lipschitz and hull
  /// bounds, geometry/src/interval.hpp), an
  /// attained distance at most tolerance::kContinuousMin_m above the true minimum (t_us then lies between
  /// dense states). Contact detection between dense states is tunnelling-free (swept hulls, refined by
  /// bisection where they hit).
  /// `counted` (one entry per ego state, optional): the minimum distance is taken only over the states with
  /// counted[k] != 0 and the intervals with a counted end (contacts are found over the whole rollout); with no
  /// counted state it stays infinite.
  ClearanceResult clearance(const Rollout& ego, const std::vector<char>* mask = nullptr,
                            const std::vector<char>* counted = nullptr) const;

  /// The minimum over the dense states only (the first part of clearance(): no between-state search, no contact
  /// test): min_distance_m over the (masked) tracks and (counted) states, with track and t_us those of the first
  /// such pair in (track, state) order that attains it.
  ClearanceResult dense_clearance(const Rollout& ego, const std::vector<char>* mask = nullptr,
                                  const std::vector<char>* counted = nullptr) const;

  /// The shortest prefix length n (1 <= n <= states) such that the rollout cut to its first n dense states
  /// comes closer than threshold_m to a track, at a dense state or between two (continuous time), or 0 when
  /// even the whole rollout stays at or above it.
  std::size_t first_prefix_below(const Rollout& ego, double threshold_m, const std::vector<char>* mask = nullptr,
                                 const std::vector<char>* counted = nullptr) const;

  /// The largest sagitta r (1 - cos(dyaw / 2)) of track i's dense intervals: between two dense states its
  /// box stays within this of the convex hull of the two end boxes (for broad phases on dense-state boxes).
  double sweep_slack_m(std::size_t track) const;

 private:
  struct Impl;
  struct EgoView;
  void min_distance(const EgoView& ego, const std::vector<char>* mask, ClearanceResult& res,
                    std::vector<double>* memo = nullptr) const;
  void min_between_states(const EgoView& ego, const std::vector<char>* mask, ClearanceResult& res) const;
  std::unique_ptr<Impl> impl_;
};

/// The largest sagitta of a rollout's dense intervals (see ObstacleField::sweep_slack_m).
double sweep_slack_m(const Rollout& ego);

/// Time to collision under constant velocity: both boxes are translated along their velocities in steps of
/// `step_s` up to `horizon_s`; returns the first time (s, a multiple of step_s, 0 if they overlap now) at
/// which they overlap (touching within tolerance::kOnBoundary_m counts), or nullopt. Infinite (nullopt) for
/// objects moving apart.
std::optional<double> time_to_collision(const OrientedBox& ego, const Eigen::Vector2d& ego_velocity_mps,
                                        const OrientedBox& other, const Eigen::Vector2d& other_velocity_mps,
                                        double horizon_s, double step_s);

/// The box of a dense track (state k at t = k * substep_us) at time t_us: state k exactly on the grid,
/// interpolate_box between the two states around t, the first state for t <= 0, and beyond the last state that
/// state translated at its velocity (constant velocity past the end of a log). Throws GeometryError for an empty
/// track, velocities not one per box, or substep_us <= 0.
OrientedBox box_on_track(const BoxTrack& track, std::int64_t t_us, std::int64_t substep_us);

/// Time to collision against a track (NAVSIM's form): the ego box translated along its velocity by
/// delta = j * step_s, the other object at box_on_track(other, t_us + delta), for j = 0, 1, ... while
/// delta <= horizon_s and delta < below_s (a bound the caller already holds: later steps cannot lower it).
/// Returns the first such delta at which the boxes overlap (touching within tolerance::kOnBoundary_m counts),
/// or nullopt. step_s is rounded to whole microseconds for the track times.
std::optional<double> time_to_collision_along(const OrientedBox& ego, const Eigen::Vector2d& ego_velocity_mps,
                                              const BoxTrack& other, std::int64_t t_us, std::int64_t substep_us,
                                              double horizon_s, double step_s,
                                              double below_s = std::numeric_limits<double>::infinity());

}  // namespace cf::geometry
