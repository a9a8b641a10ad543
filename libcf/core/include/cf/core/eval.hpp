#pragma once
// cf::core eval: scoring a model's predictions against reference tuples (MALT-Drive Section 4.1 IAC-F1,
// eq. 24-25; Table 12 executability-threshold analysis; Section 4.4 controlled-space coverage). See
// docs/audit-eval-render.md for every definition.
//
// Pairing: a prediction names a tuple by `tuple_id`; the reference tuple gives the instruction-side labels
// (core::instruction_side_labels of its instruction class, its e* and side), the prediction gives the
// action-side labels (core::label_action of its path, speed and executability score).
//
// Structured label space Y (|Y| = 9): maneuver {left_change, right_change, route_following}, speed
// {stopping_waiting, acceleration, deceleration, keeping}, executability {executable, non_executable}.
// Per class y: TP = instruction and action both y, FP = action y but instruction not y, FN = instruction y
// but action not y; precision/recall/F1 with 0/0 = 0. A class with no support and no predictions
// (TP = FP = FN = 0) is EMPTY: it is left out of the macro average (the denominator is the number of
// non-empty classes) and reported as such. IAC-F1 = mean F1 over the non-empty classes.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cf/base/diagnostic.hpp"
#include "cf/core/action_labels.hpp"
#include "cf/core/audit.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/core/normalize.hpp"
#include "cf/rules/engine.hpp"

namespace cf::core {

/// One model prediction (schemas/predictions.schema.json).
struct Prediction {
  std::string file;
  int line = 0;
  std::string tuple_id;
  std::string instruction;                 ///< generated control-instruction text
  std::array<Eigen::Vector2d, 8> path{};   ///< ego frame at t0 (x forward, y left), m, at 0.5 .. 4.0 s
  std::array<double, 8> speed{};           ///< m/s at 0.5 .. 4.0 s
  double executability = 0.0;              ///< predicted score e-hat in [0, 1]
};

/// Predictions of a JSONL text and the diagnostics of refused lines (file:line, JSON pointer).
struct PredictionFile {
  std::vector<Prediction> predictions;
  std::vector<Diagnostic> diagnostics;
  std::int64_t lines_read = 0;
  std::int64_t lines_invalid = 0;
};
/// Reads predictions: required keys tuple_id (string), instruction (string), path (8 points), speed (8
/// numbers), executability (number in [0, 1]); unknown keys, wrong types/lengths, non-finite numbers and a
/// repeated tuple id are errors on that line (the line is not used). Blank lines are skipped.
PredictionFile read_predictions_jsonl(std::string_view text, const std::string& file);

/// All four thresholds of Section 4.1 (delta_y, delta_u, v_stop, gamma) plus how dy_T is measured.
struct EvalOptions {
  ActionLabelOptions labels;  ///< paper defaults: 0.6 m, 0.3 m/s, 0.5 m/s, gamma 0.5
  /// Measure dy_T against the reference tuple's route_prior (ego frame) when it has >= 2 distinct points,
  /// so that a turn along the route is route following (action_labels.hpp); false = plain ego-frame y.
  bool lateral_from_route = true;
  /// Gamma values of the Table 12 sweep.
  std::vector<double> gamma_sweep = {0.3, 0.4, 0.5, 0.6, 0.7};
};

/// The structured label classes, in report order.
enum class IacClass {
  kLeftChange,
  kRightChange,
  kRouteFollowing,
  kStoppingWaiting,
  kAcceleration,
  kDeceleration,
  kKeeping,
  kExecutable,
  kNonExecutable,
};
inline constexpr std::size_t kIacClasses = 9;
std::string_view to_string(IacClass c);
/// "maneuver", "speed" or "executability".
std::string_view iac_group(IacClass c);

struct ClassScore {
  IacClass cls = IacClass::kLeftChange;
  std::int64_t tp = 0, fp = 0, fn = 0;
  double precision = 0.0, recall = 0.0, f1 = 0.0;  ///< 0/0 = 0
  bool empty() const { return tp + fp + fn == 0; }
  std::int64_t support() const { return tp + fn; }
};

struct IacResult {
  std::array<ClassScore, kIacClasses> classes{};
  std::int64_t samples = 0;
  std::size_t counted_classes = 0;  ///< non-empty classes (the macro-average denominator)
  double macro_f1 = 0.0;            ///< IAC-F1 in [0, 1]
};

/// IAC-F1 (eq. 24-25) of paired instruction-side and action-side labels. Precondition: equal sizes.
IacResult iac_f1(const std::vector<IacLabels>& instruction_side, const std::vector<IacLabels>& action_side);

/// Table 12 at one gamma: executable (e* = 1) is the positive class, "accepted" = score >= gamma.
struct AcceptanceRow {
  double gamma = 0.0;
  std::int64_t executable = 0;          ///< e* = 1
  std::int64_t non_executable = 0;      ///< e* = 0
  std::int64_t accepted = 0;            ///< score >= gamma
  std::int64_t accepted_executable = 0; ///< true positives
  std::int64_t unsafe_accepted = 0;     ///< e* = 0 and accepted
  double precision = 0.0;               ///< accepted_executable / accepted (0/0 = 0)
  double recall = 0.0;                  ///< accepted_executable / executable
  double unsafe_acceptance = 0.0;       ///< unsafe_accepted / non_executable
};
/// `scores[i]` with ground truth `executable[i]`. Precondition: equal sizes.
AcceptanceRow acceptance_at(const std::vector<double>& scores, const std::vector<bool>& executable, double gamma);

/// Section 4.4 controlled-space coverage of the generated instruction texts.
struct Coverage {
  std::int64_t total = 0;
  std::int64_t exact = 0;        ///< byte-identical to a canonical text
  std::int64_t normalized = 0;   ///< normalises to one class
  std::int64_t ambiguous = 0;
  std::int64_t unsupported = 0;
  std::int64_t same_class = 0;   ///< covered and the class equals the reference tuple's class
  std::int64_t covered() const { return exact + normalized; }
};

/// Rule checks of executed predictions (score >= gamma, instruction in the library), with --scenes.
struct ExecutedCheck {
  std::int64_t executed = 0;     ///< predictions that would be executed
  std::int64_t checked = 0;      ///< of which re-checked in their scene
  std::int64_t no_scene = 0;     ///< of which the scene was not found
  std::int64_t violating = 0;    ///< checked predictions with at least one failed rule (or internal error)
  std::map<std::string, std::int64_t> per_rule;  ///< checked predictions failing each rule
  /// --track: the rules checked each prediction's motion as tracked by the embedded tracker; its errors (each
  /// prediction's max over its 8 samples), maximum and sum over the checked predictions.
  bool tracked = false;
  double max_lateral_error_m = 0.0, sum_lateral_error_m = 0.0;
  double max_longitudinal_error_m = 0.0, sum_longitudinal_error_m = 0.0;
};

/// Everything `cfgen eval` reports.
struct EvalReport {
  std::int64_t predictions = 0;       ///< valid prediction lines
  std::int64_t matched = 0;           ///< with a reference tuple (the evaluated set)
  std::int64_t unmatched = 0;         ///< naming no reference tuple (diagnostics, not evaluated)
  std::int64_t invalid = 0;           ///< refused for bad action values (diagnostics)
  std::int64_t references_without_prediction = 0;
  std::int64_t counterfactual = 0;    ///< matched predictions of counterfactual tuples
  IacResult iac;                      ///< over all matched predictions (reference and counterfactual)
  AcceptanceRow at_gamma;             ///< Table 12 at options.labels.executability_threshold
  std::vector<AcceptanceRow> gamma_sweep;  ///< Table 12 rows (counterfactual tuples)
  Coverage coverage;                  ///< over all matched predictions
  std::optional<ExecutedCheck> executed;   ///< filled by the caller with --scenes
  ActionLabelOptions labels;          ///< thresholds used
  bool lateral_from_route = true;
};

/// One evaluated pair (what the report was computed from; the CLI uses it for --scenes).
struct EvalPair {
  const TupleRecord* reference = nullptr;
  const Prediction* prediction = nullptr;
  IacLabels instruction_side;
  IacLabels action_side;
  NormalizeResult normalized;
};

/// Pairs predictions with reference tuples and computes the report (everything but `executed`).
/// Unmatched predictions, predictions whose action values label_action refuses, are diagnostics
/// (file:line, field /tuple_id or the target pointer) and are left out. Table 12 rows are computed over
/// the counterfactual tuples (the paper's "validation counterfactual instructions"); IAC-F1 and coverage
/// over every matched prediction.
EvalReport evaluate(const std::vector<TupleRecord>& references, const std::vector<Prediction>& predictions,
                    const EvalOptions& options, std::vector<Diagnostic>& diagnostics,
                    std::vector<EvalPair>* pairs = nullptr);

/// True when the prediction would be executed: score >= gamma and its instruction is in the library.
bool would_execute(const EvalPair& p, double gamma);

/// The trajectory a prediction asks for in `scene`: t0 = the ego reference pose and speed, then the 8
/// predicted points (ego frame -> world) and speeds; headings from the path tangent (central difference of
/// the neighbouring points, with the ego origin before the first point and a backward difference at the
/// last; a step shorter than 1 mm keeps the previous heading). Uses core::checked_trajectory.
scene::Trajectory prediction_trajectory(const Prediction& p, const scene::Scene& scene);
/// The headings (ego frame, rad) used by prediction_trajectory.
std::array<double, 8> path_tangent_yaw(const std::array<Eigen::Vector2d, 8>& path_ego);

/// Adds one executed prediction's rule check to `e` (checked, violating, per_rule).
void add_executed_check(ExecutedCheck& e, const rules::CheckReport& report);
/// The same for a tracked check (`cfgen eval --track`): also adds its tracking errors.
void add_executed_check(ExecutedCheck& e, const rules::TrackedCheck& tracked);

/// Human-readable report (IAC-F1 per class, Table 12 layout, coverage, executed-rule violations).
std::string eval_report_text(const EvalReport& r);
/// The same as one JSON object (fixed key order).
std::string eval_report_json(const EvalReport& r);

}  // namespace cf::core
