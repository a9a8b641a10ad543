#pragma once
// The explicit rule registry (no static self-registration) and the built-in rule factories.

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/thresholds.hpp"

namespace cf::rules {

/// Name-ordered set of rules. Copyable (rules are immutable and shared).
class Registry {
 public:
  /// Adds a rule. Throws std::invalid_argument on a duplicate or empty name (a programming error).
  void add(std::shared_ptr<const Rule> rule);
  bool contains(std::string_view name) const;
  std::size_t size() const { return rules_.size(); }
  /// Rules in name order (kept with the map: the engine walks it once per candidate, without copying).
  const std::vector<std::shared_ptr<const Rule>>& rules() const { return ordered_; }
  std::vector<std::string> names() const;
  /// The rules matching any of the selectors: a selector is an exact rule name ("traffic.stop_line") or a
  /// prefix ending in '.' ("safety."). A selector matching nothing is an error (Diagnostic with field
  /// "--rules" naming it). An empty selector list selects everything.
  cf::Result<Registry> select(const std::vector<std::string>& selectors) const;

 private:
  std::map<std::string, std::shared_ptr<const Rule>, std::less<>> rules_;
  std::vector<std::shared_ptr<const Rule>> ordered_;  // rules_'s values in name order
};

// Built-in rules (one file each in rules/src/). The config they are made with is only used for
// documentation (`threshold` is always read from the CheckContext), so the same rule objects work with any
// thresholds.
std::shared_ptr<const Rule> make_clearance_rule(const ClearanceConfig& c);
std::shared_ptr<const Rule> make_ttc_rule(const TtcConfig& c);
std::shared_ptr<const Rule> make_drivable_area_rule(const DrivableAreaConfig& c);
std::shared_ptr<const Rule> make_solid_boundary_rule(const SolidBoundaryConfig& c);
std::shared_ptr<const Rule> make_wrong_way_rule(const WrongWayConfig& c);
std::shared_ptr<const Rule> make_stop_line_rule(const StopLineConfig& c);
std::shared_ptr<const Rule> make_blocked_lane_rule(const BlockedLaneConfig& c);
std::shared_ptr<const Rule> make_pedestrian_conflict_rule(const PedestrianConflictConfig& c);
std::shared_ptr<const Rule> make_route_consistency_rule(const RouteConfig& c);
std::shared_ptr<const Rule> make_follower_braking_rule(const ReactiveConfig& c);
std::shared_ptr<const Rule> make_kinematics_feasibility_rule(const KinematicsConfig& c);
std::shared_ptr<const Rule> make_comfort_rule(const ComfortConfig& c);
std::shared_ptr<const Rule> make_kinematics_tracking_rule(const TrackingConfig& c);

/// All twelve built-in rules (the paper's checks, route.consistency, safety.follower_braking,
/// kinematics.feasibility and the informative comfort.nuplan).
Registry builtin_rules(const Thresholds& t);

}  // namespace cf::rules
