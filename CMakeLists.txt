cmake_minimum_required(VERSION 3.20)
project(cfgen VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CF_BUILD_TESTS "Build the test suite" ON)
option(CF_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Order matters: Eigen first, or fcl's exported target lacks Eigen3::Eigen.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CLI11 2.0 REQUIRED CONFIG)
find_package(CGAL 5.0 REQUIRED)
find_package(fcl 0.7 REQUIRED CONFIG)
find_package(ccd REQUIRED CONFIG)
find_package(pugixml 1.11 REQUIRED CONFIG)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

include(cmake/warnings.cmake)

set(CF_VERSION "${PROJECT_VERSION}")

# Modules in dependency order (see ../shared/STYLE.md section 2).
foreach(dir libcf/base libcf/scene geometry rules scenario_io libcf/core libcf/synth libcf/export libcf/render cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

if(CF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(CF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
