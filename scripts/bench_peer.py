"""The harness's SOCP beside a code-generated peer and cvxpy (scripts/bench_peer.sh).

Reads the problem files `harness run --dump-problems` wrote (the paper's door handle, pivot and
slide grids), writes each problem family as one parametrized cvxpy problem (docs/metric.md: maximize
eta subject to the wrench balance, the contact cones and the bounds), and times in one run:

- the harness's own solver (the metric crate's `problem_timing` example, a reused MetricSolver);
- qocogen's custom C solver, generated for each family's cone form (cvxpy's canonicalization on
  the union of the family's sparsity patterns), compiled with cc, timed by a small C driver (the
  update_* of the new data and the solve, nothing of Python);
- cvxpygen's C code with QOCO, built with cmake and cc, timed by a C driver (parameter updates
  and cpg_solve);
- cvxpy with Clarabel, the whole `problem.solve` of the parametrized problem, and a problem built
  anew and solved (what a script that calls cvxpy per pose does).

Every eta of every peer is checked against the harness's to 1e-6 relative before any time is
printed. Usage: python bench_peer.py PROBLEMS_DIR HARNESS_TIMING_BIN WORK_DIR [--repeats N]
"""

import argparse
import collections
import contextlib
import io
import importlib.metadata as md
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import time
import tomllib

import numpy as np

import cvxpy as cp

COMPONENTS = ["fx", "fy", "fz", "mx", "my", "mz"]
# The components of a contact wrench [f_t, f_o, f_n, m_t, m_o, m_n] each model carries.
MODEL_COLUMNS = {"sfce": [0, 1, 2, 5], "pcwf": [0, 1, 2], "frictionless": [2], "fixed": [0, 1, 2, 3, 4, 5]}
REL_TOL = 1e-6


def skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def frame(contact):
    """body_from_contact rotation: columns (t, o, n), docs/conventions.md#the-contact-frame."""
    if contact["model"] == "fixed":
        n = np.array(contact.get("normal", [0.0, 0.0, 1.0]), float)
        n /= np.linalg.norm(n)
        hint = np.array(contact.get("tangent", [1.0, 0.0, 0.0] if abs(n[0]) < 1.0 - 1e-12 else [0.0, 1.0, 0.0]), float)
    else:
        n = np.array(contact["normal"], float)
        n /= np.linalg.norm(n)
        if "tangent" in contact:
            hint = np.array(contact["tangent"], float)
        else:
            hint = np.eye(3)[int(np.argmin(np.abs(n)))]
    t = hint - hint.dot(n) * n
    t /= np.linalg.norm(t)
    o = np.cross(n, t)
    return np.column_stack([t, o, n])


def adjoint(contact):
    r = frame(contact)
    p = np.array(contact["position"], float)
    g = np.zeros((6, 6))
    g[:3, :3] = r
    g[3:, :3] = skew(p) @ r
    g[3:, 3:] = r
    return g


def task_wrench(task):
    l = np.array(task["direction"], float)
    l /= np.linalg.norm(l)
    q = np.array(task.get("point", [0.0, 0.0, 0.0]), float)
    if task["pitch"] == "inf":
        return np.concatenate([np.zeros(3), l])
    return np.concatenate([l, np.cross(q, l) + float(task["pitch"]) * l])


def external_wrench(data):
    w = np.zeros(6)
    ext = data.get("external")
    if ext:
        f = np.array(ext.get("force", [0.0] * 3), float)
        p = np.array(ext.get("point", [0.0] * 3), float)
        w += np.concatenate([f, np.cross(p, f) + np.array(ext.get("moment", [0.0] * 3), float)])
    ine = data.get("inertial")
    if ine:
        w -= np.concatenate([np.array(ine.get("force", [0.0] * 3), float), np.array(ine.get("moment", [0.0] * 3), float)])
    return w


def read(path):
    data = tomllib.loads(path.read_text())
    for field in ("manipulator",):
        if field in data:
            sys.exit(f"{path}: [[{field}]] is not in the peer's problem family (the paper's grids have none)")
    if data["task"].get("modes") or any("mode" in c for c in data.get("environment", [])):
        sys.exit(f"{path}: contact modes are not in the peer's problem family")
    contacts = data.get("finger", []) + data.get("environment", [])
    for c in contacts:
        if "sigma" in c:
            sys.exit(f"{path}: contact {c['name']}: sigma is not in the peer's problem family")
    return {"task": task_wrench(data["task"]), "external": external_wrench(data), "contacts": contacts}


def structure(problem):
    """What fixes the shape of the cvxpy problem: each contact's model and which bounds it has."""
    key = []
    for c in problem["contacts"]:
        key.append((c["model"], "fn_max" in c, "fn_min" in c,
                    tuple(sorted(c.get("fixed", {}))), tuple(sorted(c.get("bounds", {})))))
    return tuple(key)


class Family:
    """One parametrized cvxpy problem for every problem of one structure."""

    def __init__(self, key):
        self.key = key
        self.eta = cp.Variable(name="eta")
        self.params = []  # (parameter, function problem -> value), in a fixed order
        balance = 0
        cons = []
        for k, (model, has_max, has_min, fixed, bounds) in enumerate(key):
            cols = MODEL_COLUMNS[model]
            x = cp.Variable(len(cols), name=f"x{k}")
            g = self.param(f"G{k}", (6, len(cols)), lambda p, k=k, cols=cols: adjoint(p["contacts"][k])[:, cols])
            balance = balance + g @ x
            if model in ("sfce", "pcwf"):
                n = len(cols) - 1
                mu = self.param(f"mu{k}", (1,), lambda p, k=k: [p["contacts"][k]["mu"]])
                default = [1.0, 1.0, 0.0] if model == "sfce" else [1.0, 1.0]
                inv_e = self.param(f"inv_e{k}", (n,), lambda p, k=k, d=default, n=n:
                                   1.0 / np.array(p["contacts"][k].get("e", d)[:n], float))
                tangential = cp.hstack([x[0], x[1]] + ([x[3]] if model == "sfce" else []))
                cons.append(cp.SOC(mu[0] * x[2], cp.multiply(inv_e, tangential)))
            if model == "frictionless":
                cons.append(x[0] >= 0)
            fn = x[0] if model == "frictionless" else (x[2] if model != "fixed" else None)
            if has_max:
                cons.append(fn <= self.param(f"fnmax{k}", (1,), lambda p, k=k: [p["contacts"][k]["fn_max"]])[0])
            if has_min:
                cons.append(fn >= self.param(f"fnmin{k}", (1,), lambda p, k=k: [p["contacts"][k]["fn_min"]])[0])
            for name in fixed:
                i = COMPONENTS.index(name)
                v = self.param(f"fix{k}_{name}", (1,), lambda p, k=k, name=name: [p["contacts"][k]["fixed"][name]])
                cons.append(x[i] == v[0])
            for name in bounds:
                i = COMPONENTS.index(name)
                lo = self.param(f"lo{k}_{name}", (1,), lambda p, k=k, name=name: [p["contacts"][k]["bounds"][name][0]])
                hi = self.param(f"hi{k}_{name}", (1,), lambda p, k=k, name=name: [p["contacts"][k]["bounds"][name][1]])
                cons += [x[i] >= lo[0], x[i] <= hi[0]]
        w_task = self.param("w_task", (6,), lambda p: p["task"])
        w_ext = self.param("w_ext", (6,), lambda p: p["external"])
        cons.insert(0, balance + w_ext == self.eta * w_task)
        self.problem = cp.Problem(cp.Maximize(self.eta), cons)
        assert self.problem.is_dpp()

    def param(self, name, shape, value_of):
        par = cp.Parameter(shape, name=name)
        self.params.append((par, value_of))
        return par

    def set(self, problem):
        for par, value_of in self.params:
            par.value = np.array(value_of(problem), float).reshape(par.shape)

    def flat_values(self, problem):
        """Every parameter's values in the order of self.params, matrices column-major (cvxpygen's)."""
        return np.concatenate([np.array(f(problem), float).reshape(par.shape).flatten(order="F") for par, f in self.params])


def fresh_problem(problem):
    """The same SOCP built anew with the data as constants: a script calling cvxpy per pose."""
    eta = cp.Variable()
    balance = problem["external"]
    cons = []
    for c in problem["contacts"]:
        cols = MODEL_COLUMNS[c["model"]]
        x = cp.Variable(len(cols))
        balance = balance + adjoint(c)[:, cols] @ x
        if c["model"] in ("sfce", "pcwf"):
            e = np.array(c.get("e", [1.0, 1.0, 1.0]), float)
            tang = cp.hstack([x[0] / e[0], x[1] / e[1]] + ([x[3] / e[2]] if c["model"] == "sfce" else []))
            cons.append(cp.SOC(c["mu"] * x[2], tang))
        if c["model"] == "frictionless":
            cons.append(x[0] >= 0)
        fn = x[0] if c["model"] == "frictionless" else x[2]
        if "fn_max" in c:
            cons.append(fn <= c["fn_max"])
        if "fn_min" in c:
            cons.append(fn >= c["fn_min"])
        for name, v in c.get("fixed", {}).items():
            cons.append(x[COMPONENTS.index(name)] == v)
        for name, (lo, hi) in c.get("bounds", {}).items():
            cons += [x[COMPONENTS.index(name)] >= lo, x[COMPONENTS.index(name)] <= hi]
    cons.insert(0, balance == eta * problem["task"])
    prob = cp.Problem(cp.Maximize(eta), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob, eta


def rel_err(a, b):
    return abs(a - b) / max(abs(b), 1e-12)


# The C drivers' clock and the comparison their qsort of times uses.
C_TIMING = r"""static double now_us(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}
static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
"""

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "cpg_workspace.h"
#include "cpg_solve.h"

""" + C_TIMING + r"""int main(int argc, char **argv) {
    FILE *f = fopen(argv[1], "r");
    int repeats = atoi(argv[2]);
    int n_problems, n_values;
    if (!f || fscanf(f, "%d %d", &n_problems, &n_values) != 2) return 2;
    double *v = malloc(sizeof(double) * n_values), *t = malloc(sizeof(double) * repeats);
    cpg_set_solver_default_settings();
@SETTINGS@
    for (int p = 0; p < n_problems; p++) {
        for (int i = 0; i < n_values; i++) if (fscanf(f, "%lf", &v[i]) != 1) return 2;
        for (int r = 0; r < repeats; r++) {
            double t0 = now_us();
            int off = 0;
@UPDATES@
            cpg_solve();
            t[r] = now_us() - t0;
        }
        qsort(t, repeats, sizeof(double), cmp);
        double with_updates = t[repeats / 2];
        for (int r = 0; r < repeats; r++) {  /* the same problem again: cpg_solve without new data */
            double t0 = now_us();
            cpg_solve();
            t[r] = now_us() - t0;
        }
        qsort(t, repeats, sizeof(double), cmp);
        printf("%.17e %d %d %.4f %.4f\n", (double)@ETA@, (int)@ITER@, (int)@STATUS@, with_updates, t[repeats / 2]);
    }
    return 0;
}
"""


def generate_peer(family, name, work, solver, tol):
    """cvxpygen's C code for one family, a C driver beside it, compiled with cc; returns the binary."""
    from cvxpygen import cpg

    code = work / f"cpg_{name}"
    family.problem.solve(solver=cp.CLARABEL)  # cvxpygen wants values set; any member will do
    cpg.generate_code(family.problem, code_dir=str(code), solver=solver, wrapper=False)
    updates = []
    for par, _ in family.params:
        size = int(np.prod(par.shape))
        if size == 1:  # cvxpygen takes a one-element parameter as a scalar
            updates.append(f"            cpg_update_{par.name()}(v[off]);\n            off += 1;")
        else:
            updates.append(f"            for (int i = 0; i < {size}; i++) cpg_update_{par.name()}(i, v[off + i]);\n"
                           f"            off += {size};")
    src = DRIVER.replace("@UPDATES@", "\n".join(updates))
    src = src.replace("@ETA@", "CPG_Result.prim->eta").replace("@ITER@", "CPG_Result.info->iter")
    src = src.replace("@STATUS@", "CPG_Result.info->status")
    # QOCO's tolerances (its default 1e-7): at the harness's 1e-8 the door handle's pose nearest eta's
    # zero crossing (eta = 0.0029 N m) misses the 1e-6 relative check; 1e-9 passes everywhere.
    settings = (f"    cpg_set_solver_abstol({tol!r});\n    cpg_set_solver_reltol({tol!r});" if solver == "QOCO" else "")
    src = src.replace("@SETTINGS@", settings)
    (code / "c" / "src" / "peer_driver.c").write_text(src)
    return code


def build_peer(code, name):
    build = code / "c" / "build"
    cmake = pathlib.Path(sys.executable).parent / "cmake"
    lists = code / "c" / "CMakeLists.txt"
    text = lists.read_text()
    if "peer_driver" not in text:
        text += ("\nadd_executable(peer_driver ${CMAKE_CURRENT_SOURCE_DIR}/src/peer_driver.c)\n"
                 "target_link_libraries(peer_driver cpg)\n")
        lists.write_text(text)
    subprocess.run([str(cmake), "-S", str(code / "c"), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", "-Wno-dev"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run([str(cmake), "--build", str(build), "--target", "peer_driver", "-j", "2"], check=True,
                   stdout=subprocess.DEVNULL)
    exe = next(p for p in build.rglob("peer_driver") if p.is_file() and os.access(p, os.X_OK))
    return exe


def harness_times(binary, paths, work, repeats):
    lst = work / "problems.txt"
    lst.write_text("".join(f"{p}\n" for p in paths))
    out = subprocess.run([str(binary), str(lst), str(repeats)], check=True, capture_output=True, text=True).stdout
    rows = {}
    for line in out.splitlines():
        path, status, eta, iters, solver, us = line.split("\t")
        if status != "optimal":
            sys.exit(f"{path}: the harness says {status}; the peer benchmark times optimal problems only")
        rows[pathlib.Path(path)] = {"eta": float(eta), "iter": int(iters), "solver": solver, "us": float(us)}
    return rows


def peer_times(exe, family, problems, work, name, repeats):
    data = work / f"values_{name}.txt"
    values = [family.flat_values(p) for p in problems]
    with data.open("w") as f:
        f.write(f"{len(values)} {len(values[0])}\n")
        for v in values:
            f.write(" ".join(repr(float(x)) for x in v) + "\n")
    out = subprocess.run([str(exe), str(data), str(repeats)], check=True, capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        eta, it, status, us, solve_only_us = line.split()
        rows.append({"eta": float(eta), "iter": int(it), "status": int(status), "us": float(us),
                     "solve_only_us": float(solve_only_us)})
    return rows


def med(xs):
    return statistics.median(xs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("problems", type=pathlib.Path)
    ap.add_argument("harness_timing", type=pathlib.Path)
    ap.add_argument("work", type=pathlib.Path)
    ap.add_argument("--repeats", type=int, default=50, help="solves of each problem for the medians (C and Rust)")
    ap.add_argument("--fresh-every", type=int, default=10, help="cvxpy built anew on every N-th problem")
    ap.add_argument("--solver", default="QOCO", help="cvxpygen's solver (QOCO, ECOS, CLARABEL)")
    ap.add_argument("--rounds", type=int, default=3, help="turns of the compiled solvers, one after another")
    ap.add_argument("--peer-tol", type=float, default=1e-9, help="QOCO's abstol and reltol")
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)

    paths = sorted(args.problems.rglob("pose_*.toml"))
    groups = collections.OrderedDict()  # label -> paths
    for path in paths:
        scenario = path.relative_to(args.problems).parts[0]
        groups.setdefault(scenario, []).append(path)
    problems = {p: read(p) for p in paths}
    print(f"{len(paths)} problems: " + ", ".join(f"{k} {len(v)}" for k, v in groups.items()), file=sys.stderr)

    families = {}
    for p in paths:
        families.setdefault(structure(problems[p]), []).append(p)
    shapes = []
    built = []
    for fi, (key, members) in enumerate(families.items()):
        fam = Family(key)
        fam.set(problems[members[0]])
        name = f"family{fi}"
        exe = build_peer(generate_peer(fam, name, args.work, args.solver, args.peer_tol), name)
        q_exe, q_values, dims = qocogen_build(fam, [problems[m] for m in members], name, args.work)
        shapes.append(f"{len(members)} problems: n = {dims['n']}, p = {dims['p']} equality rows, m = {dims['m']} cone rows")
        built.append((fam, members, name, exe, q_exe, q_values))
    # The compiled solvers in turns, round after round, so that the machine's load drifts into all alike.
    runs = {"harness": [], "qocogen": [], "cvxpygen": []}
    for _ in range(args.rounds):
        runs["harness"].append(harness_times(args.harness_timing, paths, args.work, args.repeats))
        cpg_round, q_round = {}, {}
        for fam, members, name, exe, q_exe, q_values in built:
            cpg_round.update(zip(members, peer_times(exe, fam, [problems[m] for m in members], args.work, name, args.repeats)))
            q_round.update(zip(members, qocogen_run(q_exe, q_values, args.repeats, args.peer_tol)))
        runs["cvxpygen"].append(cpg_round)
        runs["qocogen"].append(q_round)
    harness, peer, qgen = combine(runs["harness"]), combine(runs["cvxpygen"]), combine(runs["qocogen"])
    cvx = {}
    fresh = {}
    for fam, members, name, exe, q_exe, q_values in built:
        for j, path in enumerate(members):
            fam.set(problems[path])
            t0 = time.perf_counter()
            fam.problem.solve(solver=cp.CLARABEL)
            t1 = time.perf_counter()
            stats = fam.problem.solver_stats
            cvx[path] = {"eta": float(fam.eta.value), "us": (t1 - t0) * 1e6, "iter": stats.num_iters,
                         "clarabel_us": stats.solve_time * 1e6, "status": fam.problem.status}
            if j % args.fresh_every == 0:
                t0 = time.perf_counter()
                prob, eta = fresh_problem(problems[path])
                t1 = time.perf_counter()
                fresh[path] = {"eta": float(eta.value), "us": (t1 - t0) * 1e6, "status": prob.status}

    # Same problem or no timing: every eta against the harness's.
    worst = collections.defaultdict(float)
    bad = []
    for path in paths:
        ref = harness[path]["eta"]
        for label, rows in (("qocogen", qgen), ("cvxpygen", peer), ("cvxpy", cvx), ("cvxpy fresh", fresh)):
            if path not in rows:
                continue
            e = rel_err(rows[path]["eta"], ref)
            worst[label] = max(worst[label], e)
            if e > REL_TOL:
                bad.append(f"{path}: {label} eta {rows[path]['eta']!r}, the harness's {ref!r} (relative {e:.1e})")
    if bad:
        print("\n".join(bad), file=sys.stderr)
        sys.exit(f"{len(bad)} eta differ from the harness's by more than {REL_TOL:g} relative: no timing is printed")

    versions = {m: md.version(m) for m in ("cvxpy", "cvxpygen", "qocogen", "clarabel", "qoco", "numpy")}
    cc = subprocess.run(["cc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"Peers: qocogen {versions['qocogen']} (QOCO's generated custom solver, Ruiz equilibration on) and cvxpygen "
          f"{versions['cvxpygen']} with QOCO {versions['qoco']}, both at tolerances {args.peer_tol:g}, built with {cc} "
          f"-O3; cvxpy {versions['cvxpy']} with Clarabel {versions['clarabel']} (Python {platform.python_version()}, "
          f"numpy {versions['numpy']}). The peers' cone problems: " + "; ".join(shapes) + ".")
    print(f"Medians over the problems of each problem's median of {args.repeats} solves, the median of "
          f"{args.rounds} rounds taken in turns (harness, generated C: new data and solve); cvxpy one solve a problem, built anew on every {args.fresh_every}-th problem.")
    print("Every eta checked against the harness's: worst relative difference "
          + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()) + f" (at most {REL_TOL:g}).")
    print()
    print("| problems | solver | solve | iterations | per iteration | solve / harness's | per iteration / harness's |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    groups["all"] = paths
    def fmt(us):
        return f"{us / 1e3:.2f} ms" if us >= 1e3 else f"{us:.1f} us"
    for label, ps in groups.items():
        h_us = med([harness[p]["us"] for p in ps])
        h_per = med([harness[p]["us"] / harness[p]["iter"] for p in ps])
        solvers = [("harness", harness, "us"), ("qocogen (generated C)", qgen, "us"),
                   ("cvxpygen + QOCO (generated C)", peer, "us"), ("cvxpy + Clarabel, `problem.solve`", cvx, "us")]
        for name, rows, key in solvers:
            us = med([rows[p][key] for p in ps])
            it = med([rows[p]["iter"] for p in ps])
            per = med([rows[p][key] / rows[p]["iter"] for p in ps])
            print(f"| {label} ({len(ps)}) | {name} | {fmt(us)} | {it:g} | {fmt(per)} | {us / h_us:.2f} | {per / h_per:.2f} |")
        f_us = med([fresh[p]["us"] for p in ps if p in fresh])
        print(f"| {label} ({len(ps)}) | cvxpy + Clarabel, built anew | {fmt(f_us)} | | | {f_us / h_us:.0f} | |")
    print()
    so = {label: med([peer[p]["solve_only_us"] for p in ps]) for label, ps in groups.items()}
    print("cvxpygen's `cpg_solve` again on unchanged data (no new parameters): "
          + ", ".join(f"{k} {v:.1f} us" for k, v in so.items()) + ".")
    hs = collections.Counter(harness[p]["solver"] for p in paths)
    print("Harness solver used: " + ", ".join(f"{k} {v}" for k, v in hs.items())
          + f"; Clarabel's own time inside cvxpy's solve: median {med([cvx[p]['clarabel_us'] for p in paths]):.0f} us.")




QOCOGEN_DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "qoco_custom.h"

""" + C_TIMING + r"""static int read_n(FILE *f, double *v, int n) {
    for (int i = 0; i < n; i++) if (fscanf(f, "%lf", &v[i]) != 1) return 0;
    return 1;
}
int main(int argc, char **argv) {
    FILE *f = fopen(argv[1], "r");
    int repeats = atoi(argv[2]);
    double tol = atof(argv[3]);
    int n_problems, na, ng, nb, nh;
    if (!f || fscanf(f, "%d %d %d %d %d", &n_problems, &na, &ng, &nb, &nh) != 5) return 2;
    double *a = malloc(sizeof(double) * (na + 1)), *g = malloc(sizeof(double) * (ng + 1));
    double *b = malloc(sizeof(double) * (nb + 1)), *h = malloc(sizeof(double) * (nh + 1));
    double *t = malloc(sizeof(double) * repeats);
    static Workspace work;
    load_data(&work);
    set_default_settings(&work);
    work.settings.abstol = tol;
    work.settings.reltol = tol;
    for (int p = 0; p < n_problems; p++) {
        if (!read_n(f, a, na) || !read_n(f, g, ng) || !read_n(f, b, nb) || !read_n(f, h, nh)) return 2;
        for (int r = 0; r < repeats; r++) {
            double t0 = now_us();
            update_A(&work, a);
            update_G(&work, g);
            update_b(&work, b);
            update_h(&work, h);
            qoco_custom_solve(&work);
            t[r] = now_us() - t0;
        }
        qsort(t, repeats, sizeof(double), cmp);
        printf("%.17e %d %d %.4f\n", -work.sol.obj, work.sol.iters, (int)work.sol.status, t[repeats / 2]);
    }
    return 0;
}
"""


def qocogen_build(family, problems, name, work, ruiz=True):
    """qocogen's custom solver for one family: the cone data of every problem (cvxpy's
    canonicalization for Clarabel, A x + s = b, split into QOCO's A x = b and G x + s = h) on
    the union of their sparsity patterns, the solver generated for it and compiled with cc;
    returns the driver, its data file and the cone problem's sizes."""
    import scipy.sparse as sp
    import qocogen

    datas = []
    for p in problems:
        family.set(p)
        data, _, _ = family.problem.get_problem_data(cp.CLARABEL)
        datas.append(data)
    dims = datas[0]["dims"]
    z, l, q = dims.zero, dims.nonneg, list(dims.soc)
    c = datas[0]["c"]
    pattern = sum(abs(d["A"]) for d in datas).tocsc()
    pattern.data[:] = 1.0
    pattern.sort_indices()

    rows = pattern.indices
    cols = np.repeat(np.arange(pattern.shape[1]), np.diff(pattern.indptr))

    def on_pattern(m):
        """m's values at every entry of the union's pattern (explicit zeros kept)."""
        out = pattern.copy()
        out.data = sp.csc_matrix(m).toarray()[rows, cols]
        return out

    split = []
    for d in datas:
        full = on_pattern(d["A"])
        split.append((full[:z].tocsc(), full[z:].tocsc(), d["b"][:z], d["b"][z:]))
    a0, g0, b0, h0 = split[0]
    n = pattern.shape[1]
    m = g0.shape[0]
    out_dir = work / f"qocogen_{name}"
    out_dir.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):
        qocogen.generate_solver(n, m, z, None, c, a0, b0, g0, h0, l, len(q), q, output_dir=str(out_dir), name="qoco_custom", generate_ruiz=ruiz)
    src = out_dir / "qoco_custom"
    (src / "peer_driver.c").write_text(QOCOGEN_DRIVER)
    exe = out_dir / "peer_driver"
    sources = [str(s) for s in src.glob("*.c") if s.name != "runtest.c"]
    subprocess.run(["cc", "-O3", "-o", str(exe), "-I", str(src)] + sources + ["-lm"], check=True)
    values = work / f"qocogen_values_{name}.txt"
    with values.open("w") as f:
        f.write(f"{len(split)} {a0.nnz} {g0.nnz} {len(b0)} {len(h0)}\n")
        for a, g, b, h in split:
            # the generated update_* take the CSC values in the pattern's order
            for arr in (a.data, g.data, b, h):
                f.write(" ".join(repr(float(x)) for x in arr) + "\n")
    return exe, values, {"n": n, "m": m, "p": z}


def qocogen_run(exe, values, repeats, tol):
    out = subprocess.run([str(exe), str(values), str(repeats), repr(tol)], check=True, capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        eta, it, status, us = line.split()
        rows.append({"eta": float(eta), "iter": int(it), "status": int(status), "us": float(us)})
    return rows


def combine(rounds):
    """Each problem's times: the median over the rounds (the rest from the last round)."""
    out = {}
    for path, row in rounds[-1].items():
        row = dict(row)
        for key in ("us", "solve_only_us"):
            if key in row:
                row[key] = statistics.median(r[path][key] for r in rounds)
        out[path] = row
    return out


if __name__ == "__main__":
    main()
