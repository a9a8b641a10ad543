#pragma once
// cf::core label quality (issue 16, point 7; docs/label-quality.md): how often realistic traffic trips
// cfgen's own labels. Read from recorded tuples only (no scene, no rollout):
//  * experts flagged: reference tuples (origin "reference", the logged expert, retained with e* = 1) with
//    at least one candidate rule whose verdict is "fail". A safe logged drive should not fail any rule.
//  * unsafe fallbacks: non-executable tuples with a fallback block whose fallback target is itself unsafe:
//    the tuple's top-level `fallback_safe` when present (false = unsafe), otherwise any rule of the
//    fallback block's `rules` with verdict "fail". The failing rules counted are those of the fallback
//    block's `rules` either way. The fallback target is the supervision of a rejected instruction
//    (MALT-Drive Sec. 3.5), so an unsafe one teaches the wrong motion.
//  * stationary holds rejected by traffic.blocked_lane: tuples of class stop, stop_and_wait, yield or
//    follow_the_route_and_wait whose candidate speeds all stay below kStationarySpeedMps and whose
//    candidate rules fail traffic.blocked_lane (standing in a queue is not entering a blocked lane).
// These are exactly the counts of the reference reading ../shared/tools/label-quality.py (a copy is
// tests/cli/label_quality_reference.py; the tests compare the two on the same files).
//
// LabelQuality aggregates tuples in any order (counts, per group, per scene); its text and JSON are
// deterministic (ordered maps, scenes ranked by a total order). Library code: nothing here prints.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/core/audit.hpp"
#include "cf/rules/rule.hpp"

namespace cf::core {

/// Candidate speeds (m/s) below which a hold counts as stationary: nuPlan's "stopped" bound (0.05 m/s),
/// the value label-quality.py uses.
inline constexpr double kStationarySpeedMps = 0.05;

/// Rules whose recorded verdict is "fail", in record order (an internal error counts only when its
/// verdict is "fail", as in label-quality.py).
std::vector<std::string> failing_rule_names(const std::vector<rules::RuleResult>& results);

/// The tuple is a non-executable one with a fallback block (the tuples the fallback share is taken over).
bool has_rejected_fallback(const TupleRecord& t);
/// Its fallback target is unsafe: `fallback_safe == false` when recorded, else a failing fallback rule.
/// Precondition: has_rejected_fallback(t).
bool fallback_unsafe(const TupleRecord& t);
/// A hold class (stop, stop_and_wait, yield, follow_the_route_and_wait) with every candidate speed below
/// kStationarySpeedMps in magnitude.
bool is_stationary_hold(const TupleRecord& t);

/// The counts over one set of tuples (all, or one group such as an input file).
struct QualityCounts {
  std::int64_t tuples = 0;
  std::int64_t scenes = 0;                     ///< distinct scene ids
  std::int64_t experts = 0;                    ///< reference tuples
  std::int64_t experts_flagged = 0;            ///< with at least one failing rule
  std::int64_t scenes_with_flagged_expert = 0;
  std::int64_t rejected = 0;                   ///< non-executable tuples with a fallback block
  std::int64_t unsafe_fallbacks = 0;
  std::int64_t stationary_holds = 0;           ///< is_stationary_hold, any origin
  std::int64_t holds_rejected_by_blocked_lane = 0;
  std::map<std::string, std::int64_t> expert_rules;    ///< flagged experts failing each rule
  std::map<std::string, std::int64_t> fallback_rules;  ///< unsafe fallbacks failing each rule

  /// experts_flagged / experts, unsafe_fallbacks / rejected, scenes_with_flagged_expert / scenes (0 when
  /// the denominator is 0).
  double expert_flag_rate() const;
  double unsafe_fallback_rate() const;
  double flagged_scene_rate() const;
};

/// One failing rule of a flagged expert, as recorded.
struct ExpertFailure {
  std::string tuple_id;
  std::string rule;
  double measured = 0.0;   ///< +infinity allowed
  double threshold = 0.0;
  std::string unit;
};

/// One rule failing the fallback targets of a scene's unsafe fallbacks: how many, and the range of the
/// recorded measurements.
struct FallbackFailure {
  std::int64_t tuples = 0;
  double measured_min = 0.0, measured_max = 0.0;
  double threshold = 0.0;
  std::string unit;
};

/// What went wrong in one scene (kept for scenes with a flagged expert, an unsafe fallback or a hold
/// rejected by traffic.blocked_lane).
struct SceneQuality {
  std::string scene_id;
  std::string group;  ///< the group of its first tuple
  std::int64_t experts_flagged = 0;
  std::int64_t unsafe_fallbacks = 0;
  std::int64_t holds_rejected_by_blocked_lane = 0;
  std::vector<ExpertFailure> expert_failures;          ///< in add order
  std::map<std::string, FallbackFailure> fallback_failures;
  /// Ranking score: flagged experts + unsafe fallbacks.
  std::int64_t score() const { return experts_flagged + unsafe_fallbacks; }
};

/// The label-quality aggregate. Usage:
///   LabelQuality q;
///   for (each tuple) q.add(parse_tuple_line(line, file, n).value(), file);   // or q.add_line(...)
///   std::cout << q.to_text(10);  /  q.to_json(10)
/// `cfgen generate`'s summary can hold one and feed it each generated tuple's JSON with add_line.
class LabelQuality {
 public:
  /// Counts one tuple under `group` (e.g. its input file; "" for none) and in the totals.
  void add(const TupleRecord& t, const std::string& group = "");
  /// Parses one tuple line (parse_tuple_line, no digest or version requirement) and adds it. Returns the
  /// line's diagnostics (nothing is added then) or an empty vector.
  std::vector<Diagnostic> add_line(std::string_view json_line, const std::string& file, int line,
                                   const std::string& group = "");
  /// Adds everything `other` counted (groups and scenes merged by name).
  void merge(const LabelQuality& other);

  const QualityCounts& totals() const { return totals_; }
  const std::map<std::string, QualityCounts>& groups() const { return groups_; }
  /// Scenes with something to report, ranked: score descending, then holds rejected descending, then
  /// scene id ascending.
  std::vector<const SceneQuality*> worst_scenes() const;

  /// Text report: the totals, a per-rule table (experts flagged, unsafe fallbacks: count and share), a
  /// per-group table when there is more than one group or a named one, and the first `max_scenes`
  /// worst scenes (0 = all) with their rules and measured values.
  std::string to_text(std::size_t max_scenes = 10) const;
  /// One JSON object (fixed key order, shortest round-trip numbers, +infinity as null): the totals with
  /// rates, "expert_rules"/"fallback_rules" as {rule: {"tuples": n, "rate": r}}, "groups" {name: totals},
  /// "scenes_listed", "scenes_with_findings" and "worst_scenes" (the first `max_scenes`, 0 = all).
  std::string to_json(std::size_t max_scenes = 10) const;

 private:
  QualityCounts totals_;
  std::map<std::string, QualityCounts> groups_;
  std::set<std::string> scenes_;                              ///< scene ids seen
  std::set<std::pair<std::string, std::string>> group_scenes_;  ///< (group, scene id) seen
  std::set<std::string> flagged_scenes_;
  std::set<std::pair<std::string, std::string>> group_flagged_scenes_;
  std::map<std::string, SceneQuality> findings_;              ///< scene id -> what went wrong
};

}  // namespace cf::core
