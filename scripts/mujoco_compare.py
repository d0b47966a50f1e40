#!/usr/bin/env python3
"""A second opinion from MuJoCo on the harness's simulation check (docs/mujoco.md).

For each scenario given: `harness run` (results.json, or --results DIR of an
earlier run), then for every pose the harness simulated with the bracket
check, `harness export-mjcf` writes the pose as an MJCF model, MuJoCo loads
it and runs the bracket check of docs/simulation.md on its own physics, and
the two verdicts are compared pose by pose. Prints per scenario how many
poses agree, and each disagreeing pose with both reasons; exits 1 when a
scenario agrees on fewer poses than --min-agreement (default 0: report only).

The `mujoco` package comes from PyPI: the script creates a virtual
environment (default ~/.cache/grasp-harness/venv-mujoco), installs it there
and runs itself again inside it, unless `import mujoco` already works.

    python3 scripts/mujoco_compare.py scenarios/door_handle.toml scenarios/jar_lid.toml
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

MUJOCO_REQUIREMENT = os.environ.get("GRASP_MUJOCO_REQUIREMENT", "mujoco==4.2.0")
DEFAULT_VENV = Path.home() / ".cache" / "grasp-harness" / "venv-mujoco"
REPO = Path(__file__).resolve().parent.parent
# how long the object settles under the loads on its contacts before each run, s (--settle-s)
SETTLE_S = 0.5
# a MuJoCo contact farther than this from every contact the metric has on its support is not the metric's (m)
CONTACT_MATCH_M = 0.01
# a gap below this at the start counts as touching (m), as the harness's TOUCHING_M
TOUCHING_M = 1e-4


def ensure_mujoco(venv):
    """Imports mujoco, or installs it into `venv` and runs this script again there."""
    try:
        import mujoco  # noqa: F401
        return
    except ImportError:
        pass
    if os.environ.get("GRASP_MUJOCO_REEXEC"):
        sys.exit(f"error: mujoco is not importable in {sys.executable} even after installing {MUJOCO_REQUIREMENT}")
    python = venv / "bin" / "python"
    if not python.exists():
        print(f"creating {venv} and installing {MUJOCO_REQUIREMENT} from PyPI", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    probe = subprocess.run([str(python), "-c", "import mujoco"], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([str(python), "-m", "pip", "install", "-q", MUJOCO_REQUIREMENT], check=True)
    env = dict(os.environ, GRASP_MUJOCO_REEXEC="1")
    os.execve(str(python), [str(python), *sys.argv], env)


class Run:
    """One run of the object under the pose's loads and a resistance `r` along the task."""

    def __init__(self, model, check, r, n_steps, stop_after=None):
        import mujoco
        import numpy as np
        self.mj, self.np = mujoco, np
        self.m, self.c = model, check
        self.d = mujoco.MjData(model)
        m, d = self.m, self.d
        self.body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
        for name in check["constant_actuators"]:
            d.ctrl[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)] = 1.0
        d.ctrl[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, check["resistance_actuator"])] = r
        task = check["task"]
        self.wf = np.array(task["unit_wrench_world"][:3])
        self.wm = np.array(task["unit_wrench_world"][3:])
        # a support's geoms are named support:NAME (support:NAME_i for a compound's parts)
        self.geom_support = {}
        for g in range(m.ngeom):
            name = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "").removeprefix("support:")
            if name in check["supports"]:
                self.geom_support[g] = name
            elif name.rsplit("_", 1)[0] in check["supports"]:
                self.geom_support[g] = name.rsplit("_", 1)[0]
        self.env = check["environment"]
        self.env_sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, e["site"]) for e in self.env]
        mujoco.mj_forward(m, d)
        dt = m.opt.timestep
        if self.geom_support:
            # MuJoCo's soft contacts reach their static depth under the loads far slower than rapier's
            # (velocities zeroed after every step: 10-50 um after 0.5 s, 2-8 um after the harness's 20 ms)
            for _ in range(max(check["settings"]["settle_steps"], round(SETTLE_S / dt))):
                mujoco.mj_step(m, d)
                d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
        self.pos0 = d.xpos[self.body].copy()
        self.quat0 = d.xquat[self.body].copy()
        self.sites0 = [d.site_xpos[s].copy() for s in self.env_sites]
        self.start_contacts = self.object_contacts()
        self.s = 0.0
        self.max_slip = [0.0] * len(self.env)
        self.max_sep = [0.0] * len(self.env)
        self.force = [np.zeros(3) for _ in self.env]
        self.unmodelled_force = 0.0
        self.total_normal = 0.0
        self.closed = None
        self.rate_window = None
        self.qvel_window = None
        self.n_window = max(1, round(check["settings"]["accel_window_s"] / dt))
        self.steps_run = 0
        motion_step = check.get("motion_step")
        for k in range(1, n_steps + 1):
            mujoco.mj_step(m, d)
            self.steps_run = k
            self.s += self.rate() * dt
            self.track(k, k <= self.n_window)
            if k == self.n_window:
                self.rate_window = self.rate()
                self.qvel_window = d.qvel.copy()
            if stop_after is not None and k >= self.n_window and motion_step and abs(self.s) > motion_step:
                break

    def twist_world(self):
        """The body's twist at the world origin: (v, omega)."""
        np, d = self.np, self.d
        r = np.zeros(6)
        self.mj.mj_objectVelocity(self.m, d, self.mj.mjtObj.mjOBJ_BODY, self.body, r, 0)
        omega, v_com = r[:3], r[3:]
        return v_com - np.cross(omega, d.xipos[self.body]), omega

    def rate(self):
        v, omega = self.twist_world()
        return float(self.wf @ v + self.wm @ omega)

    def object_contacts(self):
        """The object's contacts with the supports: (support name, world point, normal into the object, dist, force)."""
        np, mj, m, d = self.np, self.mj, self.m, self.d
        out = []
        for i in range(d.ncon):
            con = d.contact[i]
            g1, g2 = int(con.geom1), int(con.geom2)
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            if self.body not in (b1, b2):
                continue
            other = g2 if b1 == self.body else g1
            if other not in self.geom_support:
                continue
            frame = np.array(con.frame).reshape(3, 3)
            normal = frame[0] if b2 == self.body else -frame[0]  # from geom1 to geom2: into the object
            f = np.zeros(6)
            if con.efc_address >= 0:
                mj.mj_contactForce(m, d, i, f)
            # the force on the object, world: the contact frame's rows are its axes
            force_world = frame.T @ f[:3] * (1.0 if b2 == self.body else -1.0)
            out.append((self.geom_support[other], np.array(con.pos), normal, float(con.dist), force_world,
                        con.efc_address >= 0))
        return out

    def modelled(self, support, point):
        np, d = self.np, self.d
        for e, s in zip(self.env, self.env_sites):
            if e["support"] in (None, support) and np.linalg.norm(d.site_xpos[s] - point) <= CONTACT_MATCH_M:
                return True
        return False

    def track(self, k, in_window):
        np, d = self.np, self.d
        for j, (e, s) in enumerate(zip(self.env, self.env_sites)):
            disp = d.site_xpos[s] - self.sites0[j]
            n = np.array(e["normal_world"])
            along = float(disp @ n)
            self.max_sep[j] = max(self.max_sep[j], along)
            self.max_slip[j] = max(self.max_slip[j], float(np.linalg.norm(disp - along * n)))
        motion = self.c["task"]["motion_twist_world"]
        for support, point, normal, dist, force, active in self.object_contacts():
            nearest = self.nearest_env(support, point)
            if in_window and active:
                fn = float(force @ normal)
                self.total_normal += max(fn, 0.0)
                if nearest is None:
                    self.unmodelled_force += max(fn, 0.0)
                else:
                    self.force[nearest] += force
            if nearest is None and motion is not None and self.closed is None and dist <= 0.0:
                v = np.array(motion[:3]) + np.cross(np.array(motion[3:]), point)
                started = any(np.linalg.norm(p - point) < 2e-3 and dd <= 0.0 for _, p, _, dd, _, _ in self.start_contacts)
                if float(v @ normal) < -1e-9 and not started:
                    self.closed = (k * self.m.opt.timestep, point)

    def nearest_env(self, support, point):
        np, d = self.np, self.d
        best, best_d = None, CONTACT_MATCH_M
        for j, (e, s) in enumerate(zip(self.env, self.env_sites)):
            if e["support"] not in (None, support):
                continue
            dd = float(np.linalg.norm(d.site_xpos[s] - point))
            if dd <= best_d:
                best, best_d = j, dd
        return best

    def accel(self):
        return self.rate_window / (self.n_window * self.m.opt.timestep)

    def holding(self):
        return [j for j, e in enumerate(self.env) if e["mode"] == "sticking" and e["friction"] > 0.0]


def substep(model, n):
    """MuJoCo at a step n times shorter than the harness's, its stiff constraints' time constant with it
    (two steps: the contacts with the supports, the joints' dry friction, a screw's thread)."""
    if n == 1:
        return
    hard = 2.0 * model.opt.timestep
    model.opt.timestep /= n
    for solref in (model.geom_solref, model.dof_solref, model.eq_solref):
        for row in solref:
            if abs(row[0] - hard) < 1e-12:
                row[0] = hard / n


def effective_inertia(model, data, body, twist):
    """xi^T M xi from MuJoCo's own mass, centre of mass and inertia of the body."""
    import numpy as np
    v, omega = np.array(twist[:3]), np.array(twist[3:])
    com = data.xipos[body]
    v_com = v + np.cross(omega, com)
    rot = data.ximat[body].reshape(3, 3)
    inertia_world = rot @ np.diag(model.body_inertia[body]) @ rot.T
    return float(model.body_mass[body] * v_com @ v_com + omega @ inertia_world @ omega)


def free_accel_error(model, check, forward, eta, r):
    """A free body: its spatial acceleration against (eta - r) M^-1 w, in M's norm, over |eta M^-1 w|."""
    import mujoco
    import numpy as np
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    # M^-1 w: the resistance actuator alone with control -1 applies +w
    d.ctrl[:] = 0.0
    d.ctrl[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, check["resistance_actuator"])] = -1.0
    saved = model.opt.gravity.copy()
    model.opt.gravity[:] = 0.0
    mujoco.mj_forward(model, d)
    model.opt.gravity[:] = saved
    unit = d.qacc.copy()
    full = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, d, full)  # MuJoCo 4
    except TypeError:
        mujoco.mj_fullM(model, full, d.qM)  # MuJoCo 3
    measured = forward.qvel_window / (forward.n_window * model.opt.timestep)
    err = measured - (eta - r) * unit
    scale = abs(eta) * math.sqrt(max(unit @ full @ unit, 1e-300))
    return math.sqrt(max(err @ full @ err, 0.0)) / scale


def driven_into(run, motion):
    """Contacts the metric does not have, touching at the start, that the task motion drives the object into."""
    import numpy as np
    if motion is None:
        return []
    out = []
    for support, point, normal, dist, _, _ in run.start_contacts:
        v = np.array(motion[:3]) + np.cross(np.array(motion[3:]), point)
        if dist <= TOUCHING_M and run.nearest_env(support, point) is None and float(v @ normal) < -1e-9:
            out.append(point)
    return out


def bracket(model, check):
    """The bracket check of docs/simulation.md in MuJoCo: (verdict kind, reason, effective inertia)."""
    import mujoco
    s = check["settings"]
    eta = check["eta"]
    delta, tol = s["bracket_delta"], s["bracket_tolerance"]
    dt = model.opt.timestep
    n_steps = max(1, round(s["horizon_s"] / dt))
    constraint = check["task"]["constraint"]
    motion = check["task"]["motion_twist_world"]
    constrained = constraint in ("hinge", "slide", "screw", "sticking_axis", "sliding_as_modelled")
    # the model's pose decides the inertia, as in the harness (not the pose settling leaves)
    at_pose = mujoco.MjData(model)
    mujoco.mj_forward(model, at_pose)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    i_eff = effective_inertia(model, at_pose, body, motion) if motion is not None else None
    unit = check["task"]["unit"]
    if eta <= 0.0:
        run = Run(model, check, 0.0, n_steps)
        if run.s > s["motion_tolerance"]:
            return "fail", f"eta = {eta:.4f} <= 0 but it moved {run.s:.3e} {unit} forward", i_eff
        return "pass", f"eta = {eta:.4f} <= 0 and it did not move forward ({run.s:.3e} {unit})", i_eff
    fwd = Run(model, check, (1.0 - delta) * eta, n_steps, stop_after=True)
    bwd = Run(model, check, (1.0 + delta) * eta, n_steps, stop_after=True)
    findings = []
    scale = eta / i_eff if i_eff and i_eff > 0 else None
    horizon = fwd.steps_run * dt
    resolution = 0.5 * tol * scale * horizon ** 2 if scale else 0.0
    floor = max(resolution, s["motion_tolerance"]) if check["environment"] or fwd.geom_support else resolution
    free = constraint == "free" and not fwd.geom_support and not check["environment"]
    if free:
        for name, run, r in (("forward", fwd, (1 - delta) * eta), ("backward", bwd, (1 + delta) * eta)):
            err = free_accel_error(model, check, run, eta, r)
            if err > tol:
                findings.append(f"{name}: spatial acceleration off (eta - r) M^-1 w by {err * 100:.2f}% (> {tol * 100:.1f}%)")
    if constrained and scale:
        a, expected = fwd.accel(), delta * eta / i_eff
        err = abs(a - expected) / scale
        if err > tol:
            findings.append(f"forward: acceleration {a:.4f} vs delta eta/I = {expected:.4f} {unit}/s² "
                            f"(off by {err * 100:.2f}% of eta/I)")
        if bwd.accel() > tol * scale:
            findings.append(f"backward: accelerated forward at {bwd.accel():.4f} {unit}/s² against a resistance above eta")
    elif not free:
        if fwd.s <= floor:
            findings.append(f"forward: did not move forward ({fwd.s:.3e} {unit} <= {floor:.3e})")
        if bwd.s > floor:
            findings.append(f"backward: moved forward {bwd.s:.3e} {unit} against a resistance above eta")
    slip_tol, sep_tol = s["slip_tolerance_m"], s["slip_tolerance_m"]
    for j in fwd.holding():
        if fwd.max_slip[j] > slip_tol:
            findings.append(f"forward: {fwd.env[j]['name']} slipped {fwd.max_slip[j] * 1e3:.3f} mm")
        if fwd.max_sep[j] > sep_tol:
            findings.append(f"forward: {fwd.env[j]['name']} separated {fwd.max_sep[j] * 1e3:.3f} mm")
    for j, e in enumerate(fwd.env):
        force = fwd.force[j] / fwd.n_window
        n = force @ fwd.np.array(e["normal_world"])
        if e["mode"] == "separating" and n > 0.02 * fwd.total_normal / fwd.n_window + 1e-3:
            findings.append(f"forward: {e['name']} should come apart but carries {n:.3f} N")
        if e["mode"] == "sliding" and n > 1e-6 and e["friction"] > 0:
            ratio = fwd.np.linalg.norm(force - n * fwd.np.array(e["normal_world"])) / n
            if abs(ratio - e["friction"]) > 0.1 * e["friction"]:
                findings.append(f"forward: {e['name']} slides with |f_t|/f_n = {ratio:.3f}, not mu = {e['friction']:.3f}")
    if not findings and fwd.closed is None:
        return "pass", f"eta = {eta:.4f} bracketed (forward {fwd.accel():.4f}, backward {bwd.accel():.4f} {unit}/s²)", i_eff
    if not findings:
        t, p = fwd.closed
        return ("model_disagrees", f"bracketed over the window, but a contact the metric does not model closes at "
                f"{t * 1e3:.1f} ms at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m", i_eff)
    why = None
    if constraint == "sliding_contacts":
        why = "the task motion slides the contacts the metric holds sticking"
    elif fwd.unmodelled_force > 0.02 * fwd.total_normal + 1e-3 * fwd.n_window:
        why = (f"the support carries {fwd.unmodelled_force / fwd.n_window:.3f} N at points the metric does not model "
               f"(of {fwd.total_normal / fwd.n_window:.3f} N)")
    elif fwd.closed is not None:
        why = f"a contact the metric does not model closes at {fwd.closed[0] * 1e3:.1f} ms"
    elif driven_into(fwd, motion):
        points = driven_into(fwd, motion)
        p = points[0]
        why = (f"the task motion drives the object into the support at {len(points)} contact point(s) the metric does "
               f"not model (first at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m)")
    if why:
        return "model_disagrees", f"eta = {eta:.4f}: {'; '.join(findings)}; {why}", i_eff
    return "fail", f"eta = {eta:.4f}: {'; '.join(findings)}", i_eff


def harness_results(harness, scenario, results_dir, work):
    """results.json of the scenario: from --results, or from a fresh `harness run`."""
    if results_dir:
        for c in Path(results_dir).glob("*/results.json"):
            r = json.loads(c.read_text())
            if Path(r.get("file", "")).name == Path(scenario).name:
                return r
    out = work / "run"
    subprocess.run([harness, "run", str(scenario), "--out", str(out), "--no-log", "--no-plots"],
                   check=False, stdout=subprocess.DEVNULL)
    for c in out.glob("*/results.json"):
        r = json.loads(c.read_text())
        if Path(r.get("file", "")).name == Path(scenario).name:
            return r
    sys.exit(f"error: harness run {scenario} wrote no results.json under {out}")


def compare_scenario(harness, scenario, results_dir, work, verbose, substeps, self_check):
    import mujoco
    results = harness_results(harness, scenario, results_dir, work)
    counts = {"compared": 0, "agree": 0, "not_compared": 0, "loaded": 0, "self_checked": 0, "self_passed": 0}
    rows = []
    inertia_err = 0.0
    for case in results["cases"]:
        details = case.get("simulation", {}).get("details", {})
        for p in details.get("poses", []):
            if "bracket" not in p and "eta" not in p:
                counts["not_compared"] += 1
                rows.append((case["id"], p["index"], "not compared", "a blocked pose (no fingers to export)"))
                continue
            xml = work / f"{case['id'].replace('/', '_')}_pose{p['index']}.xml"
            done = subprocess.run([harness, "export-mjcf", str(scenario), "--case", case["id"], "--pose", str(p["index"]),
                                   "-o", str(xml)], capture_output=True, text=True)
            if done.returncode != 0:
                counts["not_compared"] += 1
                rows.append((case["id"], p["index"], "not exported", done.stderr.strip()))
                continue
            model = mujoco.MjModel.from_xml_path(str(xml))
            counts["loaded"] += 1
            substep(model, substeps)
            adr = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "grasp:check")
            text = model.text_data[model.text_adr[adr]:model.text_adr[adr] + model.text_size[adr] - 1].decode()
            check = json.loads(text)
            if check["timed"] is not None:
                counts["not_compared"] += 1
                rows.append((case["id"], p["index"], "not compared", "a timed pose (this script checks poses from rest)"))
                continue
            kind, reason, i_eff = bracket(model, check)
            if self_check and check["eta"] > 0 and kind == "pass":
                # the check must be able to fail: with eta overstated or understated by 5% no pose may pass
                for scale in (1.05, 0.95):
                    off = dict(check, eta=check["eta"] * scale)
                    counts["self_checked"] += 1
                    if bracket(model, off)[0] == "pass":
                        counts["self_passed"] += 1
                        rows.append((case["id"], p["index"], f"self-check: passes with eta x {scale}", reason))
            if i_eff is not None and p.get("effective_inertia"):
                inertia_err = max(inertia_err, abs(i_eff - p["effective_inertia"]) / p["effective_inertia"])
            harness_kind = p["verdict"]["kind"]
            counts["compared"] += 1
            if kind == harness_kind:
                counts["agree"] += 1
                if verbose:
                    rows.append((case["id"], p["index"], f"agree: {kind}", reason))
            else:
                rows.append((case["id"], p["index"], f"harness {harness_kind}, mujoco {kind}",
                             f"mujoco: {reason} | harness: {p['verdict']['reason']}"))
            xml.unlink()
            for mesh in work.glob(f"{xml.stem}.*.obj"):
                mesh.unlink()
    return results["scenario"], counts, rows, inertia_err


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenarios", nargs="+", help="scenario files")
    parser.add_argument("--harness", default=None, help="the harness binary (default: target/release/harness, else PATH)")
    parser.add_argument("--results", default=None, help="an earlier `harness run --out DIR` (default: run it now)")
    parser.add_argument("--venv", default=str(DEFAULT_VENV), help=f"the virtual environment for mujoco (default {DEFAULT_VENV})")
    parser.add_argument("--min-agreement", type=float, default=0.0, help="exit 1 below this fraction of agreeing poses")
    parser.add_argument("--substeps", type=int, default=4,
                        help="MuJoCo steps per step of the harness (default 4: 0.25 ms at the harness's 1 ms)")
    parser.add_argument("--settle-s", type=float, default=SETTLE_S,
                        help=f"how long the object settles on its contacts before each run (default {SETTLE_S} s)")
    parser.add_argument("--self-check", action="store_true",
                        help="also run every pose MuJoCo passes with eta 5%% too high and too low: none may pass")
    parser.add_argument("--verbose", action="store_true", help="print every pose, not only the disagreements")
    args = parser.parse_args()
    ensure_mujoco(Path(args.venv))
    globals()["SETTLE_S"] = args.settle_s
    import mujoco
    harness = args.harness
    if harness is None:
        target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "release" / "harness"
        harness = str(target) if target.exists() else "harness"
    print(f"MuJoCo {mujoco.__version__}; harness {harness}; {args.substeps} MuJoCo steps per harness step")
    worst = 1.0
    with tempfile.TemporaryDirectory(prefix="mujoco-compare-") as tmp:
        for scenario in args.scenarios:
            work = Path(tmp) / Path(scenario).stem
            work.mkdir()
            name, c, rows, inertia_err = compare_scenario(harness, scenario, args.results, work, args.verbose,
                                                         args.substeps, args.self_check)
            share = c["agree"] / c["compared"] if c["compared"] else 1.0
            worst = min(worst, share)
            print(f"{name}: {c['agree']}/{c['compared']} poses agree ({share * 100:.1f}%), {c['loaded']} models loaded, "
                  f"{c['not_compared']} not compared; effective inertia within {inertia_err:.1e} of the harness's")
            if args.self_check:
                print(f"  self-check: {c['self_checked'] - c['self_passed']} of {c['self_checked']} runs with eta off by "
                      f"5% do not pass")
            skipped = {}
            for case, pose, what, why in rows:
                if what.startswith("not ") and not args.verbose:
                    skipped[why] = skipped.get(why, 0) + 1
                    continue
                print(f"  {case} pose {pose}: {what}: {why}")
            for why, n in skipped.items():
                print(f"  not compared: {n} poses: {why}")
    return 1 if worst < args.min_agreement else 0


if __name__ == "__main__":
    sys.exit(main())
