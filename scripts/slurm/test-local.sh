#!/usr/bin/env bash
# Tests the Slurm recipe for real on this machine (what .ci/run calls):
#
#   bash scripts/slurm/test-local.sh [HARNESS_BINARY]
#
# 1. Installs Debian's slurm-wlm and munge with apt-get where missing (needs
#    root; without root and without Slurm it says SKIPPED and exits 0).
# 2. Starts a one-node cluster of its own in a scratch folder: munged on a
#    private socket and key, slurmctld and slurmd on ports 16817/16818
#    (ProctrackType=proctrack/linuxproc, TaskPlugin=task/none: no cgroups),
#    its own slurm.conf through $SLURM_CONF; nothing of the system's
#    configuration is read or changed.
# 3. Submits the bundled scenarios as an array of 3 shards
#    (scripts/slurm/submit.sh: harness-array.sbatch, then harness-merge.sbatch
#    with --dependency=afterok), waits for both (at most $SLURM_TEST_TIMEOUT
#    seconds, default 120; a merge whose dependency can never be satisfied
#    fails at once), and compares the merged folders with a single-process
#    run byte for byte (results.json, poses.csv.gz, eta.csv, eta.svg; both
#    with --zero-timings).
# 4. Stops the daemons it started (by their process ids) and removes the
#    scratch folder, whatever happened.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$repo"
start_s=$SECONDS
timeout_s="${SLURM_TEST_TIMEOUT:-120}"
harness="${1:-${CARGO_TARGET_DIR:-$repo/target}/release/harness}"
harness="$(realpath "$harness")"
[[ -x "$harness" ]] || { echo "FAILED: no harness binary at $harness (cargo build --release first)" >&2; exit 1; }

# --- 1. Slurm and munge ------------------------------------------------------
need=()
for tool in slurmctld slurmd sbatch munged; do
  command -v "$tool" >/dev/null || need+=("$tool")
done
if ((${#need[@]})); then
  if [[ $(id -u) != 0 ]]; then
    echo "SKIPPED: Slurm is not installed (${need[*]} missing) and installing it needs root" >&2
    exit 0
  fi
  echo "installing slurm-wlm and munge (missing: ${need[*]})"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null ||
    { apt-get update >/dev/null && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; }
fi

# --- 2. a one-node cluster of our own -----------------------------------------
scratch="$(mktemp -d /tmp/harness-slurm.XXXXXX)"
chmod 0700 "$scratch"
pids=()
cleanup() {
  local code=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    # at most 10 s each, then SIGKILL: never hang here
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if ((code != 0)); then
    for log in "$scratch"/*.log "$scratch"/shards/*.out; do
      [[ -f "$log" ]] && { echo "--- $log"; tail -n 30 "$log"; }
    done >&2
  fi
  rm -rf "$scratch"
  exit "$code"
}
trap cleanup EXIT
fail() { echo "FAILED: $*" >&2; exit 1; }

mkdir -p "$scratch"/{munge,state,spool}
chmod 0700 "$scratch/munge"
dd if=/dev/urandom of="$scratch/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$scratch/munge/munge.key"
socket="$scratch/munge/munge.socket"
munged --foreground --force --socket="$socket" --key-file="$scratch/munge/munge.key" \
  --pid-file="$scratch/munge/munged.pid" --log-file="$scratch/munged.log" \
  --seed-file="$scratch/munge/munged.seed" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S "$socket" ]] && break; sleep 0.1; done
[[ -S "$socket" ]] || fail "munged did not start"

host="$(hostname -s)"
cpus="$(nproc)"
export SLURM_CONF="$scratch/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=harnesstest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/slurmctld.log
SlurmdLogFile=$scratch/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$scratch/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$scratch/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 300); do
  state="$(sinfo -h -N -o %T 2>/dev/null | head -n 1 || true)"
  [[ "$state" == idle ]] && break
  sleep 0.1
done
[[ "$state" == idle ]] || fail "the node did not come up (state: ${state:-none})"
echo "cluster up in $((SECONDS - start_s)) s: node $host, $cpus CPUs, $(sinfo -V)"

# --- 3. the array, the merge, and one run to compare with ---------------------
flags=(--zero-timings --no-log)
export HARNESS="$harness"
read -r array merge < <(SBATCH_ARGS="--cpus-per-task=1" bash scripts/slurm/submit.sh 3 "$scratch/shards" "$scratch/merged" "${flags[@]}" scenarios)
echo "submitted array $array (3 shards) and merge $merge (afterok:$array)"
"$harness" run "${flags[@]}" --out "$scratch/single" scenarios >/dev/null ||
  fail "the single-process run failed"
deadline=$((SECONDS + timeout_s))
while squeue -h -j "$array,$merge" -o %i 2>/dev/null | grep -q .; do
  reason="$(squeue -h -j "$merge" -o %r 2>/dev/null || true)"
  [[ "$reason" == DependencyNeverSatisfied ]] && fail "a shard failed, so the merge can never run (afterok)"
  ((SECONDS < deadline)) || fail "the jobs did not finish within ${timeout_s} s"
  sleep 0.2
done
merge_state="$(scontrol show job "$merge" | grep -o 'JobState=[A-Z_]*' | head -n 1)"
[[ "$merge_state" == JobState=COMPLETED ]] || fail "merge job $merge: $merge_state"
for i in 0 1 2; do
  shard_state="$(scontrol show job "${array}_$i" | grep -o 'JobState=[A-Z_]*' | head -n 1)"
  [[ "$shard_state" == JobState=COMPLETED ]] || fail "shard ${array}_$i: $shard_state"
done

compared=0
for dir in "$scratch"/single/*/; do
  name="$(basename "$dir")"
  for f in results.json poses.csv.gz eta.csv eta.svg; do
    cmp -s "$dir/$f" "$scratch/merged/$name/$f" || fail "$name/$f: the merged file differs from one run's"
    compared=$((compared + 1))
  done
done
((compared > 0)) || fail "nothing to compare"
echo "ok: 3 Slurm shards merged equal one run ($compared files byte for byte) in $((SECONDS - start_s)) s"
