#!/usr/bin/env bash
# A one-node Slurm cluster on localhost runs a tiny sweep, and the same plan run locally
# gives the same report. Installs Debian's slurm-wlm and munge if missing (as root, or with
# sudo), starts munged, slurmctld and slurmd from a generated slurm.conf under a temp folder
# (proctrack/linuxproc, task/none: no systemd, no cgroups), submits `sacpid sweep PLAN --emit
# slurm` (2 configurations x 2 seeds of configs/fast.toml on path1, 3 episodes each, and a
# fixed-PID baseline), waits for the array, and checks that `sacpid sweep report` finds the
# four trained runs and that `sacpid sweep PLAN --jobs 2` gives the same table. The daemons
# are stopped by the PIDs in their pid files on every exit. Prints SKIP (exit 0) where the
# packages cannot be installed. Usage: bash scripts/slurm-check.sh (after cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
B=$root/target/release/sacpid
[ -x "$B" ] || { echo "slurm-check: build first (cargo build --release)"; exit 1; }
SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if ! $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge \
      >/dev/null 2>&1; then
    echo "slurm-check: SKIP: slurm-wlm and munge are not installed and cannot be installed here"
    exit 0
  fi
fi
PATH=$PATH:/usr/sbin
tmp=$(mktemp -d)
chmod 755 "$tmp"
stop() {
  local pids=() p
  for f in "$tmp"/slurmd.pid "$tmp"/slurmctld.pid "$tmp"/munged.pid; do
    [ -s "$f" ] && pids+=("$(cat "$f")")
  done
  for p in "${pids[@]}"; do $SUDO kill "$p" 2>/dev/null || true; done
  for _ in $(seq 1 20); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.5
  done
  for p in "${pids[@]}"; do $SUDO kill -9 "$p" 2>/dev/null || true; done
  $SUDO rm -rf "$tmp"
}
trap stop EXIT
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
mkdir -p "$tmp"/{state,spool,munge}
# munge: a fresh key, its own socket
dd if=/dev/urandom bs=1 count=1024 of="$tmp/munge/munge.key" 2>/dev/null
chmod 400 "$tmp/munge/munge.key"
sock=$tmp/munge/munge.socket
$SUDO munged --force --key-file="$tmp/munge/munge.key" --socket="$sock" \
  --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munge/seed"
conf=$tmp/slurm.conf
cat >"$conf" <<EOF
ClusterName=sacpidcheck
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$sock
CryptoType=crypto/munge
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf
$SUDO env SLURM_CONF="$conf" slurmctld -f "$conf"
$SUDO env SLURM_CONF="$conf" slurmd -f "$conf"
for _ in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed)' && break
  sleep 1
done
sinfo -h -o "%P %D %T %c" || { echo "slurm-check: the cluster did not start"; tail -5 "$tmp"/*.log; exit 1; }
plan=$tmp/plan.toml
cat >"$plan" <<EOF
name = "slurm-check"
config = "configs/fast.toml"
paths = "path1"
seeds = [1, 2]
episodes = 3
[grid]
"sac.anchor_weight" = [10.0, 30.0]
[eval]
paths = "path1"
episodes = 3
seed = 1
[[baseline]]
name = "pid-path1"
config = "configs/tuned/path1.toml"
[slurm]
cpus_per_task = 1
time = "00:10:00"
mem = "1G"
EOF
t0=$(date +%s)
"$B" sweep "$plan" --out "$tmp/slurm" --emit slurm -o "$tmp/job.sh" >/dev/null
jid=$(sbatch --parsable "$tmp/job.sh")
echo "slurm-check: submitted array job $jid"
for _ in $(seq 1 300); do
  [ -z "$(squeue -h -j "$jid" 2>/dev/null)" ] && break
  sleep 2
done
[ -z "$(squeue -h -j "$jid" 2>/dev/null)" ] || { echo "slurm-check: the array did not finish in 600 s"; exit 1; }
echo "slurm-check: array finished in $(( $(date +%s) - t0 )) s"
"$B" sweep "$plan" --out "$tmp/local" --jobs 2 2>/dev/null
report() {
  "$B" sweep report "$1" --json 2>"$tmp/report.err" || {
    echo "slurm-check: no report of $1:" >&2; cat "$tmp/report.err" >&2
    tail -n 5 "$tmp"/slurm/logs/task-*.out >&2 || true
    exit 1
  }
}
python3 - "$(report "$tmp/slurm")" "$(report "$tmp/local")" <<'PY'
import json, sys
slurm, local = (json.loads(a)["rows"] for a in sys.argv[1:3])
runs = sum(r["runs"] for r in slurm if not r["configuration"].startswith("pid"))
assert runs == 4, f"expected 4 finished runs on Slurm, found {runs}"
key = lambda r: (r["path"], r["configuration"], r["successes"], r["episodes"], round(r["x4_abs_mean"], 12))
assert sorted(map(key, slurm)) == sorted(map(key, local)), (slurm, local)
print(f"slurm-check: OK: {runs} runs finished on Slurm; the local --jobs 2 report is the same")
PY
