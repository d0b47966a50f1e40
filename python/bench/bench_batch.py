"""Throughput of solve_batch against the Rust library on the same batches
(a benchmark, not a test).

    python python/bench/bench_batch.py [--problems 100000] [--repeats 3] [--cvxpy 200]

Batches: 100,000 door-handle poses (x_c uniform in [0, 0.2] m, theta in
[0, 60] degrees) and the paper's grids (every pose of every case of
door_handle, cuboid_pivot and cuboid_slide, through batch_arrays), each
grid tiled to at least 20,000 problems. For each batch, in one run:

* Rust: `batch-throughput` (python/src/bin/batch_throughput.rs, built here
  with cargo unless BATCH_THROUGHPUT names it): `library`, grasp_metric
  solving the problems built beforehand, and `engine`, the batch engine that
  solve_batch runs (problems built from the arrays, then solved), on 1 thread
  and on every core; the best of `--repeats` runs.
* Python: solve_batch(jobs=1) and solve_batch() (every core), the best of
  `--repeats` runs, its eta checked bit for bit against the Rust engine's.
* cvxpy, if installed: the first `--cvxpy` door-handle problems as cvxpy
  SOCPs (its default solver), for the ratio, with eta compared.

Prints a table: solves per second per core, Python / Rust (library), and the
speed-up on every core over one.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import grasp_harness as gh

REPO = pathlib.Path(__file__).resolve().parents[2]
DOOR = REPO / "tests" / "problems" / "door_handle_x005_t10.toml"


def door_batch(n, seed=1):
    rng = np.random.default_rng(seed)
    x_c = rng.uniform(0.0, 0.2, n)
    theta = rng.uniform(0.0, np.radians(60.0), n)
    positions = np.zeros((n, 3, 3))
    positions[:, 0, 0] = positions[:, 1, 0] = x_c
    positions[:, 0, 1], positions[:, 1, 1] = 0.02, -0.02
    fixed = np.zeros((n, 3, 6))
    fixed[:, 2, 5] = 0.6 * theta
    return DOOR.read_text(), {"positions": positions, "fixed": fixed}


def grid_batches(minimum):
    """The paper's grids: per scenario, every pose of every case (grouped by
    structure), tiled to at least `minimum` problems."""
    out = []
    for name in ["door_handle", "cuboid_pivot", "cuboid_slide"]:
        evaluation = gh.Scenario.load(REPO / "scenarios" / f"{name}.toml").evaluate()
        problems = [p for case in evaluation for p in case.problems()]
        groups = {}
        for p in problems:
            try:
                template, _ = gh.batch_arrays([p])
            except gh.InputError:
                continue
            groups.setdefault(_structure(template), []).append(p)
        for k, group in enumerate(sorted(groups.values(), key=len, reverse=True)):
            template, arrays = gh.batch_arrays(group)
            reps = -(-minimum // len(group))
            arrays = {key: np.concatenate([v] * reps) for key, v in arrays.items()}
            out.append((f"{name} grid ({len(group)} poses x {reps})" + (f" [{k}]" if len(groups) > 1 else ""), template, arrays))
            break  # the largest group of one structure
    return out


def _structure(template_toml):
    """What makes two problems one batch: the problem text without its numbers' values."""
    import re

    return re.sub(r"-?[0-9][0-9.eE+-]*", "#", template_toml)


def rust_binary():
    given = os.environ.get("BATCH_THROUGHPUT")
    if given:
        return given
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "python" / "target"))
    subprocess.run(
        ["cargo", "build", "--release", "--manifest-path", str(REPO / "python" / "Cargo.toml"), "--bin", "batch-throughput"],
        check=True,
    )
    return str(target / "release" / "batch-throughput")


def write_batch(directory, template, arrays):
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "template.toml").write_text(template)
    manifest = {"template": "template.toml", "arrays": {}}
    for name, a in arrays.items():
        a = np.ascontiguousarray(a, dtype="<f8")
        a.tofile(directory / f"{name}.f64")
        manifest["arrays"][name] = {"shape": list(a.shape), "file": f"{name}.f64"}
    (directory / "manifest.json").write_text(json.dumps(manifest))


def time_python(template, arrays, jobs, repeats):
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = gh.solve_batch(template, jobs=jobs, **arrays)
        best = min(best, time.perf_counter() - start)
    return best, result


def cvxpy_door(arrays, count):
    """The first `count` door-handle problems as cvxpy SOCPs: (seconds, eta)."""
    import cvxpy as cp

    etas = []
    start = time.perf_counter()
    for i in range(count):
        w_body = []
        constraints = []
        for c in range(2):
            p = arrays["positions"][i, c]
            n = np.array([0.0, -1.0, 0.0]) if c == 0 else np.array([0.0, 1.0, 0.0])
            t = np.array([1.0, 0.0, 0.0])
            r = np.stack([t, np.cross(n, t), n], axis=1)
            f = cp.Variable(4)  # f_t, f_o, f_n, m_n
            constraints += [cp.SOC(0.2 * f[2], cp.hstack([f[0], f[1], f[3] / 0.03])), f[2] <= 20.0]
            force = r @ f[:3]
            moment = cp.hstack([
                p[1] * force[2] - p[2] * force[1], p[2] * force[0] - p[0] * force[2], p[0] * force[1] - p[1] * force[0]
            ]) + r[:, 2] * f[3]
            w_body.append(cp.hstack([force, moment]))
        hinge = cp.Variable(6)
        constraints.append(hinge[5] == arrays["fixed"][i, 2, 5])
        eta = cp.Variable()
        constraints.append(w_body[0] + w_body[1] + hinge == eta * np.array([0, 0, 0, 0, 0, -1.0]))
        cp.Problem(cp.Maximize(eta), constraints).solve()
        etas.append(eta.value)
    return time.perf_counter() - start, np.array(etas, dtype=float)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cvxpy", type=int, default=200, help="door-handle problems through cvxpy (0: none)")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    binary = rust_binary()
    batches = [(f"door handle, {args.problems} poses", *door_batch(args.problems))]
    batches += grid_batches(20_000)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (name, template, arrays) in enumerate(batches):
            d = pathlib.Path(tmp) / str(k)
            write_batch(d, template, arrays)
            # Rust and Python alternate, one run each per repeat, so that the
            # load of a shared machine falls on both alike; the best run counts
            rust, py1, pyall = None, float("inf"), float("inf")
            for _ in range(args.repeats):
                run = json.loads(subprocess.run([binary, str(d), "1"], capture_output=True, text=True, check=True).stdout)
                if rust is None:
                    rust = run
                else:
                    for t, fig in run["threads"].items():
                        for key, v in fig.items():
                            rust["threads"][t][key] = min(rust["threads"][t][key], v)
                s1, result = time_python(template, arrays, 1, 1)
                sall, _ = time_python(template, arrays, None, 1)
                py1, pyall = min(py1, s1), min(pyall, sall)
            n = rust["problems"]
            eta_rust = np.fromfile(d / "eta_rust.f64", dtype="<f8")
            same = np.array_equal(result.eta.view(np.uint64), eta_rust.view(np.uint64))
            r1, rall = rust["threads"]["1"], rust["threads"][str(max(int(t) for t in rust["threads"]))]
            rows.append((name, n, r1, rall, py1, pyall, same))
            print(f"{name}: {n} problems, eta identical to Rust's: {same}", file=sys.stderr)
        cvx = None
        if args.cvxpy:
            try:
                import cvxpy  # noqa: F401

                _, arrays = door_batch(args.cvxpy)
                seconds, etas = cvxpy_door(arrays, args.cvxpy)
                ours = gh.solve_batch(DOOR.read_text(), jobs=1, **arrays)
                start = time.perf_counter()
                gh.solve_batch(DOOR.read_text(), jobs=1, **arrays)
                our_s = time.perf_counter() - start
                cvx = (args.cvxpy, seconds, our_s, float(np.max(np.abs(etas - ours.eta))))
            except ImportError:
                print("cvxpy is not installed: no cvxpy ratio (pip install cvxpy)", file=sys.stderr)
    print(f"machine: {cores} cores; solves per second per core (the best of {args.repeats} runs)")
    print()
    print("| batch | problems | Rust library, 1 core | Rust engine, 1 core | Python, 1 core | Python / Rust library | Rust library, speed-up on every core | Python, speed-up on every core |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, n, r1, rall, py1, pyall, same in rows:
        lib1, eng1 = n / r1["library_s"], n / r1["engine_s"]
        p1, pall = n / py1, n / pyall
        print(
            f"| {name} | {n} | {lib1:,.0f} | {eng1:,.0f} | {p1:,.0f} | {p1 / lib1:.1%} | {r1['library_s'] / rall['library_s']:.2f}x | {pall / p1:.2f}x |"
            + ("" if same else " (eta differs from Rust's!)")
        )
    if cvx:
        count, seconds, our_s, diff = cvx
        print()
        print(f"cvxpy: {count} door-handle problems in {seconds:.2f} s ({count / seconds:,.0f} per s), solve_batch on one core "
              f"{count / our_s:,.0f} per s: {seconds / our_s:,.0f}x faster; largest |eta difference| {diff:.1e}")


if __name__ == "__main__":
    main()
