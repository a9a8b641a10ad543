#!/bin/bash
# CI test (ctest label "slurm"): a real single-node Slurm (munged, slurmctld, slurmd on localhost, scratch
# slurm.conf selected with SLURM_CONF, nothing under /etc/slurm touched) runs examples/slurm/ as a 4-task
# `cfgen generate --format internvl` array over the example scenes with task 2 made to fail once; the afterok merge must never run; `cfgen shards verify`
# must name --array=2; the resubmitted index and a second merge complete; the merged directory must equal a
# single-process run byte for byte. Every daemon this script starts is stopped by PID in an EXIT trap.
#
# Usage: test_slurm_export.sh CFGEN SCENES_DIR
# Exit 0 pass, 1 fail, 77 skipped (not root, or slurm/munge not installed: run scripts/install-deps.sh).
set -euo pipefail
CFGEN="$(readlink -f "$1")"
SCENES="$(readlink -f "$2")"
REPO="$(cd "$(dirname "$0")/../.." && pwd)"
NUM_SHARDS=4

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root (starts slurmctld/slurmd/munged)"
for b in /usr/sbin/slurmctld /usr/sbin/slurmd /usr/sbin/munged sbatch squeue sinfo scontrol runuser; do
  command -v "$b" >/dev/null 2>&1 || skip "$b not installed (packages slurmctld slurmd slurm-client munge)"
done
[ -r /etc/munge/munge.key ] || skip "/etc/munge/munge.key missing (the munge package's postinst creates it)"

D="$(mktemp -d /tmp/cf-slurm-test.XXXXXX)"
chmod 755 "$D"
mkdir -p "$D"/{state,spool,log,out}
started_munged=""
cleanup() {
  rc=$?
  set +e
  for p in "$D/slurmd.pid" "$D/slurmctld.pid"; do
    [ -s "$p" ] && kill "$(cat "$p")" 2>/dev/null
  done
  sleep 1
  for p in "$D/slurmd.pid" "$D/slurmctld.pid"; do
    [ -s "$p" ] && kill -9 "$(cat "$p")" 2>/dev/null
  done
  [ -n "$started_munged" ] && kill "$started_munged" 2>/dev/null
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    echo "---- logs (rc $rc) ----"
    tail -n 30 "$D"/log/*.log "$D"/out/* 2>/dev/null
  fi
  rm -rf "$D"
  exit $rc
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Two free local TCP ports, not fixed ones: another Slurm test on the machine (a second checkout's ctest) would
# hold them, our slurmctld would die on "Address already in use" and the jobs would go to the other cluster.
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done

mem_mb=$(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo)
real_mb=$(( mem_mb < 2000 ? mem_mb / 2 : 2000 ))
cat > "$D/slurm.conf" <<CONF
ClusterName=cfci
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
MailProg=/bin/true
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MaxArraySize=10001
MinJobAge=600
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$real_mb State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=60 State=UP
CONF
export SLURM_CONF="$D/slurm.conf"

# munged: reuse a running one (not ours to stop), else start one as the munge user.
if [ -s /run/munge/munged.pid ] && kill -0 "$(cat /run/munge/munged.pid)" 2>/dev/null; then
  echo "using the running munged (pid $(cat /run/munge/munged.pid))"
else
  install -d -o munge -g munge -m 755 /run/munge
  runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
  for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
  started_munged="$(cat /run/munge/munged.pid)"
fi
/usr/sbin/slurmctld || fail "slurmctld did not start"
/usr/sbin/slurmd -N localhost || fail "slurmd did not start"
timeout 30 bash -c 'until [ "$(sinfo -h -o %T 2>/dev/null)" = idle ]; do sleep 0.2; done' ||
  fail "the node did not become idle within 30 s (sinfo: $(sinfo -h -o %T 2>&1))"
# Both daemons must be ours and alive (sinfo would also answer from another cluster on the same port).
for p in "$D/slurmctld.pid" "$D/slurmd.pid"; do
  [ -s "$p" ] && kill -0 "$(cat "$p")" 2>/dev/null || fail "$(basename "$p" .pid) is not running (see its log below)"
done
echo "slurm up (ports $ctld_port/$slurmd_port): $(sinfo -h -o '%P %T %c')"

# The job: examples/slurm/generate_array.sbatch, with task 2 failing while FAIL_ONCE is set.
cat > "$D/job.sh" <<JOB
#!/bin/bash
if [ -n "\${FAIL_ONCE:-}" ] && [ "\$SLURM_ARRAY_TASK_ID" = 2 ]; then echo "task 2: injected failure"; exit 3; fi
exec bash "$REPO/examples/slurm/generate_array.sbatch"
JOB
common="NUM_SHARDS=$NUM_SHARDS,SCENES=$SCENES,OUT=$D/slurm,CFGEN=$CFGEN"

wait_gone() {  # job id: wait until it left the queue
  timeout 120 bash -c "while [ -n \"\$(squeue -h -j $1 2>/dev/null)\" ]; do sleep 0.5; done" || fail "job $1 still queued after 120 s"
}
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' '; }

a1=$(sbatch --parsable --array=0-3 -o "$D/out/export-%A_%a.txt" --export="ALL,$common,FAIL_ONCE=1" "$D/job.sh")
m1=$(sbatch --parsable --dependency=afterok:"$a1" --kill-on-invalid-dep=yes -o "$D/out/merge1-%j.txt" \
  --export="ALL,OUT=$D/slurm,CFGEN=$CFGEN" "$REPO/examples/slurm/merge.sbatch")
wait_gone "$a1"
wait_gone "$m1"
echo "array $a1: $(job_state "$a1")  merge $m1: $(job_state "$m1")"
[ "$(job_state "$m1")" = "CANCELLED " ] || fail "the merge job ran or was not cancelled after a failed task: $(job_state "$m1")"
scontrol show job "$m1" | grep -q DependencyNeverSatisfied || fail "merge cancelled for another reason"
[ ! -e "$D/slurm/cfgen.dataset.json" ] || fail "a dataset manifest exists although a shard failed"

set +e
verify_out=$("$CFGEN" shards verify "$D/slurm" 2>&1)
verify_rc=$?
set -e
echo "$verify_out"
[ $verify_rc -eq 1 ] || fail "shards verify returned $verify_rc with shard 2 missing"
echo "$verify_out" | grep -q -- "--array=2$" || fail "shards verify did not name --array=2"

a2=$(sbatch --parsable --array=2 -o "$D/out/export-%A_%a.txt" --export="ALL,$common" "$D/job.sh")
m2=$(sbatch --parsable --dependency=afterok:"$a2" --kill-on-invalid-dep=yes -o "$D/out/merge2-%j.txt" \
  --export="ALL,OUT=$D/slurm,CFGEN=$CFGEN" "$REPO/examples/slurm/merge.sbatch")
wait_gone "$a2"
wait_gone "$m2"
echo "array $a2: $(job_state "$a2")  merge $m2: $(job_state "$m2")"
[ "$(job_state "$m2")" = "COMPLETED " ] || fail "the merge after the resubmission did not complete: $(job_state "$m2")"
"$CFGEN" shards verify -q "$D/slurm" || fail "verify after the resubmission"

# Single-process reference: every shard written by one process, then merged.
"$CFGEN" generate "$SCENES" --format internvl -o "$D/single" --num-shards $NUM_SHARDS --no-env -q
"$CFGEN" shards merge -q "$D/single"
diff -r "$D/slurm" "$D/single" || fail "the Slurm run differs from the single-process run"
n=$(find "$D/slurm" -type f | wc -l)
echo "PASS: $n files identical (4-task Slurm array with one failed and resubmitted task vs single process)"
