"""solve(problem): the problem files equal `harness solve --json`; a path,
its text and a dict give the same solution; bad input raises InputError with
the CLI's message and place."""

import json
import math
import pathlib
import sys

import numpy as np
import pytest

import grasp_harness as gh
from conftest import PROBLEMS, REPO, close, run_cli

DOOR = REPO / "tests" / "problems" / "door_handle_x005_t10.toml"


def toml_dict(path):
    if sys.version_info < (3, 11):
        pytest.skip("tomllib needs Python 3.11")
    import tomllib

    return tomllib.loads(pathlib.Path(path).read_text())


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.name)
def test_problem_files_equal_the_cli(cli, path):
    expected = json.loads(run_cli(cli, "solve", path, "--json").stdout)
    s = gh.solve(path)
    assert s.status == expected["status"]
    assert close(s.eta, expected["eta"])
    assert s.iterations == expected["iterations"]
    assert s.solver == expected["solver"]
    assert s.modes == {m["name"]: m["mode"] for m in expected["modes"]}
    rows = expected["fingers"] + expected["environment"]
    if s.status == "optimal":
        assert s.contacts == [r["name"] for r in rows]
        np.testing.assert_allclose(s.wrenches_contact, [r["wrench_contact"] for r in rows], rtol=0, atol=1e-12)
        np.testing.assert_allclose(s.wrenches_body, [r["wrench_body"] for r in rows], rtol=0, atol=1e-12)
    else:
        assert np.isnan(s.wrenches_contact).all()
    torques = {j["finger"]: j["torque_nm"] for j in expected["joint_torques"]}
    assert s.joint_torques.keys() == torques.keys()
    for k, v in torques.items():
        np.testing.assert_allclose(s.joint_torques[k], v, rtol=0, atol=1e-12)
    # to_json is the CLI's JSON but for the time the solve took
    mine = json.loads(s.to_json())
    mine.pop("solve_us"), expected.pop("solve_us")
    assert mine == expected


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.name)
def test_a_path_its_text_and_a_dict_solve_alike(path):
    by_path = gh.solve(path)
    by_str_path = gh.solve(str(path))
    by_text = gh.solve(path.read_text())
    by_dict = gh.solve(toml_dict(path))
    for s in [by_str_path, by_text, by_dict]:
        assert s.status == by_path.status
        assert s.eta == by_path.eta
        np.testing.assert_array_equal(s.wrenches_body, by_path.wrenches_body)


def test_the_door_handle_closed_form_and_numpy_fields():
    d = toml_dict(DOOR)
    d["finger"][0]["position"] = np.array([0.1, 0.02, 0.0])
    d["environment"][0]["fixed"]["mz"] = np.float64(0.0)
    s = gh.solve(d)
    # 20 N (x_c + mu H / 2) at theta = 0
    assert s.eta == pytest.approx(20 * (0.1 + 0.2 * 0.02), abs=1e-6)
    assert s.status == "optimal" and s.status_code == 0 and gh.STATUS_NAMES[0] == "optimal"
    assert s.wrenches_contact.shape == (3, 6)
    assert s.contacts == ["c1", "c2", "hinge"]
    assert "eta=" in repr(s)


def test_a_problem_file_with_json_text():
    text = json.dumps(toml_dict(DOOR))
    assert gh.solve(text).eta == gh.solve(DOOR).eta


def test_infeasible_is_a_status_not_an_error():
    d = toml_dict(DOOR)
    d["external"] = {"force": [0.0, 0.0, 1000.0]}
    d["environment"][0]["bounds"] = {"fz": [-1.0, 1.0]}
    s = gh.solve(d)
    assert s.status == "infeasible" and s.eta is None and math.isnan(s.wrenches_body[0, 0])
    assert s.details == {"status": "infeasible"}


def test_bad_files_raise_the_clis_message_and_place(cli, tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text(DOOR.read_text().replace("mu = 0.2", "mu = -0.2", 1))
    with pytest.raises(gh.InputError) as e:
        gh.solve(broken)
    cli_out = run_cli(cli, "solve", broken, check=False)
    assert cli_out.returncode == 2
    assert cli_out.stderr.strip() == f"error: {e.value}"
    assert (e.value.file, e.value.field) == (str(broken), "finger[0].mu")
    assert e.value.line == 13 and e.value.column == 1
    assert isinstance(e.value, ValueError)


def test_bad_dicts_name_the_field():
    d = toml_dict(DOOR)
    del d["task"]
    with pytest.raises(gh.InputError) as e:
        gh.solve(d)
    assert e.value.file == "<dict>" and e.value.line is None
    assert "task" in str(e.value)
    d = toml_dict(DOOR)
    d["finger"][1]["mu"] = float("nan")
    with pytest.raises(gh.InputError) as e:
        gh.solve(d)
    assert e.value.field == "finger[1].mu"
    assert str(e.value) == "<dict>: finger[1].mu: must be a finite number, got NaN"
    d = toml_dict(DOOR)
    d["finger"][0]["position"] = [0.1, 0.0]
    with pytest.raises(gh.InputError) as e:
        gh.solve(d)
    assert e.value.field == "finger[0].position"
    d = toml_dict(DOOR)
    d["finger"][0]["colour"] = "red"
    with pytest.raises(gh.InputError, match="colour"):
        gh.solve(d)
    d["finger"][0] = {"name": object()}
    with pytest.raises(gh.InputError) as e:
        gh.solve(d)
    assert e.value.field == "finger[0].name"


def test_other_inputs():
    with pytest.raises(gh.InputError) as e:
        gh.solve(REPO / "no-such-problem.toml")
    assert "no-such-problem.toml" in str(e.value)
    with pytest.raises(gh.InputError, match="expected a path"):
        gh.solve(42)
    with pytest.raises(gh.InputError) as e:
        gh.solve("[task]\ndirection = [0, 0, 1]\npitch = ")
    assert e.value.file == "<text>" and e.value.line == 3


def test_problem_toml_reads_back():
    text = gh.problem_toml(DOOR)
    assert gh.solve(text).eta == pytest.approx(gh.solve(DOOR).eta, abs=1e-12)


def test_a_panic_is_an_internal_error_not_an_abort():
    from grasp_harness import _native

    with pytest.raises(gh.InternalError, match="panic"):
        _native._panic_for_tests()
    assert not issubclass(gh.InternalError, ValueError)
