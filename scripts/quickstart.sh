#!/usr/bin/env bash
# README command 1: install every dependency, build Release, and run cfgen's main job on the bundled examples.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/cli/cfgen validate examples/scenes
./build/cli/cfgen generate examples/scenes -o out/examples.jsonl --summary-json out/examples.summary.json
echo "tuples: out/examples.jsonl   summary: out/examples.summary.json"
if [ "${CF_WITH_PYTHON:-1}" = 1 ]; then  # the Python package (docs/python.md)
  PYTHONPATH=build/python /usr/bin/python3 -c "import cfgen; print('python: import cfgen', cfgen.__version__, '(PYTHONPATH=build/python)')"
fi
