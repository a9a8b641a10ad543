# test_render: cf_render (pixels compared at known world positions, never PNG bytes).
add_executable(test_render test_render.cpp)
target_link_libraries(test_render PRIVATE cf::render cf_test_support)
cf_set_warnings(test_render)
gtest_discover_tests(test_render)
