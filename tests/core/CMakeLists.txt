# test_core: one executable for cf_core. Two source blocks, one per owner; add your files to your own block only.

# --- Instruction library, normalisation, action labels.
set(CF_CORE_LIBRARY_TESTS
  test_instruction_library.cpp
  test_normalize.cpp
  test_action_labels.cpp
)

# --- Scene cues, activation, candidate planner, speed profiles, fallback.
set(CF_CORE_PLANNER_TESTS
  test_scene_cues.cpp
  test_scene_cues_topology.cpp
  test_activation.cpp
  test_planner.cpp
  test_fallback.cpp
)

# --- Audit (tuple reading, re-derivation, sweep) and eval (IAC-F1, acceptance, coverage).
set(CF_CORE_AUDIT_TESTS
  test_audit.cpp
  test_eval.cpp
  test_label_quality.cpp
)

# --- Generator (Algorithm 1 end to end on examples/scenes, golden file).
set(CF_CORE_GENERATE_TESTS
  test_generate.cpp
)

add_executable(test_core ${CF_CORE_LIBRARY_TESTS} ${CF_CORE_PLANNER_TESTS} ${CF_CORE_AUDIT_TESTS} ${CF_CORE_GENERATE_TESTS})
target_link_libraries(test_core PRIVATE cf::core cf_test_support)
target_link_libraries(test_core PRIVATE cf::io)  # planner tests read examples/scenes
target_link_libraries(test_core PRIVATE nlohmann_json::nlohmann_json)  # audit/eval tests build tuple JSON
cf_set_warnings(test_core)
gtest_discover_tests(test_core)
