#!/usr/bin/env bash
# Configures and builds cfgen (Release) into ./build with -j2. CF_WITH_SYNTH=0 / CF_WITH_EXPORT=0 /
# CF_WITH_PYTHON=0 in the environment leave out SUMO synthesis / the learner exporters / the Python package
# (as in scripts/install-deps.sh). The Python package lands in build/python (PYTHONPATH=build/python).
# When ccache is installed it is used as the compiler launcher (optional; CI does not need it).
set -euo pipefail
cd "$(dirname "$0")/.."
onoff() { [ "${1:-1}" = 1 ] && echo ON || echo OFF; }
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCF_BUILD_TESTS=ON -DCF_BUILD_BENCHMARKS=ON \
  -DCF_WITH_SYNTH="$(onoff "${CF_WITH_SYNTH:-1}")" -DCF_WITH_EXPORT="$(onoff "${CF_WITH_EXPORT:-1}")" \
  -DCF_WITH_PYTHON="$(onoff "${CF_WITH_PYTHON:-1}")" \
  "${launcher[@]}" >/dev/null
cmake --build build -j2
