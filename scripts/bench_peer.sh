#!/usr/bin/env bash
# The harness's solver beside a code-generated peer and cvxpy, in one run
# (docs/performance.md#a-code-generated-peer): `bash scripts/bench_peer.sh [--repeats N]`.
# Makes its own virtual environment (~/.cache/grasp-harness/venv-peer) with cvxpy,
# Clarabel, qocogen, cvxpygen and QOCO from PyPI (and cmake, which cvxpygen's C code
# builds with), dumps the paper's door handle, pivot and slide problems with
# `harness run --dump-problems`, generates and compiles both C solvers (cc), checks
# every eta against the harness's to 1e-6 relative and prints one Markdown table.
# HARNESS: a harness binary to use (default: target/release/harness, built by cargo test).
# Extra arguments go to scripts/bench_peer.py (--repeats, --fresh-every, --solver).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
venv="${HOME}/.cache/grasp-harness/venv-peer"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q "cvxpy>=1.5" clarabel "cvxpygen>=1.0" qoco qocogen cmake >&2
if [ -n "${HARNESS:-}" ]; then
    # a given binary: build the metric crate's example alone (no rapier, no Rerun)
    harness="$HARNESS"
    cargo build --release -p grasp-metric --example problem_timing >&2
else
    # `cargo test` builds the binary and the examples with the features the tests use
    # (`cargo build` would resolve them without the dev-dependencies and rebuild the Rerun stack)
    harness="$target/release/harness"
    cargo test --release --quiet --workspace --no-run >&2
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$harness" run scenarios/door_handle.toml scenarios/cuboid_pivot.toml scenarios/cuboid_slide.toml \
    --no-sim --no-log --no-plots --dump-problems --out "$work/out" >/dev/null
"$venv/bin/python" scripts/bench_peer.py "$work/out" "$target/release/examples/problem_timing" "$work/peer" "$@"
