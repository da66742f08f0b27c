#!/usr/bin/env bash
# One shard of a sweep per array task: shard K of N, K = SLURM_ARRAY_TASK_ID + 1 (array
# indices 0..N-1), N = SLURM_ARRAY_TASK_COUNT. With --resume a requeued or restarted task
# keeps the runs it finished and runs only the rest. Submitted by scripts/slurm/submit.sh,
# which sets SCENARIOS, OUT and HARNESS in the environment.
#SBATCH --job-name=cp-sweep
#SBATCH --requeue
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${SCENARIOS:?SCENARIOS (scenario file or folder) must be set}"
: "${OUT:?OUT (output folder of the sweep) must be set}"
: "${HARNESS:=target/release/harness}"
: "${SLURM_ARRAY_TASK_ID:?not an array task}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task}"
k=$((SLURM_ARRAY_TASK_ID + 1))
n=$SLURM_ARRAY_TASK_COUNT
jobs=${SLURM_CPUS_PER_TASK:-1}
echo "shard $k/$n of $SCENARIOS on $(hostname) with $jobs threads"
extra=()
if [ -n "${FILTER:-}" ]; then extra=(--filter "$FILTER"); fi
# Failed runs are rows of the shard's tables, not a failure of the task (the array must
# complete for the merge to start); the merge job fails when the merged sweep has failed runs.
exec "$HARNESS" sweep "$SCENARIOS" --out "$OUT/shard-$k" --shard "$k/$n" --resume --quiet --allow-failures --jobs "$jobs" "${extra[@]}"
