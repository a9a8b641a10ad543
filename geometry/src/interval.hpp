#pragma once
// The ego box and one agent box over one dense interval (both moved by interpolate_box at the same fraction
// f in [0, 1]): the distance d(f), its bounds, and the exact search for its minimum (issue 16's
// continuous-time clearance).

#include <array>
#include <limits>

#include "cf/geometry/box.hpp"
#include "internal.hpp"

namespace cf::geometry::detail {

/// The ego footprint at f in the agent's frame at f (the agent is then the axis-aligned rectangle
/// [-agent_hl, agent_hl] x [-agent_hw, agent_hw]).
/// And the agent footprint in the ego's frame at f (the ego is then [-ego_hl, ego_hl] x [-ego_hw, ego_hw]).
struct RelativeState {
  std::array<Eigen::Vector2d, 4> ego_corners;
  double agent_hl = 0.0, agent_hw = 0.0;
  std::array<Eigen::Vector2d, 4> agent_corners;
  double ego_hl = 0.0, ego_hw = 0.0;
  double center_distance = 0.0;  // |c_ego(f) - c_agent(f)|
};

class IntervalPair {
 public:
  IntervalPair(const OrientedBox& e0, const OrientedBox& e1, const OrientedBox& a0, const OrientedBox& a1);

  /// d(f), and the relative state at f when `rel` is given.
  double at(double f, RelativeState* rel = nullptr) const;
  /// The relative state at f alone (at()'s, without the distance).
  void relative_at(double f, RelativeState& rel) const;
  /// |d(f) - d(g)| <= lipschitz() |f - g| (relative centre motion plus both boxes' corner arcs).
  double lipschitz() const { return lipschitz_; }
  /// Lower bound of d over the whole interval from the centre disks (centres move linearly).
  double disk_bound() const { return disk_bound(e0, e1, a0, a1); }
  /// The same before constructing the pair (the constructor's work is wasted on most pairs).
  static double disk_bound(const OrientedBox& e0, const OrientedBox& e1, const OrientedBox& a0, const OrientedBox& a1);
  /// The same with the larger half diagonals of both ego ends (`re`) and both agent ends (`ra`) given: the same double.
  static double disk_bound(const OrientedBox& e0, const OrientedBox& e1, const OrientedBox& a0, const OrientedBox& a1,
                           double re, double ra);
  /// Lower bound of d over [f0, f0 + h] from the relative states at both ends: the distance from the agent
  /// rectangle (largest extents of both ends) to the hull of both relative ego footprints, minus the
  /// largest distance of a relative ego point from the chord between its end positions, h^2/8 times a bound
  /// of its second derivative (the agent frame turns: 2|da||du| + da^2 |u|, the ego turns in it: dr^2 r).
  /// Second order in h where an ego corner is the closest feature, so near a flat minimum it prunes where the
  /// Lipschitz bound (first order) cannot; first order where an agent corner faces a turning ego edge (the
  /// hull's diagonal chords cut inside the edge's sweep).
  /// -infinity when the ego's extents change over the interval.
  double hull_bound(double h, const RelativeState& r0, const RelativeState& r1) const;
  /// The same bound with the roles swapped: in the ego's frame, the distance from the ego rectangle (largest
  /// extents of both ends) to the hull of both relative agent footprints, minus h^2/8 times a bound of an agent
  /// point's second derivative there (2|de||du| + de^2 |u| + dr^2 r_agent). Second order where an agent corner
  /// faces a turning ego edge, the case hull_bound() leaves first order. -infinity when the agent's extents
  /// change over the interval.
  double dual_hull_bound(double h, const RelativeState& r0, const RelativeState& r1) const;
  /// 1/8 h^2 times the second derivative (per unit f) of the ego corners' paths in the agent frame / of the agent
  /// corners' paths in the ego frame: how far they sag below their chords over a sub-interval of width h.
  double ego_corner_sag(double h, const RelativeState& r0, const RelativeState& r1) const;
  double agent_corner_sag(double h, const RelativeState& r0, const RelativeState& r1) const;

  /// Upper bounds of hull_bound() and dual_hull_bound() (the distance to the nearest of the 8 hull points instead of
  /// the hull, the same sag term): where one is below the value a bound is compared with (by more than rounding),
  /// that bound cannot reach it and need not be computed.
  double hull_bound_ceiling(double h, const RelativeState& r0, const RelativeState& r1) const;
  double dual_hull_bound_ceiling(double h, const RelativeState& r0, const RelativeState& r1) const;

  /// Cheaper, weaker forms of hull_bound() and dual_hull_bound() (never above them): instead of the hull's
  /// distance, its largest gap along the rectangle's axes and both end footprints' edge normals, with the same
  /// second-derivative term.
  double axis_bound(double h, const RelativeState& r0, const RelativeState& r1) const;
  double dual_axis_bound(double h, const RelativeState& r0, const RelativeState& r1) const;

  /// Neither box turns and neither changes size: d is convex and its minimum has a closed form.
  bool is_translation() const;
  /// The exact minimum in that case: distance from the agent box at 0 to the hull swept by the ego box
  /// relative to it. 0 when they meet.
  double translation_min() const;
  /// Golden-section argmin of d (convex in that case), for the time of translation_min().
  double translation_argmin() const;
  /// A lower bound of translation_min() without the hull (for is_translation() pairs; fe, fa: the frames of e0 and
  /// a0): the largest over both boxes' four axes of the smallest gap between their projections over the interval
  /// (the relative centre moves linearly, so its projection's smallest magnitude is at an end or 0).
  static double translation_axis_gap(const BoxFrame& fe, const Eigen::Vector2d& e1_center, const BoxFrame& fa,
                                     const Eigen::Vector2d& a1_center);

  const OrientedBox &e0, &e1, &a0, &a1;

 private:
  double lipschitz_ = 0.0;
  double turn_agent_ = 0.0;     // |wrapped agent yaw change| over the interval
  double turn_ego_ = 0.0;       // |wrapped ego yaw change|
  double turn_relative_ = 0.0;  // |ego yaw change - agent yaw change|
  double rel_motion_ = 0.0;     // |(ego centre change) - (agent centre change)|
  double ego_radius_ = 0.0;     // half diagonal of the ego (when its extents are constant)
  double agent_radius_ = 0.0;   // half diagonal of the agent (when its extents are constant)
  bool rigid_ego_ = false, rigid_agent_ = false;
};

/// Branch and bound for the minimum of p.at(f) over [0, 1] (d0 = p.at(0), d1 = p.at(1)), lowering `best` (and
/// `best_f`) wherever an attained distance is below it: a sub-interval is dropped when a lower bound of d on
/// it (the Lipschitz bound, then the hull bound, then the dual hull bound) is within `accuracy_m` of `best` (of
/// min(best, stop_below) for an "any value below stop_below" query, which returns as soon as one is found).
/// Returns best < stop_below. Stops at once when best is 0 (no distance is lower).
bool interval_search(const IntervalPair& p, double d0, double d1, double accuracy_m, double stop_below, double& best,
                     double& best_f);

/// Golden-section polish of a minimum found at best_f (within +-w): only ever lowers best, so the value stays
/// an attained distance; it makes the result independent of which branch-and-bound node found the basin. It stops
/// once the bracket holds the basin's minimum to 1e-7 m (lipschitz() times its width).
void polish(const IntervalPair& p, double w, double& best, double& best_f);

}  // namespace cf::geometry::detail
