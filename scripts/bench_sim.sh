#!/usr/bin/env bash
# CPU of the simulation check per validated pose, for every bundled scenario:
# `bash scripts/bench_sim.sh [RUNS]` (default 3 runs each, the median; leave the
# machine otherwise idle). Per scenario: the CPU time (user + system) of
# `harness run --jobs 1 --no-log --no-plots` less that of the same run with
# `--no-sim`, over the poses the check validated (results.json's counts),
# timed motions marked. Prints one table and the two figures issue 27 item 8
# asks for: the timed check's CPU a pose (goal at most 2 ms) and the mean over
# every scenario's validated poses (goal at most 1 ms). A benchmark, not a test:
# figures depend on the machine (state them with the machine's other figures).
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-3}"
target="${CARGO_TARGET_DIR:-target}"
cargo build --release --quiet >&2
bin="$target/release/harness"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

cpu_ms() { # command... -> median CPU (user + system) in ms over $runs runs
  local times=()
  for _ in $(seq "$runs"); do
    /usr/bin/time -f '%U %S' -o "$out/time" "$@" >/dev/null 2>&1 || true
    times+=($(awk '{printf "%d", ($1 + $2) * 1000}' "$out/time"))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'
}

echo "| scenario | timed | validated poses | CPU with the check, ms | without, ms | check per pose, ms |"
echo "| --- | --- | ---: | ---: | ---: | ---: |"
total_ms=0 total_poses=0 timed_ms=0 timed_poses=0
for s in scenarios/*.toml; do
  name=$(basename "$s" .toml)
  with=$(cpu_ms "$bin" run --jobs 1 --no-log --no-plots --out "$out/with" "$s")
  without=$(cpu_ms "$bin" run --jobs 1 --no-sim --no-log --no-plots --out "$out/without" "$s")
  poses=$(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(sum(c['simulation']['details']['counts']['validated'] for c in r['cases'] if c['simulation'].get('details')))" "$out/with/$name/results.json")
  timed=no
  if grep -qE '^(profile|duration_s) *=' "$s"; then timed=yes; fi
  check=$((with - without))
  per=$(awk -v c="$check" -v n="$poses" 'BEGIN {if (n > 0) printf "%.2f", c / n; else print "-"}')
  echo "| $name | $timed | $poses | $with | $without | $per |"
  if [ "$poses" -gt 0 ]; then
    total_ms=$((total_ms + check)); total_poses=$((total_poses + poses))
    if [ "$timed" = yes ]; then timed_ms=$((timed_ms + check)); timed_poses=$((timed_poses + poses)); fi
  fi
done
awk -v c="$timed_ms" -v n="$timed_poses" 'BEGIN {printf "\ntimed check: %.2f ms of CPU a pose (%d poses; goal <= 2)\n", c / n, n}'
awk -v c="$total_ms" -v n="$total_poses" 'BEGIN {printf "every scenario: %.2f ms of CPU per validated pose (%d poses; goal <= 1)\n", c / n, n}'
