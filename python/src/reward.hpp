#pragma once
// cf::python reward: the reinforcement-fine-tuning reward of MALT-Drive Section 3.5, eq. 20,
//   r_i = r_drive,i + eta_align r_align,i + eta_fmt r_fmt,i - eta_unsafe r_unsafe,i,
// for sampled outputs o_i = (instruction text, path, speed, executability score) of one scene. The paper
// names the terms but gives no formula or weights; every choice below is documented in docs/python.md
// ("The reward") and every weight and bound is a field of RewardWeights.
//
//   r_drive  = w_progress r_progress + w_collision r_collision + w_comfort r_comfort + w_rules r_rules,
//              scored on the DECODED motion (checked like scene.check):
//     r_progress  = clamp(route progress of the terminal point / (4 s * max(v0, progress_min_speed)), 0, 1)
//                   (route arc length; the ego-frame x when the scene has no route);
//     r_collision = share of the applicable collision rules (names starting with a collision prefix,
//                   default "safety.") that pass (1 when none applies);
//     r_rules     = the same share over every other rule (traffic-rule, map and route compliance);
//     r_comfort   = share of four comfort bounds met: longitudinal acceleration, deceleration, jerk, lateral
//                   acceleration (u * yaw rate), from the 0.5 s samples with t0 = the ego state;
//   r_align  = share of the three IAC label groups (maneuver, speed, executability) on which the instruction
//              side and the action side agree, with the labels of `cfgen eval` (Section 4.1): action side from
//              core::label_action (delta_y, delta_u, v_stop, gamma; dy_T against the route prior), instruction
//              side from core::instruction_side_labels(class, e*, side), e* = the class's executability in
//              this scene as `cfgen generate --all-classes` labels it; an ambiguous/unsupported text is
//              routed to the fallback, i.e. {route_following, stopping_waiting, non-executable};
//   r_fmt    = fmt_exact for the canonical text, fmt_normalized for text that normalises to one class,
//              0 for ambiguous or unsupported text (the normalisation of `cfgen normalize`);
//   r_unsafe = 1 when the output would be executed (the text is in the library and score >= gamma, the
//              execute-or-reject rule after eq. 23) although the decoded motion fails the rules, else 0.

#include <cstdint>
#include <string>
#include <vector>

#include "batch_check.hpp"
#include "cf/core/action_labels.hpp"
#include "cf/core/normalize.hpp"
#include "scene_handle.hpp"

namespace cf::python {

/// Every weight and bound of the reward (defaults: docs/python.md).
struct RewardWeights {
  // r_drive
  double w_progress = 0.2;
  double w_collision = 0.4;
  double w_comfort = 0.1;
  double w_rules = 0.3;
  // eq. 20
  double eta_align = 0.5;
  double eta_fmt = 0.2;
  double eta_unsafe = 1.0;
  // r_fmt values
  double fmt_exact = 1.0;
  double fmt_normalized = 0.5;
  // r_progress: reference distance = horizon (4 s) * max(v0, progress_min_speed_mps)
  double progress_min_speed_mps = 2.0;
  // r_comfort bounds (nuPlan's ego-comfort thresholds)
  double max_accel_mps2 = 2.40;
  double max_decel_mps2 = 4.05;
  double max_abs_jerk_mps3 = 4.13;
  double max_lateral_accel_mps2 = 4.89;
  // r_collision: rules whose name starts with one of these; every other rule counts for r_rules
  std::vector<std::string> collision_prefixes = {"safety."};
  // r_align / r_unsafe: the Section 4.1 thresholds (delta_y, delta_u, v_stop, gamma)
  core::ActionLabelOptions labels;
  /// dy_T measured against the scene's route prior (as `cfgen eval` does by default).
  bool lateral_from_route = true;
};

/// Throws DiagnosticsError for negative weights/bounds or thresholds outside their ranges.
void validate_weights(const RewardWeights& w);

/// Per-sample reward outputs, caller-owned arrays of length n.
struct RewardOutputs {
  double* total = nullptr;
  double* drive = nullptr;
  double* align = nullptr;
  double* fmt = nullptr;
  double* unsafe = nullptr;
  double* progress = nullptr;
  double* collision = nullptr;
  double* comfort = nullptr;
  double* rules = nullptr;
  std::uint8_t* accepted = nullptr;          ///< matched and score >= gamma
  std::uint8_t* rules_executable = nullptr;  ///< the decoded motion passes every rule
  std::uint8_t* maneuver_agree = nullptr;
  std::uint8_t* speed_agree = nullptr;
  std::uint8_t* exec_agree = nullptr;
  std::int8_t* status = nullptr;             ///< core::NormalizeStatus as int
  std::vector<std::string>* class_id = nullptr;  ///< resized to n; "" when not matched
};

/// Scores `texts[i]` with the motion of `motions` (candidate i) and `scores[i]`. `labels` must come from
/// scene.class_labels(setup.thresholds). Throws DiagnosticsError for a score outside [0, 1] or not finite.
void compute_reward(const scene::Scene& scene, const CheckSetup& setup, const ClassLabels& labels,
                    const std::vector<std::string>& texts, const CandidateBatch& motions, const double* scores,
                    const RewardWeights& w, const RewardOutputs& out, unsigned jobs);

}  // namespace cf::python
