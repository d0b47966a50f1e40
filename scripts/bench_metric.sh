#!/usr/bin/env bash
# Runs the metric's criterion benchmarks and prints their medians as the
# README's table: `bash scripts/bench_metric.sh` (about 4 minutes on the
# project's 2-core machine; leave the machine otherwise idle).
# Extra arguments go to criterion (a filter, for example `single_solve`).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
cargo bench -p grasp-metric --bench metric -- "$@" >&2
python3 - "$target/criterion" <<'PY'
import json, pathlib, sys

root = pathlib.Path(sys.argv[1])
def median(group, name):
    f = root / group / name / "new" / "estimates.json"
    if not f.exists():
        return None
    return json.loads(f.read_text())["median"]["point_estimate"]

def fmt(ns, unit):
    if ns is None:
        return "-"
    return f"{ns / 1e3:.1f} us" if unit == "us" else f"{ns / 1e6:.1f} ms"

print("| benchmark | fresh solver | reused `MetricSolver` | clarabel, fresh | clarabel, reused |")
print("| --- | ---: | ---: | ---: | ---: |")
for kind in ["door_handle", "cuboid_pivot", "cuboid_slide"]:
    cells = [fmt(median("single_solve", f"{kind}_{v}"), "us") for v in ["fresh", "reused", "clarabel_fresh", "clarabel_reused"]]
    print(f"| {kind}, one solve | " + " | ".join(cells) + " |")
cells = [fmt(median("door_sweep_1000", v), "ms") for v in ["fresh", "reused", "clarabel_fresh", "clarabel_reused"]]
print("| door handle, 1000-pose sweep | " + " | ".join(cells) + " |")
PY
