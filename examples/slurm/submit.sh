#!/bin/bash
# Submits the export array and the merge job gated on it (afterok). Usage:
#   NUM_SHARDS=64 TUPLES="tuples/" OUT=/shared/malt-b2d examples/slurm/submit.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
: "${NUM_SHARDS:?}" "${TUPLES:?}" "${OUT:?}"
ARRAY="${ARRAY:-0-$((NUM_SHARDS - 1))}"   # e.g. ARRAY=3,17-18 to redo the shards `cfgen shards verify` names
array_id=$(sbatch --parsable --array="$ARRAY" --export=ALL "$here/export_array.sbatch")
merge_id=$(sbatch --parsable --dependency=afterok:"$array_id" --kill-on-invalid-dep=yes --export=ALL "$here/merge.sbatch")
echo "export array: $array_id  merge: $merge_id"
