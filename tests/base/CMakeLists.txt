add_executable(test_base test_ordered_parallel.cpp test_atomic_file.cpp test_diagnostic.cpp test_output_lock.cpp
  test_polygon_cache.cpp test_format.cpp)
target_link_libraries(test_base PRIVATE cf::base cf_test_support Threads::Threads)
gtest_discover_tests(test_base)
