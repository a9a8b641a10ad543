#pragma once
// Reactive followers: what a logged vehicle behind the ego would do if the ego did something else.
//
// A log replays every agent as recorded, i.e. as it reacted to the REAL ego. When a counterfactual ego stops
// or slows, the logged follower drives into it, and the counterfactual is rejected for someone else's
// motion. cfgen therefore makes followers reactive, the way nuPlan's reactive agents are:
//  * a follower is a vehicle or cyclist whose box centre is behind the ego's at t0 (ego frame x < 0) and
//    whose direction of travel is within `reactive.follower_max_heading_diff_rad` of the ego's;
//  * it keeps its logged motion until the candidate ego enters its path corridor (its logged centre path,
//    extended straight ahead, widened by its half width) ahead of it;
//  * from then on it moves along its logged path with IDM behind the ego (nuPlan's IDM parameters, one step
//    per rollout sub-step, forward Euler) and can only be made slower than its log: its arc length never
//    passes its logged arc length at the same time.
// The per-candidate result replaces the follower's logged track in safety.clearance and safety.ttc, and its
// strongest ego-induced braking is what safety.follower_braking checks. With `reactive.enabled = 0` nothing is
// simulated (pure log replay). See docs/rules.md.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "cf/geometry/frenet.hpp"
#include "cf/geometry/obstacles.hpp"
#include "cf/geometry/rollout.hpp"
#include "cf/rules/thresholds.hpp"

namespace cf::rules {

class SceneContext;

/// A follower prepared once per scene.
struct FollowerGeo {
  std::size_t agent = 0;               ///< into SceneContext::agents()
  std::size_t track = 0;               ///< into SceneContext::dynamic_field()
  cf::geometry::FrenetFrame path;      ///< logged centre path (dense states, deduplicated) + straight extension
  std::vector<double> s_log;           ///< arc length of the logged centre at each dense state
  std::vector<double> v_log;           ///< logged |speed| at each dense state
  double half_length_m = 0.0, half_width_m = 0.0;
  /// Bounding box of the corridor (the path widened by the half width), for a cheap first test.
  Eigen::Vector2d box_min{0.0, 0.0}, box_max{0.0, 0.0};
  /// Per path vertex j: the bounding box of vertices 0..j (the path up to there, for follower_lead_bound).
  std::vector<Eigen::Vector2d> prefix_lo, prefix_hi;
  /// Per path segment j: the range of the segment headings from j to the end, unwrapped along the path (rad).
  std::vector<double> suffix_heading_lo, suffix_heading_hi;
  /// Per logged state k, for the IDM steps on the log of a rollout as long as the log: IDM's desired speed, its
  /// free-road term 1 - (v_log / v0)^free_exponent, the path segment holding s_log[k] and the path point there.
  std::vector<double> v0_log, free_log;
  double free_exponent = 0.0;
  std::vector<std::size_t> seg_log;
  std::vector<Eigen::Vector2d> p_log;
};

/// Where an ego box stands relative to a follower at arc length s_f of its path: whether it is in the corridor
/// ahead of the follower, the bumper-to-bumper gap along the path and the ego's speed along the path (the
/// leader IDM reacts to).
struct FollowerLead {
  bool ahead = false;
  double gap_m = 0.0;
  double speed_mps = 0.0;
};
/// The exact test (four corner projections onto the follower's path). `segments`: the corners' path segments,
/// hints passed on from state to state (the result does not depend on them).
FollowerLead follower_lead(const FollowerGeo& f, const cf::geometry::OrientedBox& ego, double ego_speed_mps,
                           double s_f, std::array<std::size_t, 4>& segments);
/// Cheap lower bounds of follower_lead's gap_m and speed_mps, valid whether or not the ego is ahead; nullopt
/// where they cannot be shown (then only the exact test decides). IDM's acceleration is non-decreasing in both
/// (and the free-road one is above any), so an IDM step taken with them that keeps the follower on its log
/// keeps it there with the exact values too (simulate_followers skips the exact test for such steps).
std::optional<FollowerLead> follower_lead_bound(const FollowerGeo& f, const cf::geometry::OrientedBox& ego,
                                                double ego_speed_mps, double s_f,
                                                std::array<std::size_t, 4>& segments);

/// Followers of a scene (empty when `t.reactive.enabled == 0`). `tracks` are the dense tracks of `agents`.
std::vector<FollowerGeo> find_followers(const SceneContext& geo, const cf::geometry::OrientedBox& ego_box_t0,
                                        double ego_speed_t0, const Thresholds& t);

/// One follower whose motion differs from its log for this candidate.
struct ReactiveTrack {
  std::size_t agent = 0;                 ///< into SceneContext::agents()
  cf::geometry::BoxTrack track;          ///< the reactive dense track (same grid as the rollout)
  std::int64_t react_from_us = 0;        ///< when the candidate ego entered its corridor
  double max_braking_mps2 = 0.0;         ///< strongest deceleration the ego forced on it (>= 0)
  std::int64_t max_braking_t_us = 0;     ///< start of the step with that deceleration
};

/// Per-candidate replacement tracks. Agents not listed keep their logged track.
class AgentOverlay {
 public:
  AgentOverlay() = default;
  AgentOverlay(std::vector<ReactiveTrack> tracks, std::size_t n_agents, std::int64_t substep_us);
  const std::vector<ReactiveTrack>& tracks() const { return tracks_; }
  bool empty() const { return tracks_.empty(); }
  /// The overlay entry of agents()[agent], or nullptr when it keeps its log.
  const ReactiveTrack* find(std::size_t agent) const {
    return agent < index_.size() && index_[agent] >= 0 ? &tracks_[static_cast<std::size_t>(index_[agent])] : nullptr;
  }
  /// Obstacle field of the reactive tracks, in tracks() order; nullptr when empty.
  const cf::geometry::ObstacleField* field() const { return field_.get(); }

 private:
  std::vector<ReactiveTrack> tracks_;
  std::vector<int> index_;
  std::shared_ptr<const cf::geometry::ObstacleField> field_;
};

/// Simulates every follower of `geo` against the ego rollout. Deterministic; no allocation when no follower
/// reacts beyond the (small) result.
AgentOverlay simulate_followers(const SceneContext& geo, const cf::geometry::Rollout& ego, const Thresholds& t);

/// IDM acceleration (Treiber's form, desired gap s* = s0 + max(0, v T + v dv / (2 sqrt(a b))), the gap floored
/// at s0 as nuPlan does). `v0` > 0 is the desired speed.
double idm_accel(double v, double v0, double gap_m, double lead_speed, const ReactiveConfig& c);
/// The same with the free-road term 1 - (v / v0)^idm_exponent given (idm_accel computes it, then calls this).
double idm_accel_with_free(double free, double v, double gap_m, double lead_speed, const ReactiveConfig& c);

}  // namespace cf::rules
