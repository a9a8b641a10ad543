#pragma once
// cf::python batch checks: N candidates given as the paper's targets (8 path points, 8 speeds, optionally 8
// headings, ego frame at t0) checked against every selected rule of one scene, spread over threads.
//
// Each candidate is checked exactly as `cfgen check` checks the trajectory file of the same motion and as
// `cfgen generate` checks a tuple: core::checked_trajectory(t0 ego pose and speed, the 8 samples), then
// rules::RuleEngine::check. Headings, when not given, are the path tangents of `cfgen eval`
// (core::path_tangent_yaw). Results are written per candidate index, so they do not depend on `jobs`.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cf/rules/engine.hpp"
#include "cf/scene/scene.hpp"
#include "scene_handle.hpp"

namespace cf::python {

inline constexpr int kTargets = 8;  ///< paper targets at 0.5 .. 4.0 s

/// Verdict codes of the (N, R) verdict array.
enum VerdictCode : std::int8_t { kCodePass = 0, kCodeFail = 1, kCodeNotApplicable = 2, kCodeError = 3, kCodeWarn = 4 };
std::int8_t verdict_code(const rules::RuleResult& r);

/// N candidates in caller-owned, C-contiguous arrays.
struct CandidateBatch {
  std::size_t n = 0;
  const double* paths = nullptr;   ///< n x 8 x 2, ego frame (x forward, y left), m
  const double* speeds = nullptr;  ///< n x 8, m/s
  const double* yaws = nullptr;    ///< n x 8, ego frame, rad; nullptr = path tangents
  /// Empty (no intent), one (for every candidate) or n intents.
  std::vector<rules::CandidateIntent> intents;
};

/// One candidate's targets.
struct Candidate8 {
  std::array<Eigen::Vector2d, 8> path{};
  std::array<double, 8> speed{};
  std::array<double, 8> yaw{};
};
Candidate8 candidate_at(const CandidateBatch& b, std::size_t i);
const rules::CandidateIntent& intent_at(const CandidateBatch& b, std::size_t i);

/// Throws DiagnosticsError naming every non-finite entry (up to 20), e.g.
/// "paths[3][7][1]: not a finite number"; and a target lane the scene does not have.
void validate_batch(const CandidateBatch& b, const scene::Scene& scene);

/// The trajectory checked for `c` in `scene` (world frame, t = 0 .. 4 s).
scene::Trajectory checked_trajectory(const scene::Scene& scene, const Candidate8& c);

/// Checks one candidate.
rules::CheckReport check_candidate(const scene::Scene& scene, const CheckSetup& setup, const Candidate8& c,
                                   const rules::CandidateIntent& intent);

/// Caller-owned outputs, R = setup.rule_names.size() columns, row-major.
struct BatchOutputs {
  std::uint8_t* executable = nullptr;   ///< n
  std::int8_t* verdict = nullptr;       ///< n x R, VerdictCode
  double* measured = nullptr;           ///< n x R, the rule's unit (+inf allowed, e.g. TTC)
  double* threshold = nullptr;          ///< n x R
  double* first_violation_s = nullptr;  ///< n x R, NaN when the rule was not violated
  /// n each, or null: with `track`, each candidate is checked as tracked (RuleEngine::check_tracked, `cfgen
  /// check --track`) and its max |lateral| / |longitudinal| tracking error over the 8 targets is written here.
  double* tracking_lateral_error_m = nullptr;
  double* tracking_longitudinal_error_m = nullptr;
};

/// Checks every candidate of `b` on `jobs` threads (Python's GIL must not be needed: no Python here). `track`:
/// as tracked by the embedded tracker (the setup's thresholds should then have tracking.blocking = 1, as
/// `--track` sets: tracking_thresholds).
void check_batch(const scene::Scene& scene, const CheckSetup& setup, const CandidateBatch& b,
                 const BatchOutputs& out, unsigned jobs, bool track = false);

/// `t` with tracking.blocking = 1 (what `cfgen check --track` checks with), its own digest.
std::shared_ptr<const ThresholdSet> tracking_thresholds(const std::shared_ptr<const ThresholdSet>& t);

}  // namespace cf::python
