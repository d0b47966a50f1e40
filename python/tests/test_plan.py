"""plan(): the same candidates, eta* and ranking as `harness plan --json`."""

import json

import numpy as np
import pytest

import grasp_harness as gh
from conftest import REPO, close, run_cli

DOOR = REPO / "scenarios" / "door_handle.toml"


@pytest.fixture(scope="module")
def door_plan():
    return gh.plan(gh.Scenario.load(DOOR), variant="x_c=0.2", top=5)


def test_the_plan_equals_the_clis(cli, door_plan, tmp_path):
    out = run_cli(cli, "plan", DOOR, "--variant", "x_c=0.2", "--top", "5", "--json", "--no-sim", "--no-log", "--out", tmp_path)
    expected = json.loads(out.stdout)
    table = door_plan.candidates()
    assert table["id"] == [c["id"] for c in expected]
    for k, want in enumerate(expected):
        for t, task in enumerate(door_plan.tasks):
            w = want["tasks"][task]
            got = None if np.isnan(table["eta"][k, t]) else float(table["eta"][k, t])
            assert close(got, w["eta"]), (want["id"], got, w["eta"])
            assert door_plan.status_names[table["status"][k, t]] == w["status"]
            assert table["argmin"][k, t] == (-1 if w["argmin"] is None else w["argmin"])
    ranking = json.loads((tmp_path / "door_handle" / "plan" / "ranking.json").read_text())
    assert ranking["variant"] == door_plan.variant == "x_c=0.2"
    best = ranking["tasks"][0]["best"]
    mine = door_plan.ranking("turn")
    assert mine["id"] == [b["id"] for b in best]
    np.testing.assert_allclose(mine["eta"], [b["eta"] for b in best], rtol=0, atol=1e-12)


def test_the_ranking_is_sorted_and_its_best_is_the_tip(door_plan):
    r = door_plan.ranking()
    assert list(r["rank"]) == [1, 2, 3, 4, 5]
    assert (np.diff(r["eta"]) <= 0).all()
    assert r["contact_points"].shape == (5, 2, 3)
    # the closed form: eta* grows with x, the best pinch is at the tip's end of the grid
    assert r["contact_points"][0, 0, 0] == pytest.approx(r["contact_points"][:, 0, 0].max())
    counts = door_plan.counts["turn"]
    assert sum(v for k, v in counts.items() if k != "eta_positive") == len(door_plan)
    assert door_plan.note and "sampled" in door_plan.note


def test_candidates_as_a_list():
    candidates = [
        {"id": "tip", "fingers": {"c1": {"at": [0.2, 0.02, 0.0], "approach": [0, -1, 0]}, "c2": {"at": [0.2, -0.02, 0.0], "approach": [0, 1, 0]}}},
        {"id": "mid", "fingers": {"c1": {"at": [0.1, 0.02, 0.0]}, "c2": {"at": [0.1, -0.02, 0.0]}}},
    ]
    result = gh.plan(DOOR, candidates, variant=4, top=2)
    eta = result.candidates()["eta"][:, 0]
    # docs/paper-tasks.md: 20 N (x + mu H / 2) - k_t 60 degrees
    np.testing.assert_allclose(eta, [20 * (x + 0.004) - 0.6 * np.radians(60) for x in (0.2, 0.1)], atol=1e-6)
    assert result.ranking()["id"] == ["tip", "mid"]


def test_refine_and_dataframe():
    result = gh.plan(DOOR, variant="x_c=0.2", top=2, refine=True)
    refined = result.refined("turn")
    assert (refined["eta"] >= refined["eta_sample"] - 1e-12).all()
    pandas = pytest.importorskip("pandas")
    frame = result.dataframe("turn")
    assert isinstance(frame, pandas.DataFrame) and list(frame["id"]) == result.ranking()["id"]
    assert "c1_x" in frame.columns and "c1_nx" in frame.columns
    assert len(result.dataframe(table="candidates")) == len(result)


def test_bad_plans_raise_input_errors():
    with pytest.raises(gh.InputError, match="variant"):
        gh.plan(DOOR)
    with pytest.raises(gh.InputError, match="variants are"):
        gh.plan(DOOR, variant="x_c=7")
    with pytest.raises(gh.InputError) as e:
        gh.plan(DOOR, [{"id": "a", "fingers": {"c9": {"at": [0, 0, 0]}}}], variant=0)
    assert e.value.file == "<candidates>"
    with pytest.raises(gh.InputError, match="top"):
        gh.plan(DOOR, variant=0, top=0)
    with pytest.raises(gh.InputError, match=r"\[plan\]"):
        gh.plan(REPO / "scenarios" / "drawer.toml", variant=0)
