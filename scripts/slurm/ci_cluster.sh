#!/usr/bin/env bash
# A real single-node Slurm cluster for CI: installs Debian's slurm-wlm and munge when missing,
# writes a slurm.conf for this machine (this host as controller and only node, 2 CPUs), starts
# munged, slurmctld and slurmd, submits the CI sweep through scripts/slurm/submit.sh as a
# 3-task job array plus the merge job, waits for them, checks that the merged tables, series
# and summary equal the unsharded CI sweep byte for byte (summary.json without its per-shard
# section), runs the CI tune (scenarios/ci/tune.toml) as two workers on one journal and checks
# that they give the files one worker gives, and stops the daemons it started.
#
#   bash scripts/slurm/ci_cluster.sh [UNSHARDED_OUT]   (default results/ci, made by .ci/run)
#
# Runs as root (as CI does); state, spool, logs and pid files live in a temporary folder.
set -euo pipefail
cd "$(dirname "$0")/../.."
unsharded=${1:-results/ci}
shards=3
[ -f "$unsharded/runs.csv" ] || { echo "ci_cluster: no unsharded sweep in $unsharded" >&2; exit 2; }
[ -x target/release/harness ] || cargo build --release --quiet -p harness

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  echo "ci_cluster: installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge > /dev/null
fi

tmp=$(mktemp -d /tmp/ci-slurm.XXXXXX)
host=$(hostname)
started=()
stop_daemons() {
  for pidfile in "${started[@]}"; do
    if [ -f "$pidfile" ]; then kill "$(cat "$pidfile")" 2> /dev/null || true; fi
  done
  sleep 1
  for pidfile in "${started[@]}"; do
    if [ -f "$pidfile" ]; then kill -9 "$(cat "$pidfile")" 2> /dev/null || true; fi
  done
}
trap 'status=$?; stop_daemons; if [ $status -ne 0 ]; then tail -n 30 "$tmp"/*.log >&2 || true; fi; exit $status' EXIT

# munge: a key of its own, unless the machine has one.
mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge
chmod 400 /etc/munge/munge.key
munge_pid=/run/munge/munged.pid
if ! munge -n > /dev/null 2>&1; then
  munged --force --pid-file="$munge_pid"
  started+=("$munge_pid")
  for _ in $(seq 50); do munge -n > /dev/null 2>&1 && break; sleep 0.1; done
fi

mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -f "$SLURM_CONF"
started+=("$tmp/slurmctld.pid")
slurmd -f "$SLURM_CONF"
started+=("$tmp/slurmd.pid")
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2> /dev/null | grep -q idle; then break; fi
  sleep 0.2
done
sinfo -h -o '%T' | grep -q idle || { echo "ci_cluster: the node did not come up" >&2; exit 1; }
echo "ci_cluster: single-node cluster up on $host"

t0=$(date +%s)
read -r _ array _ merge < <(scripts/slurm/submit.sh scenarios/ci "$tmp/out" "$shards")
echo "ci_cluster: submitted array $array ($shards shards) and merge $merge"
for _ in $(seq 1200); do
  if [ -z "$(squeue -h -j "$array,$merge" 2> /dev/null)" ]; then break; fi
  sleep 1
done
[ -z "$(squeue -h -j "$array,$merge" 2> /dev/null)" ] || { echo "ci_cluster: jobs still queued after 20 min" >&2; exit 1; }
state=$(scontrol show job "$merge" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
echo "ci_cluster: jobs done in $(( $(date +%s) - t0 )) s; merge job $state"
[ "$state" = COMPLETED ] || { cat "$tmp"/out/slurm-*.out >&2 || true; echo "ci_cluster: merge job $state" >&2; exit 1; }

merged="$tmp/out/merged"
for f in runs.csv segments.csv table5.csv table5.md; do
  cmp "$unsharded/$f" "$merged/$f" || { echo "ci_cluster: $f differs from the unsharded sweep" >&2; exit 1; }
done
for s in "$unsharded"/series/*; do
  cmp "$s" "$merged/series/$(basename "$s")" || { echo "ci_cluster: series $(basename "$s") differs" >&2; exit 1; }
done
[ "$(ls "$unsharded/series" | wc -l)" = "$(ls "$merged/series" | wc -l)" ] || { echo "ci_cluster: series counts differ" >&2; exit 1; }
python3 - "$unsharded/summary.json" "$merged/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
shards = b.pop("shards"); a.pop("shards")
assert a == b, "summary.json differs from the unsharded sweep's"
assert [s["shard"] for s in shards] == ["1/3", "2/3", "3/3"], shards
PY
echo "ci_cluster: merged tables, series and summary equal the unsharded CI sweep"

# Two tune workers on one journal give what one worker gives (the same file path: it is
# named in best.toml and validation.md).
"$PWD/target/release/harness" tune "$PWD/scenarios/ci/tune.toml" --out "$tmp/tune-one" --quiet --jobs 2 > /dev/null
t0=$(date +%s)
tune_job=$(TUNE="$PWD/scenarios/ci/tune.toml" OUT="$tmp/tune-two" HARNESS="$PWD/target/release/harness" \
  sbatch --parsable --array=0-1 --cpus-per-task=1 --chdir="$tmp" scripts/slurm/tune.sbatch)
echo "ci_cluster: submitted tune array $tune_job (2 workers)"
for _ in $(seq 600); do
  if [ -z "$(squeue -h -j "$tune_job" 2> /dev/null)" ]; then break; fi
  sleep 1
done
[ -z "$(squeue -h -j "$tune_job" 2> /dev/null)" ] || { echo "ci_cluster: tune workers still queued after 10 min" >&2; exit 1; }
echo "ci_cluster: tune workers done in $(( $(date +%s) - t0 )) s"
for w in 0 1; do
  grep -q "\"worker\":\"w$w\"" "$tmp/tune-two/journal.jsonl" || { cat "$tmp"/slurm-tune-*.out >&2; echo "ci_cluster: tune worker w$w claimed no trial" >&2; exit 1; }
done
for f in trials.csv pareto.csv best.toml validation.md validation.csv; do
  cmp "$tmp/tune-one/$f" "$tmp/tune-two/$f" || { cat "$tmp"/slurm-tune-*.out >&2; echo "ci_cluster: tune $f of two workers differs from one worker's" >&2; exit 1; }
done
echo "ci_cluster: two tune workers on one journal give the files of one worker"
