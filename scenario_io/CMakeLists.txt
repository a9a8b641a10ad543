# cf_io: readers and writers (native JSON scenes/trajectories, OpenDRIVE, Bench2Drive, ...). Depends only on
# cf_scene; parsers stay PRIVATE. Each reader keeps its own source list below.
set(CF_IO_NATIVE_SOURCES
  src/json_locator.cpp
  src/native_file.cpp
  src/native_json.cpp
  src/native_map.cpp
  src/native_scene_reader.cpp
  src/native_scene_writer.cpp
  src/native_trajectory.cpp
)
set(CF_IO_OPENDRIVE_SOURCES
  src/opendrive_geometry.cpp
  src/opendrive_parse.cpp
  src/opendrive_convert.cpp
  src/opendrive_lookup.cpp
  src/opendrive_cache.cpp
)
set(CF_IO_BENCH2DRIVE_SOURCES
  src/bench2drive_frame.cpp
  src/bench2drive_clip.cpp
  src/bench2drive_routes.cpp
)
set(CF_IO_COMMONROAD_SOURCES
  src/commonroad_parse.cpp
  src/commonroad_lanelets.cpp
  src/commonroad_obstacles.cpp
  src/commonroad_traffic.cpp
  src/commonroad_map.cpp
  src/commonroad_convert.cpp
)
add_library(cf_io ${CF_IO_NATIVE_SOURCES} ${CF_IO_OPENDRIVE_SOURCES} ${CF_IO_BENCH2DRIVE_SOURCES}
  ${CF_IO_COMMONROAD_SOURCES} src/io_version.cpp)
add_library(cf::io ALIAS cf_io)
target_include_directories(cf_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cf_io PUBLIC cf::scene PRIVATE nlohmann_json::nlohmann_json pugixml::pugixml ZLIB::ZLIB)
cf_set_warnings(cf_io)
