#!/usr/bin/env bash
# The whole test suite: installs missing packages, builds, runs ctest (unit, property, end-to-end and
# benchmark smoke tests).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
