#!/bin/bash
# The examples/slurm scripts refuse a missing setting with its own message and a non-zero exit, before any
# cfgen or sbatch call (plain bash, no Slurm needed). Usage: test_slurm_scripts.sh REPO_DIR
set -uo pipefail
REPO="$1"
S="$REPO/examples/slurm"
fail() { echo "FAIL: $*"; exit 1; }
# expect_err "what" "message suffix" command...: exit code != 0 and stderr's last line ends with the message.
expect_err() {
  local what="$1" msg="$2"
  shift 2
  local err rc
  err=$(env -i PATH="$PATH" "$@" 2>&1 >/dev/null)
  rc=$?
  [ $rc -ne 0 ] || fail "$what: exit code 0"
  case "$(printf '%s\n' "$err" | tail -n 1)" in
    *": $msg") ;;
    *) fail "$what: expected '...: $msg', got '$err'" ;;
  esac
}
expect_err "generate array without NUM_SHARDS" "NUM_SHARDS: set NUM_SHARDS (the total, also for resubmitted subsets)" \
  bash "$S/generate_array.sbatch"
expect_err "generate array without SCENES" \
  "SCENES: set SCENES (scene files or directories, or --bench2drive CLIP... --map TOWN.xodr)" \
  env NUM_SHARDS=4 bash "$S/generate_array.sbatch"
expect_err "generate array without OUT" "OUT: set OUT (the shared output directory)" \
  env NUM_SHARDS=4 SCENES=x bash "$S/generate_array.sbatch"
expect_err "export array without TUPLES" "TUPLES: set TUPLES (tuple .jsonl files or directories, space separated)" \
  env NUM_SHARDS=4 bash "$S/export_array.sbatch"
expect_err "merge without OUT" "OUT: set OUT (the export directory)" bash "$S/merge.sbatch"
expect_err "submit without SCENES or TUPLES" "TUPLES: set SCENES or TUPLES" \
  env NUM_SHARDS=4 OUT=/tmp/x bash "$S/submit.sh"
echo "PASS: every script names the missing setting"
