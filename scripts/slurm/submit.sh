#!/usr/bin/env bash
# Submits a sweep as a Slurm array of N shards and its merge:
#
#   bash scripts/slurm/submit.sh N SHARDS_DIR OUT_DIR [run arguments...]
#
# e.g. `bash scripts/slurm/submit.sh 16 /scratch/$USER/sweep-shards /scratch/$USER/sweep --compact --no-sim sweep.toml`.
# Prints the two job ids (array, merge). Extra sbatch options (partition,
# account, time) go in $SBATCH_ARGS, e.g. SBATCH_ARGS="--partition=short --time=30".
set -euo pipefail
if [[ $# -lt 4 ]]; then
  echo "usage: $0 N SHARDS_DIR OUT_DIR [run arguments...]" >&2
  exit 2
fi
n=$1 shards_dir=$2 out=$3
shift 3
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$shards_dir"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((n - 1)) --output="$shards_dir/shard-%a.out" \
  "$here/harness-array.sbatch" "$shards_dir" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency=afterok:"$array" --output="$shards_dir/merge.out" \
  "$here/harness-merge.sbatch" "$shards_dir" "$n" "$out")
merge=${merge%%;*}
echo "$array $merge"
