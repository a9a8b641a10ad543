# test_io: one executable for the cf_io module. Each reader adds its test files to this list.
set(CF_IO_TEST_SOURCES
  test_json_locator.cpp
  test_native_scene.cpp
  test_native_map.cpp
  test_native_trajectory.cpp
  test_example_scenes.cpp
  test_opendrive.cpp
  test_opendrive_lookup.cpp
  test_opendrive_cache.cpp
  test_opendrive_sampling.cpp
  test_bench2drive_frame.cpp
  test_bench2drive.cpp
  test_commonroad.cpp
)
add_executable(test_io ${CF_IO_TEST_SOURCES})
target_link_libraries(test_io PRIVATE cf::io cf::scene cf_test_support nlohmann_json::nlohmann_json)
cf_set_warnings(test_io)
gtest_discover_tests(test_io)
