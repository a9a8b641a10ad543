add_library(cf_scene src/scene.cpp src/convex_hull.cpp src/transform.cpp)
add_library(cf::scene ALIAS cf_scene)
target_include_directories(cf_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_scene PUBLIC cf::base Eigen3::Eigen)
cf_set_warnings(cf_scene)
