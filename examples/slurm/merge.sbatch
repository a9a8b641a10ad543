#!/bin/bash
# Merge job: runs only when every array task succeeded (submit with --dependency=afterok:<array job id>).
# Verifies every shard against its manifest, then writes N.dataset.json and N.meta.json / N.wids.json / N.jsonl.
#SBATCH --job-name=cfgen-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=cfgen-merge-%j.out
set -euo pipefail
: "${OUT:?set OUT (the export directory)}"
CFGEN="${CFGEN:-cfgen}"
exec "$CFGEN" shards merge "$OUT" ${MERGE_ARGS:-}
