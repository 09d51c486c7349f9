#!/usr/bin/env bash
# `crowdbench sweep --slurm 4 --submit --wait` on a single-node Slurm that this test starts (munged,
# slurmctld, slurmd in a temporary folder, on their own ports and socket) and stops: the four
# shards run as a job array, the merge runs after them, and its CSV is byte for byte the CSV of
# the same sweep run locally. Every run ran once (its log holds one start line).
# Needs root (slurmd starts jobs as their user) and Debian's slurm-wlm + munge (scripts/setup.sh);
# without them it reports itself skipped (exit 77).
#   usage: sweep_slurm_test.sh CROWDBENCH_BINARY
set -euo pipefail
binary=$(realpath "$1")
cd "$(dirname "$0")/../.."  # the scenarios' paths are from the repository root

if [ "$(id -u)" -ne 0 ] || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "skipped: needs root and slurm-wlm + munge (bash scripts/setup.sh installs them)"
  exit 77
fi

# Under the sanitizers (CI's third stage) the environment preloads ASan into every program:
# Slurm's and munge's own programs, not built with it, would report their leaks at exit. They
# run without the preload, and the programs that must inherit it (sbatch, which crowdbench
# starts, and the jobs' shells) without leak checks; crowdbench's leaks are checked by the
# other tests.
preload=${LD_PRELOAD:-}
unset LD_PRELOAD
if [ -n "$preload" ]; then export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"; fi
crowdbench() { LD_PRELOAD=$preload "$binary" "$@"; }

T=$(mktemp -d /tmp/crowdbench_slurm.XXXXXX)
chmod 755 "$T"
stop() {
  for p in "$T/slurmd.pid" "$T/slurmctld.pid" "$T/munge/munged.pid"; do
    [ -f "$p" ] && kill "$(cat "$p")" 2>/dev/null || true
  done
  sleep 1
  rm -rf "$T"
}
trap stop EXIT
fail() {
  echo "FAIL: $*"
  for f in "$T"/*.log "$T"/out/slurm/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done
  exit 1
}

host=$(hostname -s)
port=$((20000 + $$ % 20000))  # two of these tests at once do not share a controller
mkdir -p "$T/munge" "$T/state" "$T/spool"
chown munge:munge "$T/munge"
cat >"$T/slurm.conf" <<EOF
ClusterName=crowdbench_test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf
runuser -u munge -- /usr/sbin/munged --socket="$T/munge/munge.socket" --pid-file="$T/munge/munged.pid" \
  --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed" || fail "munged did not start"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -q idle || fail "the node did not come up"

# 3 sensor heights x 2 seeds = 6 runs of 4 frames of the default scenario.
cat >"$T/heights.yaml" <<EOF
name: slurm_heights
scenario: configs/default.yaml
seeds: [5, 6]
frames: 4
axes:
  - key: sensor.height_m
    values: [1.0, 1.3, 1.6]
EOF
crowdbench sweep "$T/heights.yaml" --out "$T/local" --jobs 2 >"$T/local.log" 2>&1 || fail "the local sweep failed"
crowdbench sweep "$T/heights.yaml" --out "$T/out" --slurm 4 --submit --wait >"$T/submit.log" 2>&1 ||
  fail "the Slurm sweep failed: $(tail -3 "$T/submit.log")"
cat "$T/submit.log"
grep -q "submitted the array as job" "$T/submit.log" || fail "no array job was submitted"
[ -f "$T/out/sweep.csv" ] || fail "the merge wrote no sweep.csv"
cmp "$T/local/sweep.csv" "$T/out/sweep.csv" || fail "the merged CSV differs from the local one"
cmp "$T/local/cells.csv" "$T/out/cells.csv" || fail "the merged cells.csv differs from the local one"
rows=$(($(wc -l <"$T/out/sweep.csv") - 1))
[ "$rows" -eq 6 ] || fail "sweep.csv has $rows rows, not 6"
for s in 1 2 3 4; do
  grep -q "ran [0-9]* of [0-9]* runs of shard $s/4" "$T/out/slurm/shard_$s.out" || fail "shard $s/4 did not run"
done
for log in "$T"/out/logs/*.log; do
  n=$(grep -c "^== crowdbench sweep: run " "$log")
  [ "$n" -eq 1 ] || fail "$(basename "$log") records $n starts"
done
echo "PASS: 4 shards on Slurm, merged: the same sweep.csv as the local run ($rows rows)"
