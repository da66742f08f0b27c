#!/usr/bin/env bash
# Merges the shards of a sweep into OUT/merged once every array task succeeded (submitted by
# scripts/slurm/submit.sh with --dependency=afterok on the array).
#SBATCH --job-name=cp-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j.out
set -euo pipefail
: "${OUT:?OUT must be set}"
: "${SHARDS:?SHARDS (the shard count) must be set}"
: "${HARNESS:=target/release/harness}"
folders=()
for k in $(seq 1 "$SHARDS"); do folders+=("$OUT/shard-$k"); done
# Exits 1 (the job FAILED) when runs failed, after writing every output; ALLOW_FAILURES=1 exits 0.
exec "$HARNESS" merge "${folders[@]}" --out "$OUT/merged" ${PLOT:+--plot} ${ALLOW_FAILURES:+--allow-failures}
