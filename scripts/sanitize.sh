#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), in build-asan/
# (docs/reliability.md). GCC, RelWithDebInfo at -O1; UBSan does not recover (a finding fails the test).
#   scripts/sanitize.sh                    CF_ASAN_SCOPE=unit (the default, what CI runs): the unit and property
#                                          tests of every library (test_base, test_scene, test_io, test_geometry,
#                                          test_rules, test_core, test_export), instrumented with the libraries
#                                          they test: measured clean, ~2,300 s of CPU (build ~2,130 s, tests
#                                          ~170 s), about 22 min on an idle 2-core machine without ccache
#   CF_ASAN_SCOPE=readers scripts/sanitize.sh
#                                          test_base and test_io only (every reader and writer of scenario_io, the
#                                          map cache, the lane index): the quick check of a reader change
#   CF_ASAN_SCOPE=all scripts/sanitize.sh [CTEST_ARGS...]
#                                          the whole ctest suite, the cfgen binary the CLI tests run included
#                                          (not measured; about an hour on 2 cores: too long for CI's budget)
# Left out of `all` (named in docs/reliability.md): the Python package and its tests (an uninstrumented python3
# would need the ASan runtime preloaded), the benchmark smoke tests (speed programs), the Slurm test (label
# slurm), the label-quality corpus and its goal (label label-corpus) and the tests labelled asan-slow.
# Each test program's wall, user and system time is printed. CF_ASAN_JOBS=N: build parallelism (default 2).
# CF_WITH_SYNTH=0 / CF_WITH_EXPORT=0 as in scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
onoff() { [ "${1:-1}" = 1 ] && echo ON || echo OFF; }
B=build-asan
# -fno-sanitize=vptr: CGAL's arrangements (the drivable union, geometry/src/cgal_polygon.cpp) downcast the nodes of
# their in-place lists from a base type, which UBSan's vptr check reports inside CGAL's headers
# (Arrangement_2_iterators.h: "downcast of address ... which does not point to an object of type 'Face'").
SAN="-O1 -g -fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$SAN -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="$SAN -DNDEBUG" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCF_BUILD_TESTS=ON -DCF_BUILD_BENCHMARKS=OFF -DCF_WITH_PYTHON=OFF \
  -DCF_WITH_SYNTH="$(onoff "${CF_WITH_SYNTH:-1}")" -DCF_WITH_EXPORT="$(onoff "${CF_WITH_EXPORT:-1}")" \
  "${launcher[@]}" >/dev/null
scope=${CF_ASAN_SCOPE:-unit}
case "$scope" in
  readers) UNIT_TESTS=(base io) ;;
  unit) UNIT_TESTS=(base scene io geometry rules core export) ;;
  all) UNIT_TESTS=() ;;
  *) echo "sanitize.sh: CF_ASAN_SCOPE must be readers, unit or all, got '$scope'" >&2; exit 1 ;;
esac
if [ "$scope" != all ]; then
  targets=()
  for t in "${UNIT_TESTS[@]}"; do targets+=(--target "test_$t"); done
  cmake --build "$B" -j"${CF_ASAN_JOBS:-2}" "${targets[@]}"
else
  cmake --build "$B" -j"${CF_ASAN_JOBS:-2}"
fi
# abort_on_error: a finding kills the test; detect_leaks: LeakSanitizer at exit; suppressions only for
# third-party code (scripts/lsan.supp names each entry and why).
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
if [ "$scope" != all ]; then
  for t in "${UNIT_TESTS[@]}"; do
    [ -x "$B/tests/$t/test_$t" ] || continue  # test_export only with CF_WITH_EXPORT
    echo "sanitize.sh: test_$t"
    TIMEFORMAT="sanitize.sh: test_$t took %R s wall (user %U s, sys %S s)"
    time (cd "$B/tests/$t" && "./test_$t" --gtest_brief=1)
  done
  echo "sanitize.sh: ${UNIT_TESTS[*]/#/test_} passed under ASan+UBSan"
  exit 0
fi
exclude=${CF_ASAN_EXCLUDE_LABELS-slurm|label-corpus|asan-slow}
ctest --test-dir "$B" --output-on-failure -j2 ${exclude:+-LE "$exclude"} "$@"
