#!/usr/bin/env bash
# The whole test suite: installs missing packages, builds, runs ctest (unit, property, end-to-end and
# benchmark smoke tests), then the reliability jobs of docs/reliability.md: every libFuzzer harness for a
# short fixed budget (scripts/fuzz.sh, CF_CI_FUZZ_SECONDS each, default 20) and the test suite under
# ASan + UBSan (scripts/sanitize.sh, CF_ASAN_SCOPE=unit: every library's unit and property tests; readers or all
# as in that script). CF_CI_FUZZ=0 / CF_CI_SANITIZE=0 leave those out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
# CF_CTEST_EXCLUDE_LABELS=LABEL leaves tests with a ctest label out (none by default; the label-quality goal of
# issue 16, label_quality_corpus, runs with the others since it is met).
exclude=${CF_CTEST_EXCLUDE_LABELS-}
ctest --test-dir build --output-on-failure -j2 ${exclude:+-LE "$exclude"}
if [ "${CF_CI_FUZZ:-1}" = 1 ]; then
  bash scripts/fuzz.sh "${CF_CI_FUZZ_SECONDS:-20}"
fi
if [ "${CF_CI_SANITIZE:-1}" = 1 ]; then
  CF_ASAN_SCOPE=${CF_ASAN_SCOPE:-unit} bash scripts/sanitize.sh
fi
