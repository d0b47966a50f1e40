"""Scenario.evaluate: every shipped scenario's eta along the motion equals
the CLI's results.json to 1e-12; cases, parameters, wrenches, reports,
simulation verdicts; bad scenarios raise InputError as the CLI reports them."""

import json
import math

import numpy as np
import pytest

import grasp_harness as gh
from conftest import REPO, SCENARIOS, close, run_cli, zero_timings


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_shipped_scenario_equals_the_clis_results(path, cli_results):
    scenario = gh.Scenario.load(path)
    expected = cli_results[scenario.name]
    evaluation = scenario.evaluate()
    assert evaluation.ids == [c["id"] for c in expected["cases"]]
    assert [c.id for c in scenario.cases] == evaluation.ids
    for case, want in zip(evaluation, expected["cases"]):
        assert case.task == want["task"]
        assert case.params == want["params"]
        poses = want["poses"]
        assert len(case.eta) == len(poses)
        for k, p in enumerate(poses):
            assert close(case.s[k], p["s"]), (case.id, k)
            got = None if math.isnan(case.eta[k]) else float(case.eta[k])
            assert close(got, p["eta"]), (case.id, k, got, p["eta"])
            assert gh.STATUS_NAMES[case.status[k]] == p["status"], (case.id, k)
            assert case.iterations[k] == p["iterations"]
        g = want["global"]
        assert close(case.eta_star, g["eta"]) and case.global_status == g["status"]
        assert case.argmin == g.get("argmin") and case.first_not_optimal == g.get("first_not_optimal")
        assert case.verdict == "not_run"


def test_results_json_and_report_are_the_clis(cli_results):
    scenario = gh.Scenario.load(REPO / "scenarios" / "door_handle.toml")
    evaluation = scenario.evaluate(jobs=1)
    mine = json.loads(evaluation.results_json())
    theirs = cli_results["door_handle"]
    assert mine["scenario"] == theirs["scenario"]
    for a, b in zip(mine["cases"], theirs["cases"]):
        a["simulation"] = b["simulation"] = None
        assert zero_timings(a) == zero_timings(b)
    report = evaluation[0].report()
    assert report["id"] == evaluation.ids[0] and len(report["poses"]) == 61


def test_cases_parameters_and_wrenches():
    scenario = gh.Scenario.load(REPO / "scenarios" / "door_handle.toml")
    assert scenario.name == "door_handle" and "door handle" in scenario.description.lower()
    np.testing.assert_array_equal(scenario.parameters["x_c"], [0.0, 0.05, 0.10, 0.15, 0.20])
    assert [c.id for c in scenario.cases][:2] == ["x_c=0/turn", "x_c=0.05/turn"]
    assert scenario.cases[1].params == {"x_c": 0.05} and scenario.cases[1].poses == 61
    evaluation = scenario.evaluate(jobs=2)
    case = evaluation["x_c=0.05/turn"]
    assert case is not None and evaluation[-1].id == "x_c=0.2/turn"
    theta = case.s
    np.testing.assert_allclose(theta, np.radians(np.arange(61.0)), atol=1e-12)
    # the closed form of docs/paper-tasks.md: 20 (x_c + mu H / 2) - k_t theta for x_c > mu H / 2
    np.testing.assert_allclose(case.eta, 20 * (0.05 + 0.004) - 0.6 * theta, atol=1e-6)
    assert case.argmin == 60 and case.eta_star == pytest.approx(case.eta[60])
    assert case.contacts == ["c1", "c2", "hinge"]
    w = case.wrenches_contact()
    assert w.shape == (61, 3, 6)
    # c2 carries no normal force for x_c > 0; c1 pushes 20 N
    np.testing.assert_allclose(w[:, 1, 2], 0.0, atol=1e-6)
    np.testing.assert_allclose(w[:, 0, 2], 20.0, atol=1e-6)
    problems = case.problems()
    assert len(problems) == 61
    assert gh.solve(problems[10]).eta == pytest.approx(case.eta[10], abs=1e-9)
    with pytest.raises(KeyError):
        evaluation["no such case"]
    with pytest.raises(IndexError):
        evaluation[99]


def test_jobs_do_not_change_the_numbers():
    scenario = gh.Scenario.load(REPO / "scenarios" / "cuboid_pivot.toml")
    one, two = scenario.evaluate(jobs=1), scenario.evaluate(jobs=2)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a.eta, b.eta)
    with pytest.raises(gh.InputError, match="jobs"):
        scenario.evaluate(jobs=0)


def test_simulation_verdicts_equal_the_clis(cli, tmp_path):
    path = REPO / "scenarios" / "door_handle.toml"
    run_cli(cli, "run", path, "--out", tmp_path, "--no-log", "--no-plots")
    expected = json.loads((tmp_path / "door_handle" / "results.json").read_text())
    evaluation = gh.Scenario.load(path).evaluate(simulate=True)
    for case, want in zip(evaluation, expected["cases"]):
        assert case.verdict == want["simulation"]["status"] == "passed"
        mine, theirs = case.simulation, want["simulation"]
        assert mine["status"] == theirs["status"]
        assert zero_timings(mine) == zero_timings(theirs)


def test_bad_scenarios_raise_the_clis_message(cli, tmp_path):
    text = (REPO / "scenarios" / "door_handle.toml").read_text().replace("mu = 0.2", "mu = -0.2", 1)
    path = tmp_path / "bad_door.toml"
    path.write_text(text)
    with pytest.raises(gh.InputError) as e:
        gh.Scenario.load(path)
    out = run_cli(cli, "run", path, "--out", tmp_path / "out", "--no-sim", check=False)
    assert out.returncode == 2
    assert f"error: {e.value}" in out.stderr
    assert e.value.field == "finger[0].mu" and e.value.line is not None and e.value.file == str(path)
    with pytest.raises(gh.InputError) as e:
        gh.Scenario.from_text(text, path=path)
    assert e.value.field == "finger[0].mu"
    with pytest.raises(gh.InputError) as e:
        gh.Scenario.from_text("[object]\nmass = \n")
    assert e.value.file == "scenario.toml" and e.value.line == 2
    with pytest.raises(gh.InputError):
        gh.Scenario.load(tmp_path / "missing.toml")
