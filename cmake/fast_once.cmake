# cf_use_fast_once(target): link an executable with cli/runtime/fast_once.cpp, a pthread_once that calls futex_wake
# only when a thread waits (glibc 2.36 calls it after every first initialisation; CGAL's lazy exact numbers run
# each exact evaluation under std::call_once = pthread_once: about 9 % of `cfgen generate` on distinct SUMO crops).
# The executable's definition replaces libc's for the whole process. CF_WITH_FAST_ONCE=OFF keeps glibc's; left out
# under sanitizers, and never linked into the libraries or the Python extension. Results are the same byte for byte.
option(CF_WITH_FAST_ONCE "Link cfgen and the benchmarks with a pthread_once that wakes only waiting threads" ON)
set(CF_FAST_ONCE_ACTIVE OFF)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _cf_once_bt)
if(CF_WITH_FAST_ONCE AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND
   NOT "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cf_once_bt}}" MATCHES "-fsanitize")
  set(CF_FAST_ONCE_ACTIVE ON)
  add_library(cf_fast_once OBJECT "${CMAKE_CURRENT_LIST_DIR}/../cli/runtime/fast_once.cpp")
endif()

function(cf_use_fast_once target)
  if(CF_FAST_ONCE_ACTIVE)
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:cf_fast_once>)
  endif()
endfunction()
