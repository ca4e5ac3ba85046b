#!/usr/bin/env bash
# The Slurm path of `dynasim sweep`, for real: starts a one-node Slurm cluster on this machine
# (munge, slurmctld, slurmd, all state in a temporary directory), submits
# assets/studies/slurm-sweep.sh as a job array of 3 shards of a small study, waits for it,
# merges the shards, runs the same study unsharded, and compares every file the two wrote.
#
#   sudo apt-get install slurm-wlm munge      # Debian's packages; run as root
#   sudo tests/slurm_sweep.sh target/debug/dynasim
#
# .ci/run runs it after `cargo test`. Exits non-zero on any difference.
set -euo pipefail
cd "$(dirname "$0")/.."
DYNASIM="$(realpath "${1:-${CARGO_TARGET_DIR:-target}/debug/dynasim}")"
[ -x "$DYNASIM" ] || { echo "slurm_sweep: no dynasim binary at $DYNASIM" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "slurm_sweep: run as root (it starts Slurm's daemons)" >&2; exit 1; }
for tool in munged slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || { echo "slurm_sweep: $tool missing: apt-get install slurm-wlm munge" >&2; exit 1; }
done

work="$(mktemp -d /tmp/dynasim-slurm.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT

# munge: a key of this run's own, its socket in the work directory.
mkdir -p "$work/munge"
chown munge: "$work/munge" 2>/dev/null || true
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" status=none
chown munge: "$work/munge/munge.key" 2>/dev/null || true
chmod 400 "$work/munge/munge.key"
export MUNGE_SOCKET="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$MUNGE_SOCKET" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed"
pids+=("$(cat "$work/munge/munged.pid")")

host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p "$work/ctld" "$work/d"
cat > "$work/slurm.conf" <<CONF
ClusterName=dynasim-ci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/ctld
SlurmdSpoolDir=$work/d
SlurmctldPidFile=$work/ctld.pid
SlurmdPidFile=$work/d.pid
SlurmctldLogFile=$work/ctld.log
SlurmdLogFile=$work/d.log
SlurmctldPort=16817
SlurmdPort=16818
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 1 60); do
  [ -f "$work/ctld.pid" ] && [ -f "$work/d.pid" ] && break
  sleep 0.5
done
pids+=("$(cat "$work/ctld.pid")" "$(cat "$work/d.pid")")
for _ in $(seq 1 60); do
  state="$(sinfo -h -N -o %t 2>/dev/null | head -1 || true)"
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || { echo "slurm_sweep: the node did not come up ($state)"; cat "$work/ctld.log" "$work/d.log"; exit 1; }
echo "slurm     one-node cluster up: $host, $cpus CPUs"

# A small study: 2 refresh intervals x 2 speeds x 2 radii x 3 runs.
cat > "$work/small.toml" <<'TOML'
name = "slurm check"
vehicle = "remus100"
seed = 11
runs_per_cell = 3
refresh_s = [0.1, 2.0]
platform_speed_kn = [1.0, 2.0]
radius_m = [500.0, inf]
[start]
x_m = [-45.0, -35.0]
y_m = [-5.0, 5.0]
z_m = [-3.0, 3.0]
yaw_deg = [-10.0, 10.0]
TOML

out="$work/out"
mkdir -p "$out"
job="$(cd "$work" && STUDY="$work/small.toml" OUT="$out" DYNASIM="$DYNASIM" \
  sbatch --wait --array=1-3 --parsable "$OLDPWD/assets/studies/slurm-sweep.sh")" \
  || { echo "slurm_sweep: the job array failed"; cat "$work"/dynasim-sweep-*.out; exit 1; }
echo "slurm     job array $job done: $(ls -d "$out"/shard-* | wc -l) shards"
"$DYNASIM" sweep merge "$out"/shard-* --out "$out/merged"
"$DYNASIM" sweep "$work/small.toml" --out "$work/whole"
status=0
for f in "$work/whole"/*; do
  name="$(basename "$f")"
  if ! cmp -s "$f" "$out/merged/$name"; then
    echo "slurm_sweep: $name differs between the job array's merge and the unsharded sweep"
    status=1
  fi
done
[ "$(ls "$work/whole" | wc -l)" = "$(ls "$out/merged" | wc -l)" ] || { echo "slurm_sweep: file lists differ"; status=1; }
[ "$status" = 0 ] && echo "slurm     job array of 3 shards merged: identical to the unsharded sweep ($(ls "$work/whole" | wc -l) files)"
exit "$status"
