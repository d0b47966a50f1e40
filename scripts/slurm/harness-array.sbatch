#!/usr/bin/env bash
# One shard of a sweep, as one task of a Slurm array job:
#
#   sbatch --array=0-$((N-1)) scripts/slurm/harness-array.sbatch SHARDS_DIR [run arguments...]
#
# Task I of the array runs `harness run --shard I/N --out SHARDS_DIR/shard-I`
# with the run arguments (scenario files or folders and flags, e.g.
# `--compact --no-sim sweep.toml`), N being the array's size
# ($SLURM_ARRAY_TASK_COUNT: give the array as 0-(N-1)), on the task's CPUs
# (--jobs $SLURM_CPUS_PER_TASK). Every task must see the same scenario files
# (a shared file system): `harness merge` refuses shards of different files.
# Then merge with scripts/slurm/harness-merge.sbatch, submitted with
# --dependency=afterok:<this array's job id>. A shard that exits 1 (a
# simulation check failed) or 2 (bad input) fails its task, and afterok then
# never starts the merge: look at the shard's log.
#
# The harness binary: $HARNESS (default: `harness` on PATH); sbatch passes
# the submitting shell's environment on (--export=ALL, its default).
#SBATCH --job-name=harness-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=harness-shard-%A_%a.out
set -euo pipefail
if [[ $# -lt 1 || -z "${SLURM_ARRAY_TASK_ID:-}" || -z "${SLURM_ARRAY_TASK_COUNT:-}" ]]; then
  echo "usage: sbatch --array=0-\$((N-1)) $0 SHARDS_DIR [run arguments...]" >&2
  exit 2
fi
if [[ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 || "${SLURM_ARRAY_TASK_MAX:-}" != "$((SLURM_ARRAY_TASK_COUNT - 1))" ]]; then
  echo "give the array as --array=0-(N-1) (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} of $SLURM_ARRAY_TASK_COUNT tasks)" >&2
  exit 2
fi
shards_dir=$1
shift
harness="${HARNESS:-harness}"
shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
echo "harness shard $shard on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} CPUs"
exec "$harness" --jobs "${SLURM_CPUS_PER_TASK:-1}" run --shard "$shard" --out "$shards_dir/shard-$SLURM_ARRAY_TASK_ID" "$@"
