#pragma once
// cf::core audit: reading canonical tuples (schemas/tuple.schema.json) back, and re-deriving their labels
// two ways (docs/audit-eval-render.md):
//  * from the recorded rule measurements alone, under given thresholds (rules::rederive /
//    rules::executable_from; no rollout);
//  * by re-running every rule on the recorded candidate target in its scene (checked_trajectory from the
//    tuple's candidate path/yaw/speed and the scene's ego pose at t0, then rules::RuleEngine::check).
// Plus the threshold-sensitivity sweep (MALT-Drive Table 14 layout): how many labels flip when one decision
// threshold takes other values, from recorded measurements only.
//
// Labels compared: a counterfactual tuple's recorded label is `executable` (e*); a reference tuple is
// e* = 1 by construction (Algorithm 1 line 1), so its audited label is `reference_rules_executable` (did
// the expert motion itself pass every rule). The two origins are counted separately.
//
// Library code: nothing here prints; the CLI formats with audit_report_text / audit_report_json.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cf/base/diagnostic.hpp"
#include "cf/base/result.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/rules/engine.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/scene_context.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core {

/// The 8 paper targets of a tuple (ego frame at t0: x forward, y left, metres; speeds m/s; yaw rad, ego
/// frame), at t = 0.5, 1.0, ..., 4.0 s.
struct TupleTarget {
  std::array<Eigen::Vector2d, 8> path{};
  std::array<double, 8> speed{};
  std::array<double, 8> yaw{};
};

/// The fields of one canonical tuple that audit, eval and render use. Everything else the schema requires
/// is checked for presence but not kept.
struct TupleRecord {
  std::string file;  ///< where it was read (diagnostics)
  int line = 0;      ///< 1-based line in `file`
  std::string tuple_id;
  std::string scene_id;
  std::string instruction_text;
  std::string class_id;               ///< a valid library class id (checked)
  std::optional<Side> side;           ///< instruction.side, when present
  bool reference = false;             ///< origin == "reference"
  bool executable = false;            ///< e*
  bool fallback_used = false;
  std::optional<bool> reference_rules_executable;  ///< present (required) for reference tuples
  TupleTarget target;                 ///< path/speed/yaw (candidate when executable, else fallback)
  TupleTarget candidate;              ///< the requested motion as checked
  std::optional<std::string> target_lane_id;  ///< candidate.target_lane_id
  std::vector<rules::RuleResult> rules;       ///< candidate rule results, as recorded
  std::optional<bool> fallback_executable;    ///< fallback.executable when a fallback block is present
  std::vector<rules::RuleResult> fallback_rules;  ///< fallback.rules as recorded (empty when absent)
  std::optional<std::string> fallback_option;     ///< fallback.option: the conservative option kept, when recorded
  std::vector<std::string> fallback_failing_rules;  ///< fallback.failing_rules, when recorded
  std::optional<bool> fallback_safe;          ///< top-level fallback_safe, when recorded
  std::vector<Eigen::Vector2d> route_prior;   ///< ego frame, metres
  std::string thresholds_digest;
  std::string tool_version;
};

/// What a tuple must agree with to be used.
struct TupleReadOptions {
  /// Required thresholds_digest (the digest of the thresholds in use, or of the defaults); empty = any.
  std::string expected_digest;
  /// Required tool_version (e.g. "cfgen 0.1.0"); empty = any.
  std::string expected_tool_version;
};

/// Parses one JSONL line. On failure, one Diagnostic per problem, each with `file`, `line` and the JSON
/// pointer of the offending field (e.g. "/rules/2/verdict", "/thresholds_digest"): JSON syntax, missing
/// required fields, wrong types, unknown enum values or class ids, wrong array lengths, non-finite numbers,
/// a reference tuple without reference_rules_executable or with executable = false, fallback_used !=
/// !executable, a digest or tool version that does not match `options`.
Result<TupleRecord> parse_tuple_line(std::string_view line_text, const std::string& file, int line,
                                     const TupleReadOptions& options = {});

/// The valid tuples of a JSONL text and the diagnostics of the invalid lines (which are never used).
struct TupleFile {
  std::vector<TupleRecord> tuples;          ///< in file order
  std::vector<Diagnostic> diagnostics;      ///< in line order
  std::int64_t lines_read = 0;              ///< non-blank lines
  std::int64_t lines_invalid = 0;           ///< non-blank lines that produced errors (not in `tuples`)
};

/// Reads every non-blank line of `text` (blank lines are skipped). A tuple id seen before in this text is
/// an error on the later line.
TupleFile read_tuples_jsonl(std::string_view text, const std::string& file, const TupleReadOptions& options = {});

/// The recorded label an audit compares with: `executable` for counterfactual tuples,
/// `reference_rules_executable` for reference tuples.
bool audited_label(const TupleRecord& t);

/// The rule deciding a rejection: the first (rule-name order) recorded result that failed or errored;
/// empty when none did.
std::string deciding_rule(const std::vector<rules::RuleResult>& results);

// ---------------------------------------------------------------------------------------------------------
// Re-derivation

/// Relative-plus-absolute tolerance for comparing a re-run measurement with the recorded one: values agree
/// when |a - b| <= kMeasuredAbsTolerance + kMeasuredRelTolerance * max(|a|, |b|) (both +infinity agree).
/// The re-run repeats the same computation on the same (round-tripped) numbers, so any real difference
/// is far above this.
inline constexpr double kMeasuredAbsTolerance = 1e-6;
inline constexpr double kMeasuredRelTolerance = 1e-9;

/// One rule on which a re-derivation disagrees with the record.
struct RuleDifference {
  std::string rule;
  /// What differs: "verdict", "measured", "threshold" (recorded threshold != the thresholds' decision
  /// threshold), "missing" (recorded but not re-derived) or "extra" (re-derived but not recorded).
  std::string what;
  rules::Verdict recorded_verdict = rules::Verdict::kNotApplicable;
  rules::Verdict rederived_verdict = rules::Verdict::kNotApplicable;
  double recorded_value = 0.0;   ///< measured (or threshold for what == "threshold"), +inf allowed
  double rederived_value = 0.0;
  std::string unit;
};

/// The audit of one tuple.
struct TupleAudit {
  std::string tuple_id;
  std::string scene_id;
  std::string file;
  int line = 0;
  bool reference = false;
  bool recorded = false;            ///< audited_label()
  bool from_measurements = false;   ///< rules::executable_from(recorded results, thresholds)
  std::vector<RuleDifference> measurement_differences;
  std::optional<bool> from_scene;   ///< re-run label, when the scene was available
  std::vector<RuleDifference> scene_differences;
  std::vector<rules::RuleResult> scene_results;  ///< the re-run results (empty without a scene)

  bool label_disagrees() const { return recorded != from_measurements || (from_scene && *from_scene != recorded); }
  /// The label or any rule differs, by either method.
  bool disagrees() const {
    return label_disagrees() || !measurement_differences.empty() || !scene_differences.empty();
  }
};

/// Re-derives the label from the recorded measurements under `t` (no rollout): verdict per rule via
/// rules::rederive, recorded threshold vs rules::decision_threshold.
TupleAudit audit_measurements(const TupleRecord& tuple, const rules::Thresholds& t);

/// The trajectory checked for the tuple's candidate in `scene`: core::checked_trajectory from the scene's
/// ego pose and speed at t0 (ego.current()) and the recorded candidate path/yaw/speed.
/// Precondition: scene.ego.history is not empty.
scene::Trajectory candidate_trajectory(const TupleRecord& tuple, const scene::Scene& scene);

/// Re-runs every rule of `engine` on the tuple's candidate in its scene (`geo` built from `scene` with the
/// engine's thresholds; intent: target lane = candidate.target_lane_id) and fills `audit.from_scene`,
/// `audit.scene_results` and `audit.scene_differences` (verdict and measured value per rule, within the
/// tolerance above). Throws what RuleEngine::check throws (internal errors, not input problems).
void audit_in_scene(TupleAudit& audit, const TupleRecord& tuple, const scene::Scene& scene,
                    const rules::SceneContext& geo, const rules::RuleEngine& engine);

/// Recorded (rows) vs re-derived (columns) executability counts.
struct Confusion {
  std::int64_t exec_exec = 0;   ///< recorded executable, re-derived executable
  std::int64_t exec_non = 0;    ///< recorded executable, re-derived non-executable
  std::int64_t non_exec = 0;    ///< recorded non-executable, re-derived executable
  std::int64_t non_non = 0;     ///< recorded non-executable, re-derived non-executable
  void add(bool recorded, bool rederived);
  std::int64_t total() const { return exec_exec + exec_non + non_exec + non_non; }
  std::int64_t disagreements() const { return exec_non + non_exec; }
};

/// Aggregate of many TupleAudits.
struct AuditReport {
  std::int64_t lines_read = 0;
  std::int64_t lines_invalid = 0;       ///< tuples refused with diagnostics (not audited)
  std::int64_t counterfactual = 0;      ///< audited counterfactual tuples
  std::int64_t reference = 0;           ///< audited reference tuples
  Confusion measured_counterfactual, measured_reference;
  Confusion scene_counterfactual, scene_reference;  ///< only tuples whose scene was available
  bool scenes_given = false;
  std::int64_t scene_checked = 0;       ///< tuples re-run in their scene
  std::int64_t scene_missing = 0;       ///< tuples whose scene id was not found in the scenes directory
  std::map<std::string, std::int64_t> rule_disagreements_measured;  ///< tuples differing per rule
  std::map<std::string, std::int64_t> rule_disagreements_scene;
  std::vector<TupleAudit> disagreeing;  ///< in input order
  std::int64_t disagreeing_tuples = 0;

  /// Counts one audit (kept in `disagreeing` when it disagrees).
  void add(TupleAudit audit);
};

/// Human-readable report: counts, confusion matrices, per-rule disagreement counts, and the disagreeing
/// tuples with the rules and values that differ (at most `max_listed`; 0 = all). Deterministic.
std::string audit_report_text(const AuditReport& r, std::size_t max_listed = 0);
/// The same as one JSON object (fixed key order, shortest round-trip numbers, +inf as null).
std::string audit_report_json(const AuditReport& r);

// ---------------------------------------------------------------------------------------------------------
// Threshold sensitivity sweep

/// The decision thresholds a sweep may vary (JSON group/key as in schemas/thresholds.schema.json). The
/// structural fields (rollout grid, TTC step, speed classifications, ...) change what is measured, so a
/// sweep over them from recorded measurements is meaningless and refused.
std::vector<std::string> sweepable_thresholds();

/// One `--sweep NAME=SPEC`: NAME is "group.key" (or "group/key"), a bare key when unique ("min_ttc_s"),
/// or a unique '_'-boundary suffix of a key, ties broken by the group name starting NAME
/// ("clearance_m" -> clearance.min_clearance_m); SPEC is "lo:hi:step" (inclusive, step > 0) or a
/// comma-separated list.
struct SweepSpec {
  std::string group;
  std::string key;
  std::vector<double> values;  ///< ascending as given
};
/// Parses a sweep argument; on failure one Diagnostic (field "--sweep") naming the problem and, for an
/// unknown or ambiguous name, the candidates.
Result<SweepSpec> parse_sweep(const std::string& arg);

/// `base` with one decision threshold set. Fails (field "--sweep") when the value is out of the field's
/// range.
Result<rules::Thresholds> with_threshold(const rules::Thresholds& base, const std::string& group,
                                         const std::string& key, double value);

/// Labels that flip at one sweep value, relative to the recorded labels.
struct SweepPoint {
  double value = 0.0;
  bool is_base = false;              ///< equals the base thresholds' value
  std::int64_t flips = 0;            ///< counterfactual tuples whose label differs from the recorded one
  std::int64_t to_non_executable = 0;  ///< of which recorded executable -> non-executable
  std::int64_t to_executable = 0;      ///< of which recorded non-executable -> executable
  std::int64_t executable = 0;       ///< counterfactual tuples executable at this value
  std::int64_t reference_flips = 0;  ///< reference tuples whose reference_rules_executable flips
};
struct SweepResult {
  std::string group, key;
  double base_value = 0.0;
  std::int64_t counterfactual = 0;
  std::int64_t reference = 0;
  std::vector<SweepPoint> points;
};
/// Runs a sweep over `tuples` from recorded measurements (rules::executable_from) with every other
/// threshold as in `base`. Fails when a value is out of range.
Result<SweepResult> run_sweep(const std::vector<TupleRecord>& tuples, const SweepSpec& spec,
                              const rules::Thresholds& base);

/// Table 14 layout: one row per swept threshold, a (value, flips) column pair per value, the base value
/// marked with '*'; then a line per sweep with the flip directions.
std::string sweep_table_text(const std::vector<SweepResult>& sweeps);
std::string sweep_json(const std::vector<SweepResult>& sweeps);

}  // namespace cf::core
