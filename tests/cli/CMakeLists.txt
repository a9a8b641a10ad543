# test_cli: end-to-end tests that run the built `cfgen` binary and check its output and exit codes.
set(CF_CLI_TEST_SOURCES
  test_cmd_validate.cpp
  test_cmd_info.cpp
  test_cmd_generate.cpp
  test_cmd_generate_limits.cpp
  test_cmd_generate_inputs.cpp
  test_cmd_audit.cpp
  test_cmd_audit_quality.cpp
  test_cmd_eval.cpp
  test_cmd_check.cpp
  test_cmd_render.cpp
  test_cmd_commonroad.cpp
  test_writer_crash.cpp
)
add_executable(test_cli ${CF_CLI_TEST_SOURCES})
target_link_libraries(test_cli PRIVATE cf_test_support nlohmann_json::nlohmann_json)
# test_cmd_eval: instruction-side labels of the reference tuples (core::instruction_side_labels);
# test_cmd_render: decodes the PNGs cfgen writes with OpenCV itself.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_link_libraries(test_cli PRIVATE cf::core opencv_core opencv_imgcodecs)
target_include_directories(test_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_cli PRIVATE CF_CFGEN_BIN="$<TARGET_FILE:cfgen>")
# test_cmd_audit_quality runs the reference reading tests/quality/label_quality_reference.py (stdlib only).
target_compile_definitions(test_cli PRIVATE CF_PYTHON3="/usr/bin/python3")
add_dependencies(test_cli cfgen)
if(TARGET cf::export)
  target_compile_definitions(test_cli PRIVATE CF_TEST_HAVE_EXPORT=1)
endif()
if(TARGET cf::synth)  # the `cfgen synth` writer tests of test_writer_crash.cpp
  target_compile_definitions(test_cli PRIVATE CF_TEST_HAVE_SYNTH=1)
endif()
cf_set_warnings(test_cli)
gtest_discover_tests(test_cli)

# cli/runtime/fast_once.cpp (cmake/fast_once.cmake): std::call_once through the replacement pthread_once.
if(CF_FAST_ONCE_ACTIVE)
  add_executable(test_fast_once test_fast_once.cpp)
  cf_use_fast_once(test_fast_once)
  target_link_libraries(test_fast_once PRIVATE GTest::gtest_main Threads::Threads)
  cf_set_warnings(test_fast_once)
  gtest_discover_tests(test_fast_once DISCOVERY_TIMEOUT 60)
endif()
