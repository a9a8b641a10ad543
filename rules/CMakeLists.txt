# cf_rules: rule interface, registry, thresholds, one file per rule (see README.md).
add_library(cf_rules
  src/thresholds.cpp
  src/sha256.cpp
  src/results_json.cpp
  src/scene_context.cpp
  src/reactive.cpp
  src/registry.cpp
  src/builtin_rules.cpp
  src/engine.cpp
  src/clearance_rule.cpp
  src/ttc_rule.cpp
  src/follower_braking_rule.cpp
  src/drivable_area_rule.cpp
  src/solid_boundary_rule.cpp
  src/wrong_way_rule.cpp
  src/stop_line_rule.cpp
  src/blocked_lane_rule.cpp
  src/pedestrian_conflict_rule.cpp
  src/route_consistency_rule.cpp
  src/kinematics_feasibility_rule.cpp
  src/kinematics_tracking_rule.cpp
  src/comfort_rule.cpp
)
add_library(cf::rules ALIAS cf_rules)
target_include_directories(cf_rules PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cf_rules PUBLIC cf::geometry cf::scene cf::track PRIVATE nlohmann_json::nlohmann_json)
cf_set_warnings(cf_rules)
