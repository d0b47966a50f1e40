#!/usr/bin/env bash
# What the gradients of eta cost on top of the solve (docs/gradients.md#cost):
# `bash scripts/bench_gradients.sh [N]` prints a Markdown table of medians of
# N interleaved solves with and without gradients per problem, and the ratio
# over all (about a minute on the project's 2-core machine; leave it idle).
# Built with --workspace, so that the workspace's one feature set is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
cargo build --release --workspace --examples >&2
"$target/release/examples/gradient_cost" "$@"
