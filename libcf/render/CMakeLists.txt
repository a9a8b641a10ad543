# cf_render: bird's-eye-view rendering of scenes and tuples (README.md). The only user of OpenCV, linked PRIVATE.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(cf_render
  src/render.cpp
)
add_library(cf::render ALIAS cf_render)
target_include_directories(cf_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_render PUBLIC cf::scene PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(cf_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(cf_render PUBLIC cxx_std_20)
cf_set_warnings(cf_render)
