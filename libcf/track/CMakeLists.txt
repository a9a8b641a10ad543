# cf_track: the embedded tracker (kinematic bicycle + LQR/PI tracking controller, docs/planner.md "The embedded
# tracker"). Depends on cf_scene only (no CGAL, no rules): cf_rules uses it for kinematics.tracking.
add_library(cf_track src/bicycle.cpp src/tracker.cpp)
add_library(cf::track ALIAS cf_track)
target_include_directories(cf_track PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_track PUBLIC cf::scene cf::base Eigen3::Eigen)
target_compile_features(cf_track PUBLIC cxx_std_20)
cf_set_warnings(cf_track)
