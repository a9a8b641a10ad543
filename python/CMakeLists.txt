# The Python package `cfgen` (docs/python.md): a pybind11 extension `cfgen._cfgen` over cf_core / cf_rules /
# cf_io, plus pure-Python modules (cfgen/__init__.py, cfgen/torch.py) and type stubs. The build assembles
# the package in ${CMAKE_BINARY_DIR}/python/cfgen, so `PYTHONPATH=build/python python3 -c "import cfgen"`
# works right after scripts/build.sh; `cmake --install build --component python` copies it into the
# interpreter's site-packages (CF_PYTHON_INSTALL_DIR).

# The system interpreter (Debian's python3-numpy / python3-torch are installed for it), unless the user
# names another one with -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

# The libraries linked into the extension must be position independent (a shared object); only these
# targets change, executables keep their flags. Position-independent code makes every call to a function with
# default visibility interposable: the compiler may not inline it and the shared object calls it through its PLT,
# which cost the extension's checks about 4 % against the same code in an executable (docs/performance.md, "Sixth
# pass"). So the libraries' symbols are hidden (the extension exports only PyInit__cfgen) and not interposable.
# GCC 12 then inlines more of libstdc++'s string concatenation and warns -Wrestrict on it (a false positive of
# GCC 12's, its bug 105651), so that warning is off for these targets.
set(CF_PIC_FLAGS -fno-semantic-interposition $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
foreach(lib cf_base cf_scene cf_track cf_geometry cf_rules cf_io cf_core)
  if(TARGET ${lib})
    get_target_property(type ${lib} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON)
      target_compile_options(${lib} PRIVATE ${CF_PIC_FLAGS})
    endif()
  endif()
endforeach()

# C++ side of the package, without Python (benchmarked by bench_python_batch).
add_library(cf_python_core STATIC
  src/scene_handle.cpp
  src/batch_check.cpp
  src/reward.cpp
  src/scene_loading.cpp
)
add_library(cf::python_core ALIAS cf_python_core)
target_include_directories(cf_python_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(cf_python_core PUBLIC cf::core cf::rules cf::io cf::scene Threads::Threads)
target_compile_definitions(cf_python_core PUBLIC CF_VERSION="${CF_VERSION}")
set_target_properties(cf_python_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(cf_python_core PRIVATE ${CF_PIC_FLAGS})
cf_set_warnings(cf_python_core)

set(CF_PYTHON_DIR "${CMAKE_BINARY_DIR}/python")
pybind11_add_module(_cfgen MODULE NO_EXTRAS  # no LTO: the build machines are small
  src/module.cpp
  src/bind_scene.cpp
  src/bind_check.cpp
  src/bind_library.cpp
  src/bind_reward.cpp
)
target_link_libraries(_cfgen PRIVATE cf::python_core)
set_target_properties(_cfgen PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CF_PYTHON_DIR}/cfgen")
cf_set_warnings(_cfgen)

# Pure-Python files, copied next to the extension at build time (edits are picked up by the next build).
set(CF_PYTHON_FILES cfgen/__init__.py cfgen/__init__.pyi cfgen/torch.py cfgen/torch.pyi cfgen/_shards.py
  cfgen/py.typed)
set(CF_PYTHON_COPIED)
foreach(f ${CF_PYTHON_FILES})
  add_custom_command(OUTPUT "${CF_PYTHON_DIR}/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/${f}" "${CF_PYTHON_DIR}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${f}" COMMENT "python: ${f}" VERBATIM)
  list(APPEND CF_PYTHON_COPIED "${CF_PYTHON_DIR}/${f}")
endforeach()
add_custom_target(cfgen_python ALL DEPENDS ${CF_PYTHON_COPIED} _cfgen)

set(CF_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH "Where `cmake --install --component python` puts cfgen/")
install(DIRECTORY "${CF_PYTHON_DIR}/cfgen" DESTINATION "${CF_PYTHON_INSTALL_DIR}" COMPONENT python
  EXCLUDE_FROM_ALL PATTERN "__pycache__" EXCLUDE)

if(CF_BUILD_TESTS)
  # One ctest per test file (`ctest -R python` runs them all); run_pytest.py maps pytest's exit 5
  # ("no tests collected") to a failure so that a test file that silently collects nothing cannot pass.
  set(CF_PYTHON_TESTS test_library test_scene test_check test_generate test_reward test_dataset test_example)
  foreach(t ${CF_PYTHON_TESTS})
    add_test(NAME python_${t}
      COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py"
              "${CMAKE_CURRENT_SOURCE_DIR}/tests/${t}.py")
    set_tests_properties(python_${t} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CF_PYTHON_DIR};CFGEN_CLI=$<TARGET_FILE:cfgen>;CF_REPO_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
      LABELS python)
  endforeach()
endif()

if(CF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_python_batch bench/bench_python_batch.cpp)
  target_link_libraries(bench_python_batch PRIVATE cf::python_core benchmark::benchmark)
  target_include_directories(bench_python_batch PRIVATE "${PROJECT_SOURCE_DIR}/bench")
  add_test(NAME bench_python_batch_smoke COMMAND bench_python_batch --benchmark_min_time=0.01)
endif()
