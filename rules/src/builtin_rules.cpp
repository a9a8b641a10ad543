// The one place that lists the built-in rules (explicit registration; see STYLE.md section 4).

#include "cf/rules/registry.hpp"

namespace cf::rules {

Registry builtin_rules(const Thresholds& t) {
  Registry r;
  r.add(make_clearance_rule(t.clearance));
  r.add(make_ttc_rule(t.ttc));
  r.add(make_follower_braking_rule(t.reactive));
  r.add(make_drivable_area_rule(t.drivable_area));
  r.add(make_solid_boundary_rule(t.solid_boundary));
  r.add(make_wrong_way_rule(t.wrong_way));
  r.add(make_stop_line_rule(t.stop_line));
  r.add(make_blocked_lane_rule(t.blocked_lane));
  r.add(make_pedestrian_conflict_rule(t.pedestrian_conflict));
  r.add(make_route_consistency_rule(t.route));
  r.add(make_kinematics_feasibility_rule(t.kinematics));
  r.add(make_kinematics_tracking_rule(t.tracking));
  r.add(make_comfort_rule(t.comfort));
  return r;
}

}  // namespace cf::rules
