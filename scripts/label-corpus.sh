#!/usr/bin/env bash
# scripts/label-corpus.sh OUTDIR: the seeded label-quality corpus (issue 16, point 7; docs/label-quality.md).
#
# SUMO traffic (`cfgen synth`) on the grid and spider networks and on both esmini OpenDRIVE maps, several
# seeds, dense demand so that queues form at the lights, plus the Bench2Drive test clip; `cfgen generate`
# per network; `cfgen audit --quality` over all of it. Writes, under OUTDIR:
#   scenes/<network>/s<seed>/*.json   the synthesised scenes
#   tuples/<network>.jsonl            one tuple file per network (grid, spider, fabriksgatan, e6mini, bench2drive)
#   quality.json, quality.txt         the report (JSON, text; every scene with findings listed)
# Deterministic: the same build gives byte-identical files. Runs in about 2 minutes on one core (CI).
#
# Environment: CFGEN (default build/cli/cfgen), ESMINI_XODR (default ../shared/data/esmini/resources/xodr),
# LABEL_CORPUS_SEEDS, LABEL_CORPUS_SCENES (per network and seed), LABEL_CORPUS_DENSITY, LABEL_CORPUS_JOBS
# (generate worker threads; output is identical for any value). Exit: 0 ok, 1 usage or a failing step.
set -euo pipefail

if [[ $# -ne 1 || $1 == -h || $1 == --help ]]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -eq 1 && ( $1 == -h || $1 == --help ) ]] && exit 0
  exit 1
fi

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$1
CFGEN=${CFGEN:-$ROOT/build/cli/cfgen}
ESMINI_XODR=${ESMINI_XODR:-$ROOT/../shared/data/esmini/resources/xodr}
SEEDS=${LABEL_CORPUS_SEEDS:-"1 2 3 4"}
SCENES=${LABEL_CORPUS_SCENES:-8}
DENSITY=${LABEL_CORPUS_DENSITY:-3}
JOBS=${LABEL_CORPUS_JOBS:-1}
B2D=$ROOT/tests/data/bench2drive

die() { echo "label-corpus.sh: $*" >&2; exit 1; }
[[ -x $CFGEN ]] || die "no cfgen binary at $CFGEN (build first, or set CFGEN)"
for x in fabriksgatan e6mini; do [[ -f $ESMINI_XODR/$x.xodr ]] || die "missing $ESMINI_XODR/$x.xodr (set ESMINI_XODR)"; done

CFGEN=$(realpath "$CFGEN")  # the steps below run inside OUTDIR
ESMINI_XODR=$(realpath "$ESMINI_XODR")

# Only the directories this script owns are replaced.
mkdir -p "$OUT"
rm -rf "$OUT/scenes" "$OUT/tuples" "$OUT/quality.json" "$OUT/quality.txt"
mkdir -p "$OUT/scenes" "$OUT/tuples"
cd "$OUT"

# network name -> --net argument. Dense demand (vehicles, cyclists, pedestrians); decision times every 4 s
# from 40 s on, when the queues at the lights have formed.
declare -A NETS=([grid]=grid [spider]=spider [fabriksgatan]=$ESMINI_XODR/fabriksgatan.xodr
                 [e6mini]=$ESMINI_XODR/e6mini.xodr)
for name in grid spider fabriksgatan e6mini; do
  for seed in $SEEDS; do
    "$CFGEN" synth --net "${NETS[$name]}" --seed "$seed" --scenes "$SCENES" --density "$DENSITY" \
      --warmup 40 --interval 4 --egos-per-time 2 -o "scenes/$name/s$seed" -q
  done
  "$CFGEN" generate "scenes/$name" -o "tuples/$name.jsonl" --jobs "$JOBS" -q
done
"$CFGEN" generate --bench2drive "$B2D/Synthetic_Town99_Route7_Weather3" --map "$B2D/Town99.xodr" \
  -o tuples/bench2drive.jsonl --jobs "$JOBS" -q

files=(tuples/grid.jsonl tuples/spider.jsonl tuples/fabriksgatan.jsonl tuples/e6mini.jsonl tuples/bench2drive.jsonl)
"$CFGEN" audit --quality --json --max-listed 0 "${files[@]}" > quality.json.tmp
"$CFGEN" audit --quality --max-listed 0 "${files[@]}" > quality.txt.tmp
mv quality.json.tmp quality.json
mv quality.txt.tmp quality.txt
sed -n '1,4p' quality.txt
