#!/usr/bin/env bash
# Whole-process timings of the harness pipeline, as medians over repeated
# runs: `bash scripts/bench_pipeline.sh [RUNS]` (default 21 runs each; leave
# the machine otherwise idle). Prints one table:
#   run of the three paper scenarios, --no-sim --no-log, plots off and on;
#   check of every bundled scenario (metric and simulation).
# Builds the release binary first (the same profile the tests use).
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-21}"
target="${CARGO_TARGET_DIR:-target}"
# `cargo test` builds the binary with the features the tests use: `cargo build`
# would resolve them without the dev-dependencies and rebuild the Rerun stack
cargo test --release --quiet -p harness --no-run >&2
bin="$target/release/harness"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
paper=(scenarios/door_handle.toml scenarios/cuboid_pivot.toml scenarios/cuboid_slide.toml)

median_ms() { # command... -> median wall time in ms over $runs runs (one warm-up run first)
  "$@" >/dev/null 2>&1 || { echo "FAILED: $*" >&2; exit 1; }
  local times=()
  for _ in $(seq "$runs"); do
    local t0 t1
    t0=$(date +%s%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.1f", a[int((NR+1)/2)]/1000}'
}

echo "| whole process ($runs runs, median) | ms |"
echo "| --- | ---: |"
echo "| run, 3 paper scenarios, --no-sim --no-log --no-plots | $(median_ms "$bin" run --no-sim --no-log --no-plots --out "$out" "${paper[@]}") |"
echo "| run, 3 paper scenarios, --no-sim --no-log (plots) | $(median_ms "$bin" run --no-sim --no-log --out "$out" "${paper[@]}") |"
echo "| check, every bundled scenario (with simulation) | $(median_ms "$bin" check) |"
