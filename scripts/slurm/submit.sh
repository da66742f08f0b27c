#!/usr/bin/env bash
# Submits a sweep to Slurm as a job array of N shards plus a merge job that runs when all of
# them succeeded:
#
#   scripts/slurm/submit.sh SCENARIOS OUT N [extra sbatch options...]
#
# Run it from the repository on a login node after `cargo build --release -p harness`; the
# shards write OUT/shard-1 ... OUT/shard-N, the merge OUT/merged (tables, series, summary.json,
# figures with PLOT=1). Set FILTER to pass --filter to every shard, HARNESS to use another binary.
# Prints the array's and the merge job's ids.
set -euo pipefail
if [ "$#" -lt 3 ]; then
  echo "usage: $0 SCENARIOS OUT N [sbatch options...]" >&2
  exit 2
fi
scenarios=$1 out=$2 n=$3
shift 3
case "$n" in ''|*[!0-9]*|0) echo "$0: N must be a positive whole number, got '$n'" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
harness=${HARNESS:-$(pwd)/target/release/harness}
if [ ! -x "$harness" ]; then
  echo "$0: no harness binary at $harness (cargo build --release -p harness)" >&2
  exit 2
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
scenarios=$(cd "$(dirname "$scenarios")" && pwd)/$(basename "$scenarios")
export SCENARIOS="$scenarios" OUT="$out" HARNESS="$harness" SHARDS="$n" FILTER="${FILTER:-}" PLOT="${PLOT:-}"
array=$(sbatch --parsable --array=0-$((n - 1)) --chdir="$out" --export=ALL "$@" "$here/sweep.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes --chdir="$out" --export=ALL "$@" "$here/merge.sbatch")
merge=${merge%%;*}
echo "array $array merge $merge"
