# The allocator of cfgen's programs. CF_WITH_MIMALLOC (default ON) links the executables that label scenes
# (cfgen, the Google Benchmark programs) against Debian's mimalloc (libmimalloc-dev), whose shared library
# replaces malloc/free/new/delete for the whole process. It changes no result (the program is deterministic
# and never depends on addresses): it makes allocation-heavy code faster, above all CGAL's Boolean union of a
# scene's drivable polygons (lazy-exact number and arrangement nodes: about a third of the union's time was
# glibc's malloc/free) and JSON parsing (docs/performance.md, "Shared maps and SUMO throughput").
# Left out under sanitizers (ASan/UBSan and libFuzzer bring their own allocator), and for libraries and the
# Python module (an extension loaded into python3 must not replace the interpreter's allocator).
option(CF_WITH_MIMALLOC "Link cfgen and the benchmarks against mimalloc (libmimalloc-dev)" ON)

set(CF_MIMALLOC_ACTIVE OFF)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _cf_bt)
if(CF_WITH_MIMALLOC)
  if("${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cf_bt}}" MATCHES "-fsanitize")
    message(STATUS "cfgen: sanitizer build, mimalloc left out")
  else()
    find_package(mimalloc 2.0 CONFIG)
    if(NOT TARGET mimalloc)
      message(FATAL_ERROR "CF_WITH_MIMALLOC=ON needs libmimalloc-dev (scripts/install-deps.sh), or configure with -DCF_WITH_MIMALLOC=OFF")
    endif()
    set(CF_MIMALLOC_ACTIVE ON)
  endif()
endif()

# cf_use_mimalloc(target): link an executable against mimalloc when CF_WITH_MIMALLOC is active. The dynamic
# linker binds malloc to the first loaded object defining it; libc is always linked last, so mimalloc wins.
function(cf_use_mimalloc target)
  if(CF_MIMALLOC_ACTIVE)
    target_link_libraries(${target} PRIVATE mimalloc)
  endif()
endfunction()
