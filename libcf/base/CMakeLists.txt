# cf_base: header-only vocabulary shared by every module (poses, polygons, diagnostics, Result).
add_library(cf_base INTERFACE)
add_library(cf::base ALIAS cf_base)
target_include_directories(cf_base INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_base INTERFACE Eigen3::Eigen)
target_compile_features(cf_base INTERFACE cxx_std_20)
