# test_synth: cf_synth with real SUMO (netgenerate, randomTrips.py, libsumo); no mocks.
add_executable(test_synth test_synth.cpp)
target_link_libraries(test_synth PRIVATE cf::synth cf::core cf::io cf_test_support nlohmann_json::nlohmann_json)
cf_set_warnings(test_synth)
gtest_discover_tests(test_synth DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# `cfgen synth` through the built binary.
add_executable(test_cmd_synth test_cmd_synth.cpp)
target_link_libraries(test_cmd_synth PRIVATE cf_test_support nlohmann_json::nlohmann_json)
target_compile_definitions(test_cmd_synth PRIVATE CF_CFGEN_BIN="$<TARGET_FILE:cfgen>")
add_dependencies(test_cmd_synth cfgen)
cf_set_warnings(test_cmd_synth)
gtest_discover_tests(test_cmd_synth DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
