#!/usr/bin/env bash
# The plan benchmark (issue 18): N candidate pinches (default 10,000) sampled
# uniformly on the door handle's top face (c2 opposite each on the bottom
# face), each evaluated over the 61-pose turn (610,000 solves), with the
# simulation check of the best placement and the recordings off (`harness plan
# --no-sim --no-log`), on
# every core (`--jobs` = nproc). Prints the candidates, poses, solves, wall
# time, solves per second and the peak memory (maximum resident set,
# /usr/bin/time -v), beside the targets (under 10 s and under 300 MB on the
# 2-core machine): they are checked here, never in the tests. The CPU time
# (user + sys) is the honest figure on a machine shared with other processes.
#
#   bash scripts/bench_plan.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-10000}"
target="${CARGO_TARGET_DIR:-target}"
# `cargo test` builds the binary with the features the tests use: `cargo build`
# would resolve them without the dev-dependencies and rebuild the Rerun stack
cargo test --release --quiet -p harness --no-run >&2
bin="$target/release/harness"
command -v /usr/bin/time >/dev/null || { echo "needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sed -e "s/^spacing_m = 0.005$/count = $n/" scenarios/door_handle.toml >"$work/door_handle.toml"
grep -q "^count = $n$" "$work/door_handle.toml" || { echo "the door handle's [plan] table changed: update this script" >&2; exit 3; }
/usr/bin/time -v "$bin" plan "$work/door_handle.toml" --variant x_c=0.2 --no-sim --no-log --top 5 --out "$work/out" \
  >"$work/stdout" 2>"$work/stderr"
summary="$(grep '^plan door_handle:' "$work/stderr")"
wall="$(grep 'Elapsed (wall clock)' "$work/stderr" | awk '{print $NF}')"
rss_kb="$(grep 'Maximum resident set size' "$work/stderr" | awk '{print $NF}')"
user_s="$(grep 'User time (seconds)' "$work/stderr" | awk '{print $NF}')"
sys_s="$(grep 'System time (seconds)' "$work/stderr" | awk '{print $NF}')"
solves="$(echo "$summary" | sed -E 's/.* = ([0-9]+) solves.*/\1/')"
cores="$(nproc)"
echo "$summary"
echo "process wall time: $wall (m:ss), $cores cores (target: under 10 s for 10,000 candidates)"
awk -v u="$user_s" -v s="$sys_s" -v n="$solves" 'BEGIN { c = u + s; printf "CPU time: %.2f s, %.0f solves per CPU second (the wall time on an idle machine is about CPU time / cores)\n", c, n / c }'
echo "peak memory: $((rss_kb / 1024)) MB (target: under 300 MB)"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg) (other processes slow the wall time)"
head -4 "$work/stdout"
