#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), in build-asan/
# (docs/reliability.md). GCC, RelWithDebInfo at -O1, every library, test and the cfgen binary the CLI tests
# run instrumented; UBSan does not recover (a finding fails the test).
#   scripts/sanitize.sh [CTEST_ARGS...]     e.g. scripts/sanitize.sh -R WriterCrash
# Left out (named in docs/reliability.md): the Python package and its tests (an uninstrumented python3 would
# need the ASan runtime preloaded), the benchmark smoke tests (speed programs), the Slurm test (label slurm),
# the label-quality goal (label quality-goal, as in scripts/test.sh) and the tests labelled asan-slow.
# CF_ASAN_JOBS=N: build parallelism (default 2). CF_WITH_SYNTH=0 / CF_WITH_EXPORT=0 as in scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
onoff() { [ "${1:-1}" = 1 ] && echo ON || echo OFF; }
B=build-asan
SAN="-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$SAN -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="$SAN -DNDEBUG" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCF_BUILD_TESTS=ON -DCF_BUILD_BENCHMARKS=OFF -DCF_WITH_PYTHON=OFF \
  -DCF_WITH_SYNTH="$(onoff "${CF_WITH_SYNTH:-1}")" -DCF_WITH_EXPORT="$(onoff "${CF_WITH_EXPORT:-1}")" \
  "${launcher[@]}" >/dev/null
cmake --build "$B" -j"${CF_ASAN_JOBS:-2}"
# abort_on_error: a finding kills the test; detect_leaks: LeakSanitizer at exit; suppressions only for
# third-party code (scripts/lsan.supp names each entry and why).
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
exclude=${CF_ASAN_EXCLUDE_LABELS-slurm|quality-goal|asan-slow}
ctest --test-dir "$B" --output-on-failure -j2 ${exclude:+-LE "$exclude"} "$@"
