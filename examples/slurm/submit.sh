#!/bin/bash
# Submits the worker array and the merge job gated on it (afterok). Usage:
#   NUM_SHARDS=64 SCENES="scenes/" OUT=/shared/malt-b2d examples/slurm/submit.sh        # generate --format
#   NUM_SHARDS=64 TUPLES="tuples/" OUT=/shared/malt-b2d examples/slurm/submit.sh        # export existing tuples
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
: "${NUM_SHARDS:?}" "${OUT:?}"
if [ -n "${SCENES:-}" ]; then worker="$here/generate_array.sbatch"; else : "${TUPLES:?set SCENES or TUPLES}"; worker="$here/export_array.sbatch"; fi
ARRAY="${ARRAY:-0-$((NUM_SHARDS - 1))}"   # e.g. ARRAY=3,17-18 to redo the shards `cfgen shards verify` names
array_id=$(sbatch --parsable --array="$ARRAY" --export=ALL "$worker")
merge_id=$(sbatch --parsable --dependency=afterok:"$array_id" --kill-on-invalid-dep=yes --export=ALL "$here/merge.sbatch")
echo "$(basename "$worker" .sbatch): $array_id  merge: $merge_id"
