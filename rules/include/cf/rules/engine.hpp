#pragma once
// cf::rules::RuleEngine: rolls out a candidate and runs every selected rule on it; re-thresholding of
// recorded results.

#include <vector>

#include "cf/rules/registry.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/scene_context.hpp"
#include "cf/base/result.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/track/tracker.hpp"

namespace cf::rules {

/// The results of all rules on one candidate.
struct CheckReport {
  std::vector<RuleResult> results;  ///< in rule-name order
  bool executable = false;          ///< every applicable rule passed and none failed internally
};

/// `RuleEngine::check_tracked`: the rules on the tracked motion, and the tracking itself.
struct TrackedCheck {
  CheckReport report;               ///< every rule on `tracked`; kinematics.tracking reports `tracking`
  cf::track::TrackResult tracking;  ///< the requested trajectory's tracking (0.1 s states, errors at its samples)
  cf::scene::Trajectory tracked;    ///< tracking.resampled(rollout.sample_us): the motion the rules checked
};

/// The tracker of the thresholds: the tracking.* car and step, kinematics.min_step_m, rollout.horizon_us.
cf::track::TrackerConfig tracker_config(const Thresholds& t);

class RuleEngine {
 public:
  RuleEngine(Registry registry, Thresholds thresholds);

  /// Checks one candidate. `ego_ref_trajectory` is the ego REFERENCE POINT (see cf::scene::Footprint) at
  /// t = 0 .. horizon; it is rolled out with cf::geometry::rollout_footprint on the thresholds' grid.
  /// `geo` must have been built from `scene` with the same rollout grid. Never throws for a rule failure:
  /// a throwing rule yields a result with internal_error = true. Throws std::invalid_argument when the
  /// trajectory is empty or `geo`'s grid differs from the thresholds', and GeometryError when the rollout
  /// itself fails (unsorted times).
  CheckReport check(const SceneContext& geo, const cf::scene::Scene& scene,
                    const cf::scene::Trajectory& ego_ref_trajectory, const CandidateIntent& intent) const;

  /// `cfgen check --track`: tracks `requested` (cf::track::track with tracker_config), then checks the tracked
  /// motion on the thresholds' sample grid; kinematics.tracking reports the tracking of `requested`. Fails with
  /// the tracker's diagnostics (JSON pointers into the trajectory; file unset) when `requested` cannot be
  /// tracked as input (non-finite values, non-increasing times, fewer than two samples, no sample at t0).
  cf::Result<TrackedCheck> check_tracked(const SceneContext& geo, const cf::scene::Scene& scene,
                                         const cf::scene::Trajectory& requested, const CandidateIntent& intent) const;

  /// Rolls out `ego_ref_trajectory` with the scene's ego footprint on the thresholds' grid.
  cf::geometry::Rollout rollout(const cf::scene::Scene& scene, const cf::scene::Trajectory& ego_ref_trajectory) const;

  const Registry& registry() const { return registry_; }
  const Thresholds& thresholds() const { return thresholds_; }

 private:
  CheckReport check_with(const SceneContext& geo, const cf::scene::Scene& scene, const cf::scene::Trajectory& traj,
                         const CandidateIntent& intent, const cf::track::TrackResult* tracking) const;
  Registry registry_;
  Thresholds thresholds_;
};

/// The verdict `recorded` would have under thresholds `t`, from its measured value (and evidence) alone.
/// Exact when the results were produced with the same structural parameters as `t` (see thresholds.hpp);
/// kNotApplicable and internal errors are kept (an internal error is reported as kFail). An unknown rule
/// name keeps the recorded verdict.
Verdict rederive(const RuleResult& recorded, const Thresholds& t);

/// Executable iff no result blocks (blocks_executable with its rederived verdict).
bool executable_from(const std::vector<RuleResult>& recorded, const Thresholds& t);

/// Whether a result with this verdict makes the candidate non-executable: an internal error or a failure,
/// except a comfort.nuplan failure while thresholds.comfort.blocking = 0 (informative).
bool blocks_executable(const RuleResult& r, Verdict verdict, const Thresholds& t);

/// The decision threshold of a built-in rule under `t` (what RuleResult::threshold records), or 0.
double decision_threshold(std::string_view rule, const Thresholds& t);

}  // namespace cf::rules
