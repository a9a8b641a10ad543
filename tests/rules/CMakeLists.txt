add_executable(test_rules
  test_thresholds.cpp
  test_registry.cpp
  test_engine.cpp
  test_rule_cases.cpp
  test_reactive.cpp
  test_kinematics.cpp
  test_ttc_rule.cpp
  test_scene_context.cpp
)
target_link_libraries(test_rules PRIVATE cf::rules cf::io nlohmann_json::nlohmann_json cf_test_support)
gtest_discover_tests(test_rules)
