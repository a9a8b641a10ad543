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
  test_scene_limits.cpp
)

# --- Invariance of labels under rigid motions of the scene (issue 16): its own executable, so that a ctest
# fixture can first synthesise SUMO scenes for it.
add_executable(test_invariance test_invariance.cpp)
target_link_libraries(test_invariance PRIVATE cf::core cf::io cf_test_support nlohmann_json::nlohmann_json)
cf_set_warnings(test_invariance)
set(CF_INVARIANCE_SCENES "${CMAKE_CURRENT_BINARY_DIR}/invariance_scenes")
add_test(NAME invariance_rigid_motion COMMAND test_invariance)
set_tests_properties(invariance_rigid_motion PROPERTIES ENVIRONMENT "CF_INVARIANCE_SCENE_DIR=${CF_INVARIANCE_SCENES}")
if(CF_WITH_SYNTH)
  add_test(NAME invariance_synth_scenes
    COMMAND ${CMAKE_COMMAND} -E env bash -c "rm -rf '${CF_INVARIANCE_SCENES}' && $<TARGET_FILE:cfgen> synth --net grid --seed 3 --scenes 3 -o '${CF_INVARIANCE_SCENES}/grid' && $<TARGET_FILE:cfgen> synth --net spider --seed 5 --scenes 3 -o '${CF_INVARIANCE_SCENES}/spider'")
  set_tests_properties(invariance_synth_scenes PROPERTIES FIXTURES_SETUP invariance_scenes)
  set_tests_properties(invariance_rigid_motion PROPERTIES FIXTURES_REQUIRED invariance_scenes)
endif()

add_executable(test_core ${CF_CORE_LIBRARY_TESTS} ${CF_CORE_PLANNER_TESTS} ${CF_CORE_AUDIT_TESTS} ${CF_CORE_GENERATE_TESTS})
target_link_libraries(test_core PRIVATE cf::core cf_test_support)
target_link_libraries(test_core PRIVATE cf::io)  # planner tests read examples/scenes
target_link_libraries(test_core PRIVATE nlohmann_json::nlohmann_json)  # audit/eval tests build tuple JSON
cf_set_warnings(test_core)
gtest_discover_tests(test_core)
