# cf_core: instruction library, scene cues, activation, candidate planner, fallback, orchestration.
# Two source blocks, one per owner; add your files to your own block only.

# --- Instruction library (Table 2 classes, normalisation).
set(CF_CORE_LIBRARY_SOURCES
  src/instruction_library.cpp
  src/normalize.cpp
  src/action_labels.cpp
)

# --- Scene cues, activation, candidate planner, speed profiles, fallback (docs/planner.md).
set(CF_CORE_PLANNER_SOURCES
  src/scene_cues.cpp
  src/cues/cue_inputs.cpp
  src/cues/ego_lane.cpp
  src/cues/turns.cpp
  src/cues/lane_occupants.cpp
  src/cues/adjacent_lanes.cpp
  src/cues/stop_line.cpp
  src/cues/conflicts.cpp
  src/speed_profile.cpp
  src/planner.cpp
  src/candidate/base_path.cpp
  src/candidate/speed_laws.cpp
  src/candidate/lateral_plan.cpp
  src/fallback.cpp
  src/activation.cpp
)

# --- Orchestration (Algorithm 1 end to end): owned by the coordinator.
set(CF_CORE_GENERATE_SOURCES
  src/generate.cpp
  src/scene_limits.cpp
)

# --- Audit (tuple reading, label re-derivation, threshold sweep) and eval (IAC-F1): docs/audit-eval-render.md.
set(CF_CORE_AUDIT_SOURCES
  src/audit.cpp
  src/eval.cpp
  src/label_quality.cpp
)

add_library(cf_core ${CF_CORE_LIBRARY_SOURCES} ${CF_CORE_PLANNER_SOURCES} ${CF_CORE_GENERATE_SOURCES}
  ${CF_CORE_AUDIT_SOURCES})
add_library(cf::core ALIAS cf_core)
target_include_directories(cf_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
if(TARGET cf::rules)
  target_link_libraries(cf_core PUBLIC cf::rules cf::geometry cf::scene)
else()
  # cf_rules not configured yet (module in progress): its headers are still needed.
  target_include_directories(cf_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/rules/include>)
  target_link_libraries(cf_core PUBLIC cf::geometry cf::scene)
endif()
target_compile_features(cf_core PUBLIC cxx_std_20)
cf_set_warnings(cf_core)
# Audit/eval read tuple and prediction JSONL (nlohmann_json stays private).
target_link_libraries(cf_core PRIVATE nlohmann_json::nlohmann_json)
