#!/usr/bin/env bash
# Runs the libFuzzer harnesses of fuzz/ (docs/reliability.md).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     default: 60 s, every harness
#   CF_FUZZ_RUNS=N stops each harness after N executions (or the time, whichever comes first);
#   CF_FUZZ_NO_BUILD=1 runs already built harnesses (several fuzz.sh at once); CF_FUZZ_JOBS=N: build
#   parallelism (default 2); CF_CFGEN: a built cfgen for the map-cache seeds (default build/cli/cfgen; without
#   it that corpus starts empty). CI (scripts/test.sh) runs `scripts/fuzz.sh 20`.
# Installs clang + libFuzzer (Debian 12: clang-14, libclang-rt-14-dev) when missing, builds the harnesses in
# build-fuzz/ with -fsanitize=fuzzer-no-link,address,undefined on every library, seeds each corpus from
# tests/data and examples, builds a dictionary of the format's keywords (JSON Schema property names, XML
# element names of the seeds), runs each harness for the given time and prints executions and findings.
# Findings (crash-*, leak-*, timeout-*, oom-*) land in build-fuzz/findings/<harness>/.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_PER=${1:-60}
shift || true
ALL=(fuzz_scene_json fuzz_trajectory_json fuzz_thresholds_json fuzz_tuple_jsonl fuzz_opendrive fuzz_bench2drive_frame
     fuzz_bench2drive_gzip fuzz_commonroad fuzz_sumo_net fuzz_map_cache)
HARNESSES=("$@")
[ ${#HARNESSES[@]} -eq 0 ] && HARNESSES=("${ALL[@]}")

if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
  $SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi

B=$ROOT/build-fuzz
mkdir -p "$B"
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
LAUNCH=()
command -v ccache >/dev/null && LAUNCH=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ "${CF_FUZZ_NO_BUILD:-0}" != 1 ]; then
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  "${LAUNCH[@]}" -DCF_BUILD_TESTS=OFF -DCF_BUILD_BENCHMARKS=OFF -DCF_WITH_SYNTH=OFF -DCF_WITH_EXPORT=OFF \
  -DCF_WITH_PYTHON=OFF -DCF_BUILD_FUZZERS=ON -DCMAKE_C_FLAGS="$SAN" -DCMAKE_CXX_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >"$B/configure.log" 2>&1 || { cat "$B/configure.log"; exit 1; }
cmake --build "$B" -j"${CF_FUZZ_JOBS:-2}" --target "${HARNESSES[@]}"
fi

# Seeds that are made, not found: SUMO networks (netgenerate) and map caches (cfgen map info --cache).
GEN=$B/generated-seeds
mkdir -p "$GEN/sumo" "$GEN/cfmap" "$GEN/frames"
if command -v netgenerate >/dev/null && [ ! -e "$GEN/sumo/grid.net.xml" ]; then
  netgenerate --grid --grid.number=2 --grid.length=100 --default.lanenumber=2 --tls.guess -o "$GEN/sumo/grid.net.xml" >/dev/null 2>&1 || true
  netgenerate --spider --spider.arm-number=3 --spider.circle-number=1 -o "$GEN/sumo/spider.net.xml" >/dev/null 2>&1 || true
fi
CFGEN=${CF_CFGEN:-$ROOT/build/cli/cfgen}
if [ -x "$CFGEN" ] && [ -z "$(ls -A "$GEN/cfmap")" ]; then
  for x in tests/data/bench2drive/Town99.xodr tests/data/opendrive/geometries.xodr tests/data/opendrive/links.xodr; do
    "$CFGEN" map info "$x" --cache "$GEN/cfmap" >/dev/null 2>&1 || true
  done
fi
if [ -z "$(ls -A "$GEN/frames")" ]; then
  for f in $(find tests/data/bench2drive -path '*anno*' -name '*.json.gz' | sort | head -20); do
    gzip -dc "$f" >"$GEN/frames/$(basename "$(dirname "$(dirname "$f")")")_$(basename "$f" .gz)" 2>/dev/null || true
  done
fi

# seeds <harness>: files to copy into the corpus (tests/data/fuzz/<harness>/ holds the regression inputs of
# fixed findings; they are replayed by every run)
seeds() {
  ls tests/data/fuzz/"$1"/* 2>/dev/null || true
  case $1 in
    fuzz_scene_json) ls examples/scenes/*.json tests/data/scenes/*.json tests/data/rules/*/*.json ;;
    fuzz_trajectory_json) ls tests/data/scenes/trajectory_ego.json; find tests/data -name '*traj*.json' ;;
    fuzz_thresholds_json) find tests/data -name '*thresholds*.json' ;;
    fuzz_tuple_jsonl) find tests/data -name '*.jsonl' ;;
    fuzz_opendrive) find tests/data -name '*.xodr'; ls ../shared/data/esmini/resources/xodr/*.xodr ;;  # esmini: junctions, objects
    fuzz_bench2drive_frame) find tests/data/bench2drive -path '*anno*' -name '*.json*' | sort | head -40 ;;
    fuzz_bench2drive_gzip) ls "$GEN"/frames/* ;;
    fuzz_commonroad) ls tests/data/commonroad/*.xml ;;
    fuzz_sumo_net) ls "$GEN"/sumo/*.net.xml ;;
    fuzz_map_cache) ls "$GEN"/cfmap/*.cfmap ;;
  esac 2>/dev/null | sort -u
}
schema_of() {
  case $1 in
    fuzz_scene_json) echo schemas/scene.schema.json ;;
    fuzz_trajectory_json) echo schemas/trajectory.schema.json ;;
    fuzz_thresholds_json) echo schemas/thresholds.schema.json ;;
    fuzz_tuple_jsonl) echo schemas/tuple.schema.json ;;
  esac
}
# dictionary: JSON keys from the schema, or XML element/attribute names from the seeds
make_dict() {
  python3 - "$@" <<'PY'
import gzip, json, re, sys
h, schema, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
words = set()
def walk(o):
    if isinstance(o, dict):
        for k, v in o.items():
            if k == "properties" and isinstance(v, dict): words.update(v.keys())
            if k == "enum" and isinstance(v, list): words.update(x for x in v if isinstance(x, str))
            if k == "const" and isinstance(v, str): words.add(v)
            walk(v)
    elif isinstance(o, list):
        for x in o: walk(x)
def keys(o):
    if isinstance(o, dict):
        for k, v in o.items():
            words.add(k)
            keys(v)
    elif isinstance(o, list):
        for x in o: keys(x)
def quoted(w):
    return '"\\"%s\\""' % w.replace('\\', '\\\\').replace('"', '\\"')
JSON_TOKENS = ['"{"', '"}"', '"["', '"]"', '":"', '","', '"null"', '"true"', '"false"', '"NaN"', '"Infinity"',
               '"-1e308"', '"1e999"']
if schema:
    walk(json.load(open(schema)))
    out = [quoted(w) for w in sorted(words)] + JSON_TOKENS
elif h in ("fuzz_bench2drive_frame", "fuzz_bench2drive_gzip", "fuzz_map_cache"):
    # JSON without a schema: the keys of the seeds (a map cache: of its one-line JSON header)
    for s in seeds:
        try: t = open(s, "rb").read()
        except OSError: continue
        if t[:2] == b"\x1f\x8b":
            try: t = gzip.decompress(t)
            except Exception: continue
        if h == "fuzz_map_cache": t = t.split(b"\n", 1)[0]
        try: keys(json.loads(t.decode("utf-8", "replace")))
        except ValueError: pass
    out = [quoted(w) for w in sorted(words) if w.isprintable()] + JSON_TOKENS
else:
    for s in seeds:
        try: t = open(s, errors="replace").read()
        except OSError: continue
        words.update(re.findall(r"<([A-Za-z][A-Za-z0-9]*)", t))
        words.update(a + "=" for a in re.findall(r"\s([A-Za-z][A-Za-z0-9]*)=\"", t))
    out = ['"<%s"' % w if not w.endswith("=") else '"%s"' % w for w in sorted(words)]
    out += ['"/>"', '"</"', '"NaN"', '"1e9"', '"-0"']
print("\n".join(out))
PY
}

mkdir -p "$B/corpus" "$B/findings" "$B/dict"
SUMMARY="$B/fuzz-summary.txt"  # appended: one line per harness run
status=0
for h in "${HARNESSES[@]}"; do
  C=$B/corpus/$h F=$B/findings/$h D=$B/dict/$h.dict
  mkdir -p "$C" "$F"
  mapfile -t S < <(seeds "$h")
  [ ${#S[@]} -gt 0 ] && cp -n "${S[@]}" "$C"/ 2>/dev/null || true
  if [ "$h" = fuzz_thresholds_json ] && [ ! -e "$C/schema_defaults.json" ]; then
    # every default of the thresholds schema, as a thresholds file
    python3 - >"$C/schema_defaults.json" <<'PY'
import json
def build(o):
    if not isinstance(o, dict): return None
    if "default" in o: return o["default"]
    if o.get("type") == "object" and "properties" in o:
        return {k: b for k, b in ((k, build(v)) for k, v in o["properties"].items()) if b is not None}
    return None
print(json.dumps(build(json.load(open("schemas/thresholds.schema.json"))), indent=1))
PY
  fi
  [ -n "$(ls -A "$C")" ] || echo '{}' >"$C/empty.json"
  make_dict "$h" "$(schema_of "$h")" "${S[@]}" >"$D"
  log=$B/$h.log
  set +e
  "$B/fuzz/$h" "$C" -dict="$D" -max_total_time="$SECONDS_PER" ${CF_FUZZ_RUNS:+-runs=$CF_FUZZ_RUNS} -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$F/" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  found=$(ls "$F" | wc -l)
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | tail -1 | grep -o '[0-9]* second' | grep -o '[0-9]*' || echo "$SECONDS_PER")
  line="$(date -u +%FT%TZ) $h: ${execs} executions in ${secs:-$SECONDS_PER} s, corpus $(ls "$C" | wc -l) files, findings $found (exit $rc)"
  echo "$line" | tee -a "$SUMMARY"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then status=1; tail -40 "$log"; fi
done
exit $status
