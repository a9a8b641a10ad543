# One test executable per module (tests/<module>/), registered with gtest_discover_tests.
set(CF_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(CF_REPO_DIR "${PROJECT_SOURCE_DIR}")
add_library(cf_test_support INTERFACE)
target_include_directories(cf_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(cf_test_support INTERFACE
  CF_TEST_DATA_DIR="${CF_TEST_DATA_DIR}" CF_REPO_DIR="${CF_REPO_DIR}"
  CF_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(cf_test_support INTERFACE GTest::gtest GTest::gtest_main)

set(CF_TEST_DIRS base scene track geometry io rules core cli render)
if(CF_WITH_SYNTH)
  list(APPEND CF_TEST_DIRS synth quality)
endif()
if(CF_WITH_EXPORT)
  list(APPEND CF_TEST_DIRS export)
endif()
foreach(dir ${CF_TEST_DIRS})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

# examples/slurm scripts name a missing setting before calling cfgen or sbatch (plain bash, no Slurm).
add_test(NAME slurm_scripts_missing_settings
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_scripts.sh ${PROJECT_SOURCE_DIR})
