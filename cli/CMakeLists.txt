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
  src/cmd_export.cpp
  src/cmd_shards.cpp
)
# While modules are being written concurrently, configure with the sources that exist (TEMPORARY: the
# coordinator replaces this with the plain list at integration).
set(_cf_cli_existing)
foreach(src ${CF_CLI_SOURCES})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${src}")
    list(APPEND _cf_cli_existing ${src})
  endif()
endforeach()
add_executable(cfgen ${_cf_cli_existing})
target_compile_definitions(cfgen PRIVATE CF_VERSION="${CF_VERSION}")
target_link_libraries(cfgen PRIVATE cf::io cf::scene Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(cfgen PRIVATE cf::core)
target_link_libraries(cfgen PRIVATE cf::rules)
target_link_libraries(cfgen PRIVATE cf::render)  # cmd_render, cmd_audit --render
target_link_libraries(cfgen PRIVATE cf::export)  # cmd_export, cmd_shards
cf_set_warnings(cfgen)
