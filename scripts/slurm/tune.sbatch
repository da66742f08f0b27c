#!/usr/bin/env bash
# One worker of a tune per array task, all on one journal in the shared folder OUT: each
# claims a batch of trials under the journal's lock, runs it with the task's CPUs and appends
# the results; the last worker to finish writes the outputs (trials.csv, best.toml,
# validation.md, index.html). A requeued or restarted task takes back the trials it had
# claimed (it keeps its worker name, w<array index>). Random and grid sampling give the same
# trials as one worker; TPE learns from the trials finished when a batch is claimed.
#
#   TUNE=scenarios/tune.toml OUT=/shared/tune sbatch --array=0-3 scripts/slurm/tune.sbatch
#
# OUT must be on a file system that every node sees and that honours flock (NFSv4, Lustre and
# GPFS do; check with `flock` from two nodes if unsure).
#SBATCH --job-name=cp-tune
#SBATCH --requeue
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-tune-%A_%a.out
set -euo pipefail
: "${TUNE:?TUNE (scenario file with a [tune] table) must be set}"
: "${OUT:?OUT (the tune folder, shared by the workers) must be set}"
: "${HARNESS:=target/release/harness}"
jobs=${SLURM_CPUS_PER_TASK:-1}
worker="w${SLURM_ARRAY_TASK_ID:-0}"
echo "tune worker $worker of $TUNE on $(hostname) with $jobs threads"
exec "$HARNESS" tune "$TUNE" --out "$OUT" --resume --worker "$worker" --jobs "$jobs" --quiet
