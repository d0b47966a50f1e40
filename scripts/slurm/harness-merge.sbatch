#!/usr/bin/env bash
# The merge of a sweep's shards, after the array job (harness-array.sbatch):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/harness-merge.sbatch SHARDS_DIR N OUT_DIR
#
# runs `harness merge SHARDS_DIR/shard-0 ... SHARDS_DIR/shard-(N-1) --out OUT_DIR`:
# OUT_DIR/<scenario>/ is then what one run of every case would have written.
# It refuses (exit 2) a missing or doubled shard, shards of different scenario
# files or of different flags. The harness binary: $HARNESS (default: `harness`).
#SBATCH --job-name=harness-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=harness-merge-%j.out
set -euo pipefail
if [[ $# -ne 3 ]]; then
  echo "usage: sbatch --dependency=afterok:ARRAY_JOB_ID $0 SHARDS_DIR N OUT_DIR" >&2
  exit 2
fi
shards_dir=$1 n=$2 out=$3
harness="${HARNESS:-harness}"
shards=()
for ((i = 0; i < n; i++)); do
  shards+=("$shards_dir/shard-$i")
done
exec "$harness" merge "${shards[@]}" --out "$out"
