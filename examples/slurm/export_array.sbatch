#!/bin/bash
# One `cfgen export` worker per array task: task i writes shard i of NUM_SHARDS (scene-hash partition).
# Submit (see README.md):  sbatch --array=0-$((NUM_SHARDS-1)) --export=ALL,NUM_SHARDS=64,TUPLES=...,OUT=... export_array.sbatch
# Resubmit failed shards only:  sbatch --array=3,17-18 ... (the same NUM_SHARDS: never rely on SLURM_ARRAY_TASK_COUNT)
#SBATCH --job-name=cfgen-export
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=cfgen-export-%A_%a.out
set -euo pipefail
: "${NUM_SHARDS:?set NUM_SHARDS (the total, also for resubmitted subsets)}"
: "${TUPLES:?set TUPLES (tuple .jsonl files or directories, space separated)}"
: "${OUT:?set OUT (the shared output directory)}"
CFGEN="${CFGEN:-cfgen}"
FORMAT="${FORMAT:-internvl}"
# shellcheck disable=SC2086  # TUPLES and EXTRA_ARGS are word lists on purpose
exec "$CFGEN" export $TUPLES -o "$OUT" --format "$FORMAT" --num-shards "$NUM_SHARDS" ${EXTRA_ARGS:-}
# --shard-index comes from SLURM_ARRAY_TASK_ID; a shard whose manifest already verifies is skipped.
