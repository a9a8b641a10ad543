add_executable(cfgen
  src/main.cpp
  src/cmd_validate.cpp
  src/cmd_info.cpp
)
target_compile_definitions(cfgen PRIVATE CF_VERSION="${CF_VERSION}")
target_link_libraries(cfgen PRIVATE cf::io cf::scene CLI11::CLI11 nlohmann_json::nlohmann_json)
cf_set_warnings(cfgen)
