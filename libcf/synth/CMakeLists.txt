# cf_synth: SUMO scene synthesis (README.md, docs/sumo.md). The ONLY target that links SUMO (libsumo, PRIVATE).
find_package(SUMO REQUIRED)
add_library(cf_synth
  src/synth.cpp
  src/probe.cpp
  src/sumo_net.cpp
  src/map_builder.cpp
  src/process.cpp
  src/xodr_marks.cpp
)
add_library(cf::synth ALIAS cf_synth)
target_include_directories(cf_synth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cf_synth PUBLIC cf::scene PRIVATE cf::io SUMO::libsumocpp pugixml::pugixml)  # cf::io: road marks of .xodr imports
target_compile_features(cf_synth PUBLIC cxx_std_20)
cf_set_warnings(cf_synth)
