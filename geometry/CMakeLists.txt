# cf_geometry: footprints, rollout, swept contact, clearance, drivable-area containment, Frenet frames.
# CGAL is confined to src/cgal_polygon.cpp (its headers cost ~45 s per translation unit).
add_library(cf_geometry
  src/box.cpp
  src/polygon.cpp
  src/cgal_polygon.cpp
  src/crossing.cpp
  src/drivable.cpp
  src/frenet.cpp
  src/interval.cpp
  src/line_gap.cpp
  src/obstacles.cpp
  src/track_ttc.cpp
  src/rollout.cpp
  src/segment_tree.cpp
  src/weld.cpp)
add_library(cf::geometry ALIAS cf_geometry)
target_include_directories(cf_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_geometry PUBLIC cf::base Eigen3::Eigen PRIVATE CGAL::CGAL fcl ccd)
target_compile_features(cf_geometry PUBLIC cxx_std_20)
cf_set_warnings(cf_geometry)
