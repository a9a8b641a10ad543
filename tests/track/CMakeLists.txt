# test_track: the kinematic bicycle against closed-form motion, the tracker on feasible and infeasible requests.
add_executable(test_track test_bicycle.cpp test_tracker.cpp)
target_link_libraries(test_track PRIVATE cf::track cf_test_support)
cf_set_warnings(test_track)
gtest_discover_tests(test_track)
