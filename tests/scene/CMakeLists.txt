add_executable(test_scene test_scene.cpp test_convex_hull.cpp)
target_link_libraries(test_scene PRIVATE cf::scene cf_test_support)
gtest_discover_tests(test_scene)
