# test_export: cf_export unit and golden tests; the Slurm end-to-end test (label "slurm") lives in ../slurm.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(test_export
  test_sha256.cpp
  test_shard.cpp
  test_ustar.cpp
  test_exporter.cpp
  test_shards.cpp
  test_shards_corruption.cpp
  test_preprocess.cpp
)
target_link_libraries(test_export PRIVATE cf::export cf_test_support nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(test_export SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_export PRIVATE CF_PYTHON3="/usr/bin/python3"
  CF_EXPORT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
cf_set_warnings(test_export)
gtest_discover_tests(test_export)

# Real single-node Slurm (slurmctld, slurmd, munge) running a 4-task `cfgen generate --format` array over
# the example scenes.
if(TARGET cfgen)
  add_test(NAME slurm_export_array
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/test_slurm_export.sh $<TARGET_FILE:cfgen>
            ${PROJECT_SOURCE_DIR}/examples/scenes)
  set_tests_properties(slurm_export_array PROPERTIES LABELS slurm TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
