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
