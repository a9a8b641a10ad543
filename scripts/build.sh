#!/usr/bin/env bash
# Configures and builds cfgen (Release) into ./build with -j2.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCF_BUILD_TESTS=ON -DCF_BUILD_BENCHMARKS=ON >/dev/null
cmake --build build -j2
