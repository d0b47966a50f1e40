#!/usr/bin/env bash
# The long mutation run, for before a release: the suite of
# tests/cli/mutation.rs with many more mutants and a fresh seed.
#
#   bash scripts/mutation.sh [MUTANTS] [SEED]
#
# MUTANTS defaults to 20000 (a few minutes on 2 cores), SEED to one drawn
# from the clock (printed, so that a failure can be re-run with it). Every
# mutant's operator, exit code and first line of stderr go to
# $CARGO_TARGET_DIR/mutation-SEED.tsv (or target/); failing mutants are kept,
# with their input, in the temp directory the failures name. Extra variables:
# HARNESS_MUTATION_THREADS (default 2), HARNESS_MUTATION_TIMEOUT_S (default 10).
set -euo pipefail
cd "$(dirname "$0")/.."
mutants="${1:-20000}"
seed="${2:-$(( $(date +%s) ^ $$ ))}"
target="${CARGO_TARGET_DIR:-target}"
mkdir -p "$target"
log="$(cd "$target" && pwd)/mutation-$seed.tsv"
echo "mutation run: $mutants mutants, seed $seed (HARNESS_MUTATION_SEED=$seed reproduces it)" >&2
status=0
HARNESS_MUTANTS="$mutants" HARNESS_MUTATION_SEED="$seed" HARNESS_MUTATION_LOG="$log" \
  cargo test --release -p harness --test cli mutation::mutants -- --nocapture --test-threads 1 || status=$?
if [[ -f "$log" ]]; then
  echo >&2
  echo "per command and exit code (from $log):" >&2
  cut -f2,5 "$log" | sort | uniq -c | sort -k2,2 -k3,3n >&2
fi
if [[ $status -ne 0 ]]; then
  echo "mutation run FAILED (seed $seed): see the FAIL lines above" >&2
else
  echo "mutation run passed (seed $seed)" >&2
fi
exit "$status"
