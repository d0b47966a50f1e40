"""Shared fixtures: the repository, the `harness` binary, and the CLI's own
outputs to compare with (each produced once per session)."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.toml"))
PROBLEMS = sorted((REPO / "tests" / "problems").glob("*.toml"))


def _find_cli():
    given = os.environ.get("GRASP_HARNESS_CLI")
    if given:
        if not os.access(given, os.X_OK):
            raise RuntimeError(f"GRASP_HARNESS_CLI={given} is not an executable")
        return given
    for target in [os.environ.get("CARGO_TARGET_DIR"), str(REPO / "target")]:
        if target and os.access(os.path.join(target, "release", "harness"), os.X_OK):
            return os.path.join(target, "release", "harness")
    return shutil.which("harness")


@pytest.fixture(scope="session")
def cli():
    """The `harness` binary (GRASP_HARNESS_CLI, else $CARGO_TARGET_DIR or
    target/release): the comparisons are skipped without one, unless
    GRASP_HARNESS_CLI names it (then it must exist)."""
    path = _find_cli()
    if path is None:
        pytest.skip("no harness binary: build it (cargo build --release) or set GRASP_HARNESS_CLI")
    return path


def run_cli(cli, *args, check=True):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, check=check, timeout=600)


@pytest.fixture(scope="session")
def cli_results(cli, tmp_path_factory):
    """results.json of every shipped scenario from one `harness run` without
    the simulation: {scenario name: parsed results.json}."""
    out = tmp_path_factory.mktemp("cli-run")
    run_cli(cli, "run", *SCENARIOS, "--out", out, "--no-sim", "--no-log", "--no-plots")
    return {p.parent.name: json.loads(p.read_text()) for p in out.glob("*/results.json")}


def close(a, b, tol=1e-12):
    """Equal to `tol`, relative to max(1, |b|); None only equals None."""
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol * max(1.0, abs(b))


def zero_timings(value):
    """What `harness run --zero-timings` does to results.json: every timing
    field (`solve_us`, and the simulation's `wall_*`) set to 0."""
    if isinstance(value, dict):
        return {k: 0.0 if (k == "solve_us" or "wall" in k) and isinstance(v, (int, float)) else zero_timings(v) for k, v in value.items()}
    if isinstance(value, list):
        return [zero_timings(v) for v in value]
    return value
