# FCL is linked here only as an independent oracle for box-box distance and collision.
add_executable(test_geometry
  test_box.cpp
  test_crossing.cpp
  test_drivable.cpp
  test_frenet.cpp
  test_line_gap.cpp
  test_obstacles.cpp
  test_polygon.cpp
  test_rollout.cpp
  test_segment_tree.cpp
  test_union.cpp)
target_link_libraries(test_geometry PRIVATE cf::geometry cf_test_support fcl)
# The crossing test compares against a reference built from the private sweep primitives.
target_include_directories(test_geometry PRIVATE ${PROJECT_SOURCE_DIR}/geometry/src)
gtest_discover_tests(test_geometry)
