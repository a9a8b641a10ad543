#pragma once
// The rule interface: one stateless Rule per check, a RuleResult per (rule, candidate).
// See docs/rules.md for the precise definition of every built-in rule.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cf/geometry/rollout.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/scene/scene.hpp"
#include "cf/track/tracker.hpp"

namespace cf::rules {

class SceneContext;
class AgentOverlay;

/// kWarn: an informative rule (comfort.nuplan unless comfort.blocking = 1) measured beyond its bound. It
/// never changes `executable`; the same measurement of a blocking rule is kFail.
enum class Verdict { kPass, kFail, kNotApplicable, kWarn };

/// "pass", "fail", "not_applicable", "warn" (stable; used in JSON and tables).
const char* to_string(Verdict v);

/// The outcome of one rule on one candidate.
struct RuleResult {
  std::string rule;                 ///< dotted rule name, e.g. "safety.clearance"
  Verdict verdict = Verdict::kNotApplicable;
  /// The quantity compared with `threshold`, in `unit`. May be +infinity (TTC with no predicted collision);
  /// JSON writes that as null.
  double measured = 0.0;
  double threshold = 0.0;
  std::string unit;                 ///< "m", "s", "m/s"
  /// First rollout time (us since t0) at which the rule is violated under the thresholds used; nullopt when
  /// it passes or does not apply.
  std::optional<std::int64_t> first_violation_us;
  std::vector<std::string> ids;     ///< agent / lane / boundary / stop-line ids involved, most relevant first
  std::string detail;               ///< short, deterministic explanation (or the error message)
  bool internal_error = false;      ///< the rule threw; the candidate is not executable and needs review
  /// Extra recorded measurements that `rederive` needs when one number is not enough (rule-specific, see
  /// docs/rules.md). traffic.blocked_lane: one (distance_ahead_m, lateral_clearance_m) pair per blocker
  /// ahead in the target lane, in any range.
  std::vector<std::pair<double, double>> evidence;
  /// safety.clearance: the first contact with an agent, classified as nuPlan classifies collisions.
  struct Contact {
    std::string agent_id;
    std::int64_t t_us = 0;
    std::string type;       ///< "stopped_ego", "stopped_track", "active_rear", "active_front", "active_lateral"
    bool reactive = false;  ///< the agent was a reactive follower (its motion differed from its log)
    bool at_fault = true;   ///< counted against the ego (always with reactive followers; see docs/rules.md)
  };
  std::vector<Contact> contacts;  ///< counted contact first, then ignored ones (logged agents' stopped-ego / rear contacts), at most one per agent
};

/// What the candidate intends to do, as far as the rules need to know.
struct CandidateIntent {
  std::optional<std::string> target_lane_id;  ///< lane the candidate moves into / ends in (lane changes)
  std::optional<std::string> route_lane_id;   ///< lane the route follows at t0, when known
  bool reverse_allowed = false;               ///< reversing is part of the instruction (informative)
};

/// Per-candidate memo of SceneContext::lanes_at at the rollout's dense state centres (several rules need
/// them). Filled lazily by `at`; one per check call (not thread-safe).
class StateLanes {
 public:
  StateLanes(const SceneContext& geo, const cf::geometry::Rollout& rollout);
  ~StateLanes();
  StateLanes(const StateLanes&) = delete;
  StateLanes& operator=(const StateLanes&) = delete;
  /// Exactly what geo.lanes_at(rollout.states[k].box.center) returns. The reference stays valid for the
  /// lifetime of this object.
  const std::vector<std::size_t>& at(std::size_t k) const;

 private:
  const SceneContext* geo_;
  const cf::geometry::Rollout* rollout_;
  /// Per-state lane lists: a per-thread pool reused from candidate to candidate (their capacity is kept, so
  /// a check allocates nothing here once warm), or own storage when the pool is already in use.
  std::vector<std::vector<std::size_t>>* lanes_;
  std::vector<std::vector<std::size_t>> own_;
  bool pooled_ = false;
  mutable std::vector<char> done_;
};

/// Everything a rule may read. All references outlive the check call.
struct CheckContext {
  const cf::scene::Scene& scene;
  const SceneContext& geo;                  ///< per-scene precomputed geometry
  const cf::geometry::Rollout& rollout;     ///< ego footprint rollout (dense states, t = 0..horizon)
  const cf::scene::Trajectory& trajectory;  ///< the candidate, reference point, t = 0..horizon
  const CandidateIntent& intent;
  const Thresholds& thresholds;
  /// Lanes at the dense state centres (memo shared by the rules of one check), or nullptr: then rules call
  /// geo.lanes_at themselves (same result).
  const StateLanes* state_lanes = nullptr;
  /// Reactive followers' tracks for this candidate (reactive.hpp), or nullptr: then every agent keeps its log.
  const AgentOverlay* overlay = nullptr;
  /// RuleEngine::check_tracked: the tracking of the requested trajectory, `trajectory` being its tracked motion;
  /// kinematics.tracking reports it instead of tracking `trajectory`. nullptr otherwise.
  const cf::track::TrackResult* tracking = nullptr;
};

/// A check. Stateless: `check` is const and thread-safe; it never reads files, prints or touches globals.
/// It may throw (bug or degenerate input); the engine turns that into an internal-error result.
class Rule {
 public:
  virtual ~Rule() = default;
  virtual std::string_view name() const = 0;
  virtual RuleResult check(const CheckContext& ctx) const = 0;
};

}  // namespace cf::rules
