# cf_export: training shards for the learner (InternVL, WebDataset, LLaVA, JSONL), sharding, manifests,
# verify/merge (README.md, docs/export.md). OpenCV only for the optional Section 4.1 image preprocessing.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(cf_export
  src/sha256.cpp
  src/shard.cpp
  src/ustar.cpp
  src/preprocess.cpp
  src/exporter.cpp
  src/shards.cpp
)
add_library(cf::export ALIAS cf_export)
target_include_directories(cf_export PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cf_export PUBLIC cf::base
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(cf_export SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(cf_export PUBLIC cxx_std_20)
cf_set_warnings(cf_export)
