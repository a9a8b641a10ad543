set(CF_CLI_SOURCES
  src/main.cpp
  src/cmd_validate.cpp
  src/cmd_info.cpp
  src/cmd_audit.cpp
  src/cmd_eval.cpp
  src/cmd_render.cpp
  src/cmd_generate.cpp
  src/cmd_library.cpp
  src/cmd_normalize.cpp
  src/cmd_check.cpp
  src/cmd_map.cpp
  src/cmd_convert.cpp
  src/commonroad_info.cpp
)
if(TARGET cf::export)
  list(APPEND CF_CLI_SOURCES src/cmd_export.cpp src/cmd_shards.cpp)
endif()
if(TARGET cf::synth)
  list(APPEND CF_CLI_SOURCES src/cmd_synth.cpp)
endif()
add_executable(cfgen ${CF_CLI_SOURCES})
target_compile_definitions(cfgen PRIVATE CF_VERSION="${CF_VERSION}")
target_link_libraries(cfgen PRIVATE cf::io cf::scene Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(cfgen PRIVATE cf::core)
target_link_libraries(cfgen PRIVATE cf::rules)
target_link_libraries(cfgen PRIVATE cf::render)  # cmd_render, cmd_audit --render
if(TARGET cf::export)
  target_link_libraries(cfgen PRIVATE cf::export)  # cmd_export, cmd_shards
  target_compile_definitions(cfgen PRIVATE CF_HAVE_EXPORT=1)
endif()
if(TARGET cf::synth)
  target_link_libraries(cfgen PRIVATE cf::synth)  # cmd_synth
  target_compile_definitions(cfgen PRIVATE CF_HAVE_SYNTH=1)
endif()
cf_set_warnings(cfgen)
cf_use_mimalloc(cfgen)
cf_use_fast_once(cfgen)
