#pragma once
// cf::core::Generator — Algorithm 1 end to end for one scene: keep the expert (reference) tuple, activate
// counterfactual classes from the scene cues, build each candidate, roll it out and check it against every
// rule, and label it executable (candidate target, e* = 1) or not (fallback target, e* = 0).
//
// What is checked is exactly what is recorded: each candidate is reduced to its paper targets (8 path
// points, 8 speeds, plus the 8 headings) in the ego frame, converted back to the world frame and checked
// as the piecewise-linear trajectory through t0 and those 8 samples. `cfgen audit --scenes` can therefore
// reproduce every verdict from the tuple alone.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cf/core/planner.hpp"
#include "cf/core/scene_cues.hpp"
#include "cf/rules/engine.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core {

struct GeneratorOptions {
  rules::Thresholds thresholds;  ///< paper defaults
  PlannerOptions planner;
  CueOptions cues;
  /// Restrict counterfactual classes to these ids (empty = all 30). The reference tuple is always kept.
  std::set<std::string> classes;
  /// Instantiate every class of the library (within `classes`) whatever the cues say: dense counterfactuals
  /// (every scene gets all 30, most of them rejected), and the ~30-candidate workload of issue 4's speed goal.
  /// A class the cues would not activate records "forced: inactive: <why>" as its activation reason.
  bool all_classes = false;
  bool include_reference = true;
  std::string tool_version;      ///< recorded in every tuple
};

/// One generated tuple: its JSON line (no trailing newline) and what the summary counts.
struct GeneratedTuple {
  std::string json;
  std::string class_id;
  bool reference = false;
  bool forced = false;  ///< instantiated by `all_classes` although the cues do not activate the class
  bool executable = false;
  bool fallback_used = false;
  std::vector<std::string> failed_rules;  ///< rules that failed on the candidate (rule-name order)
  /// With fallback_used: the rules the fallback target fails (empty when the fallback is safe).
  std::vector<std::string> fallback_failed_rules;
};

/// All tuples of one scene, in a fixed order: reference first, then activated classes in library order.
struct SceneTuples {
  std::string scene_id;
  std::vector<GeneratedTuple> tuples;
  int activated = 0;          ///< counterfactual classes instantiated (activated, or forced by all_classes)
  bool fallback_executable = true;  ///< the kept fallback option passed its own checks ("fallback_safe")
  std::string fallback_failures;    ///< comma-separated failing rules of the fallback (empty when it passed)
  std::string fallback_option;      ///< the kept option (fallback.hpp), e.g. "nearest_safe_stop"
};

/// Thread-safe: `run` may be called concurrently on different scenes.
class Generator {
 public:
  explicit Generator(GeneratorOptions options);
  SceneTuples run(const scene::Scene& scene) const;
  const GeneratorOptions& options() const { return options_; }
  const std::string& thresholds_digest() const { return digest_; }

 private:
  GeneratorOptions options_;
  rules::RuleEngine engine_;
  std::string digest_;
};

/// Aggregate counts over many scenes (what `cfgen generate` prints and writes with --summary-json).
struct GenerateSummary {
  std::int64_t scenes_read = 0;
  std::int64_t scenes_skipped = 0;
  /// Scenes read but left to other workers (`generate --format` with a shard selection: not this shard).
  std::int64_t scenes_other_shards = 0;
  std::int64_t tuples = 0;
  std::int64_t reference_tuples = 0;
  std::int64_t forced_tuples = 0;  ///< counterfactuals whose class the cues did not activate (`all_classes`)
  std::int64_t executable = 0;
  std::int64_t fallback_failed_scenes = 0;
  std::int64_t experts_flagged = 0;           ///< reference tuples with at least one failing rule
  std::int64_t rejected_tuples = 0;           ///< non-executable tuples (they carry the fallback target)
  std::int64_t unsafe_fallback_tuples = 0;    ///< rejected tuples whose fallback target fails a rule
  std::map<std::string, std::int64_t> expert_rule_failures;    ///< reference tuples failing each rule
  std::map<std::string, std::int64_t> unsafe_fallback_rules;   ///< unsafe fallbacks (tuples) failing each rule
  std::map<std::string, std::int64_t> fallback_options_kept;   ///< scenes per kept fallback option
  std::map<std::string, std::int64_t> per_class;        ///< tuples per class id
  std::map<std::string, std::int64_t> per_class_exec;   ///< executable tuples per class id
  std::map<std::string, std::int64_t> rule_failures;    ///< candidates failing each rule
  std::map<std::string, std::int64_t> skipped_by_reason;

  void add(const SceneTuples& s);
  double executable_ratio() const { return tuples ? static_cast<double>(executable) / static_cast<double>(tuples) : 0.0; }
  std::string to_json() const;
};

/// Pose of `p` (world) in the frame of `origin` (x forward, y left).
Pose2 to_ego_frame(const Pose2& origin, const Pose2& p);
/// Inverse of to_ego_frame.
Pose2 to_world_frame(const Pose2& origin, const Pose2& p_ego);

/// The trajectory checked for a tuple: t0 = the ego reference pose/speed, then the 8 samples (ego frame)
/// converted back to the world frame. `yaw` in the ego frame.
scene::Trajectory checked_trajectory(const Pose2& ego_pose_t0, double ego_speed_t0,
                                     const std::array<Eigen::Vector2d, 8>& path_ego,
                                     const std::array<double, 8>& yaw_ego, const std::array<double, 8>& speed);

}  // namespace cf::core
