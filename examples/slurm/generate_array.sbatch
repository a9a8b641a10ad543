#!/bin/bash
# One `cfgen generate --format` worker per array task: task i labels only the scenes of shard i of
# NUM_SHARDS (scene-hash partition) and writes that shard directly; no intermediate tuple file.
# Submit (see README.md):  sbatch --array=0-$((NUM_SHARDS-1)) --export=ALL,NUM_SHARDS=64,SCENES=...,OUT=... generate_array.sbatch
# Bench2Drive clips instead of native scenes:  SCENES="--bench2drive /data/b2d/clips --map /data/maps/Town12.xodr"
#SBATCH --job-name=cfgen-generate
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=cfgen-generate-%A_%a.out
set -euo pipefail
: "${NUM_SHARDS:?set NUM_SHARDS (the total, also for resubmitted subsets)}"
: "${SCENES:?set SCENES (scene files or directories, or --bench2drive CLIP... --map TOWN.xodr)}"
: "${OUT:?set OUT (the shared output directory)}"
CFGEN="${CFGEN:-cfgen}"
FORMAT="${FORMAT:-internvl}"
JOBS="${SLURM_CPUS_PER_TASK:-1}"
# shellcheck disable=SC2086  # SCENES and EXTRA_ARGS are word lists on purpose
exec "$CFGEN" generate $SCENES -o "$OUT" --format "$FORMAT" --num-shards "$NUM_SHARDS" --jobs "$JOBS" -q ${EXTRA_ARGS:-}
# --shard-index comes from SLURM_ARRAY_TASK_ID; a shard whose manifest already verifies is skipped.
