#!/usr/bin/env bash
# Runs the libFuzzer harnesses of fuzz/ (docs/reliability.md).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     default: 60 s, every harness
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
ALL=(fuzz_scene_json fuzz_trajectory_json fuzz_thresholds_json fuzz_tuple_jsonl fuzz_opendrive fuzz_bench2drive_frame)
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
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  "${LAUNCH[@]}" -DCF_BUILD_TESTS=OFF -DCF_BUILD_BENCHMARKS=OFF -DCF_WITH_SYNTH=OFF -DCF_WITH_EXPORT=OFF \
  -DCF_BUILD_FUZZERS=ON -DCMAKE_C_FLAGS="$SAN" -DCMAKE_CXX_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >"$B/configure.log" 2>&1 || { cat "$B/configure.log"; exit 1; }
cmake --build "$B" -j"${CF_FUZZ_JOBS:-2}" --target "${HARNESSES[@]}"

# seeds <harness>: files to copy into the corpus
seeds() {
  case $1 in
    fuzz_scene_json) ls examples/scenes/*.json tests/data/scenes/*.json tests/data/rules/*/*.json ;;
    fuzz_trajectory_json) ls tests/data/scenes/trajectory_ego.json; find tests/data -name '*traj*.json' ;;
    fuzz_thresholds_json) find tests/data -name '*thresholds*.json' ;;
    fuzz_tuple_jsonl) find tests/data -name '*.jsonl' ;;
    fuzz_opendrive) find tests/data -name '*.xodr' ;;
    fuzz_bench2drive_frame) find tests/data/bench2drive -path '*anno*' -name '*.json*' | sort | head -40 ;;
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
import json, re, sys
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
if schema:
    walk(json.load(open(schema)))
    out = ['"\\"%s\\""' % w.replace('\\', '\\\\').replace('"', '\\"') for w in sorted(words)]
    out += ['"{"', '"}"', '"["', '"]"', '":"', '","', '"null"', '"true"', '"false"', '"-1e308"', '"1e999"']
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
SUMMARY="$B/fuzz-summary.txt"
: >"$SUMMARY"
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
  "$B/fuzz/$h" "$C" -dict="$D" -max_total_time="$SECONDS_PER" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$F/" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  found=$(ls "$F" | wc -l)
  line="$h: ${execs} executions in ${SECONDS_PER} s, corpus $(ls "$C" | wc -l) files, findings $found (exit $rc)"
  echo "$line" | tee -a "$SUMMARY"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then status=1; tail -40 "$log"; fi
done
exit $status
