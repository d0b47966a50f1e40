"""solve_batch: a batch equals a loop of solve() on the same numbers, bit for
bit; the paper's grids equal Scenario.evaluate; bad arrays raise InputError
naming the array and the index; Ctrl-C interrupts a long batch."""

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import grasp_harness as gh
from conftest import REPO

DOOR = REPO / "tests" / "problems" / "door_handle_x005_t10.toml"


def door_arrays(n, seed=1):
    """n door-handle poses: x_c in [0, 0.2] m, theta in [0, 60] degrees."""
    rng = np.random.default_rng(seed)
    x_c = rng.uniform(0.0, 0.2, n)
    theta = rng.uniform(0.0, np.radians(60.0), n)
    positions = np.zeros((n, 3, 3))
    positions[:, 0] = np.stack([x_c, np.full(n, 0.02), np.zeros(n)], axis=1)
    positions[:, 1] = np.stack([x_c, np.full(n, -0.02), np.zeros(n)], axis=1)
    fixed = np.zeros((n, 3, 6))
    fixed[:, 2, 5] = 0.6 * theta
    return x_c, theta, {"positions": positions, "fixed": fixed}


def door_dict(positions, fixed, mu=0.2):
    finger = lambda name, p, ny: {  # noqa: E731
        "name": name, "position": p, "normal": [0.0, ny, 0.0], "tangent": [1.0, 0.0, 0.0],
        "model": "sfce", "mu": mu, "e": [1.0, 1.0, 0.03], "fn_max": 20.0,
    }
    return {
        "task": {"direction": [0.0, 0.0, -1.0], "point": [0.0, 0.0, 0.0], "pitch": "inf"},
        "finger": [finger("c1", positions[0], -1.0), finger("c2", positions[1], 1.0)],
        "environment": [{"name": "hinge", "model": "fixed", "position": positions[2], "normal": [0.0, 0.0, 1.0],
                         "tangent": [1.0, 0.0, 0.0], "fixed": {"mz": fixed[2, 5]}}],
    }


def test_a_batch_equals_a_loop_of_solve():
    x_c, theta, arrays = door_arrays(300)
    batch = gh.solve_batch(DOOR, wrenches=True, **arrays)
    assert batch.eta.shape == (300,) and batch.status.dtype == np.uint8 and len(batch) == 300
    assert batch.contacts == ["c1", "c2", "hinge"]
    for i in range(300):
        s = gh.solve(door_dict(arrays["positions"][i].tolist(), arrays["fixed"][i]))
        assert batch.eta[i] == s.eta, i
        assert gh.STATUS_NAMES[batch.status[i]] == s.status
        assert batch.iterations[i] == s.iterations
        np.testing.assert_array_equal(batch.wrenches[i], s.wrenches_contact)
    closed = 20 * (x_c + 0.004) + 20 * np.maximum(0, 0.004 - x_c) - 0.6 * theta
    np.testing.assert_allclose(batch.eta, closed, atol=1e-6)


def test_broadcasting_and_every_array():
    n = 50
    _, _, arrays = door_arrays(n, seed=2)
    rng = np.random.default_rng(3)
    mu = rng.uniform(0.1, 0.5, (n, 3))
    e = np.tile([1.0, 1.0, 0.03], (n, 3, 1))
    fn_max = np.tile([20.0, 20.0, np.inf], (n, 1))
    fn_min = np.full((n, 3), -np.inf)
    normals = np.tile([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], (n, 1, 1))
    tangents = np.tile([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], (n, 1, 1))
    direction = np.tile([0.0, 0.0, -2.0], (n, 1))
    point = np.zeros((n, 3))
    pitch = np.full(n, np.inf)
    external = np.zeros((n, 6))
    full = gh.solve_batch(DOOR, mu=mu, e=e, fn_min=fn_min, fn_max=fn_max, normals=normals, tangents=tangents,
                          task_direction=direction, task_point=point, task_pitch=pitch, external=external, **arrays)
    for i in range(0, n, 7):
        d = door_dict(arrays["positions"][i].tolist(), arrays["fixed"][i])
        for k in range(2):
            d["finger"][k]["mu"] = mu[i, k]
        assert full.eta[i] == gh.solve(d).eta
    # an array without the batch dimension is every problem's
    shared = gh.solve_batch(DOOR, mu=np.array([0.3, 0.3, 0.0]), **arrays)
    same = gh.solve_batch(DOOR, mu=np.tile([0.3, 0.3, 0.0], (n, 1)), **arrays)
    np.testing.assert_array_equal(shared.eta, same.eta)
    # a list is a float64 array
    listed = gh.solve_batch(DOOR, positions=arrays["positions"].tolist(), fixed=arrays["fixed"])
    np.testing.assert_array_equal(listed.eta, gh.solve_batch(DOOR, **arrays).eta)
    # a template dict, and a non-contiguous array
    wide = np.zeros((n, 3, 6))
    wide[:, :, :3] = arrays["positions"]
    view = gh.solve_batch(door_dict([[0.05, 0.02, 0], [0.05, -0.02, 0], [0, 0, 0]], np.zeros((3, 6))),
                          positions=wide[:, :, :3], fixed=arrays["fixed"])
    np.testing.assert_array_equal(view.eta, gh.solve_batch(DOOR, **arrays).eta)


def test_jobs_do_not_change_the_numbers():
    _, _, arrays = door_arrays(5000, seed=4)
    one = gh.solve_batch(DOOR, jobs=1, **arrays)
    two = gh.solve_batch(DOOR, jobs=2, **arrays)
    every = gh.solve_batch(DOOR, **arrays)
    np.testing.assert_array_equal(one.eta, two.eta)
    np.testing.assert_array_equal(one.eta, every.eta)


@pytest.mark.parametrize("name", ["door_handle", "cuboid_pivot", "cuboid_slide"])
def test_the_papers_grids_equal_the_scenario(name):
    evaluation = gh.Scenario.load(REPO / "scenarios" / f"{name}.toml").evaluate()
    for case in evaluation:
        template, arrays = gh.batch_arrays(case.problems())
        assert arrays["positions"].shape[0] == len(case.eta)
        batch = gh.solve_batch(template, **arrays)
        np.testing.assert_array_equal(batch.status, case.status)
        ok = ~np.isnan(case.eta)
        # not to the bit: the run reuses clarabel's solver between the poses of
        # a case where a batch solves each afresh (as `harness solve` does), and
        # the frames are rebuilt from their axes; to the solver's tolerance
        np.testing.assert_allclose(batch.eta[ok], case.eta[ok], rtol=1e-8, atol=1e-8)


def assert_input_error(field, match=None, **kwargs):
    with pytest.raises(gh.InputError) as e:
        gh.solve_batch(kwargs.pop("template", DOOR), **kwargs)
    assert e.value.field == field, str(e.value)
    if match:
        assert match in str(e.value), str(e.value)
    return e.value


def test_bad_arrays_name_the_array_and_the_index():
    _, _, arrays = door_arrays(10)
    p = arrays["positions"].copy()
    p[7, 1, 2] = np.nan
    assert_input_error("positions[7, 1, 2]", "must be a finite number, got NaN", positions=p)
    mu = np.full((10, 3), 0.2)
    mu[3, 0] = -1.0
    assert_input_error("mu[3, 0]", "> 0", mu=mu, **arrays)
    assert_input_error("positions", "shape (10, 2, 3), expected (3, 3) or (B, 3, 3)", positions=p[:, :2])
    assert_input_error("fixed", "but positions has 10", positions=p, fixed=np.zeros((4, 3, 6)))
    assert_input_error("positions", "dtype", positions=p.astype(np.float32))
    assert_input_error("positions", "dtype", positions=np.zeros((10, 3, 3), dtype=np.int64))
    assert_input_error("positions", "empty", positions=np.zeros((0, 3, 3)))
    assert_input_error("normals[0]", "non-zero", normals=np.zeros((3, 3)), **arrays)
    assert_input_error("solve_batch", "batch dimension", mu=np.full(3, 0.2))
    assert_input_error("colour", "unknown array", colour=np.zeros(3))
    assert_input_error("positions", "expected a float64 numpy array", positions="a string")
    e = assert_input_error("task", template={"finger": []}, **arrays)
    assert e.file == "<dict>"
    with pytest.raises(gh.InputError, match="jobs"):
        gh.solve_batch(DOOR, jobs=0, **arrays)


def test_batch_arrays_refuses_two_structures():
    d = door_dict([[0.05, 0.02, 0], [0.05, -0.02, 0], [0, 0, 0]], np.zeros((3, 6)))
    other = door_dict([[0.05, 0.02, 0], [0.05, -0.02, 0], [0, 0, 0]], np.zeros((3, 6)))
    other["finger"][1]["model"] = "pcwf"
    other["finger"][1]["e"] = [1.0, 1.0]
    with pytest.raises(gh.InputError) as e:
        gh.batch_arrays([d, other])
    assert e.value.field == "problems[1]"
    with pytest.raises(gh.InputError) as e:
        gh.batch_arrays([])
    assert gh.batch_fields()[0] == "positions"


def test_ctrl_c_interrupts_a_long_batch(tmp_path):
    script = textwrap.dedent(f"""
        import sys, time
        import numpy as np
        import grasp_harness as gh
        n = 1_000_000
        positions = np.zeros((n, 3, 3))
        positions[:, 0] = [0.1, 0.02, 0.0]
        positions[:, 1] = [0.1, -0.02, 0.0]
        start = time.perf_counter()
        try:
            # inside the try: a child descheduled for the parent's whole second
            # (a loaded CI machine) may see the signal before the batch starts
            print("started", flush=True)
            gh.solve_batch({str(DOOR)!r}, positions=positions)
        except KeyboardInterrupt:
            print(f"interrupted after {{time.perf_counter() - start:.2f}} s", flush=True)
            sys.exit(0)
        print("not interrupted", flush=True)
        sys.exit(1)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.0)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    assert "interrupted" in out
    assert time.perf_counter() - sent < 5.0, "Ctrl-C took too long to be seen"
