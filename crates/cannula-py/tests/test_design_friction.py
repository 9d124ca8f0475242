"""`cannula.design` under a task's [friction] (docs/design.md, "Under friction"): the band of
each candidate equals `cannula design --json`, bit for bit, and the task keeps its friction."""

import pytest

import cannula
from conftest import REPO
from jsonmatch import assert_matches

TASK = REPO / "examples" / "design-task.toml"


@pytest.fixture
def friction_task(tmp_path):
    path = tmp_path / "friction-task.toml"
    path.write_text(
        TASK.read_text().replace(
            "max_tubes = 2\n",
            "max_tubes = 2\nsteps = 24\nsamples = 200\n\n[friction]\ntorque_per_length = 0.05\n",
        )
    )
    return path


def test_design_under_friction_equals_cli(cli_json, friction_task):
    expected = cli_json("design", friction_task, "--top", 2)
    r = cannula.design(cannula.load_task(friction_task), top=2)
    assert_matches(r, expected)
    for c in r["candidates"]:
        band = c["friction_band"]
        assert sorted(band) == ["clearance", "clearance_t", "steps", "tip_error"]
        assert band["clearance"] <= c["clearance"]
        assert band["steps"] == 24


def test_the_task_keeps_its_friction(friction_task):
    f = cannula.load_task(friction_task).friction
    assert isinstance(f, cannula.Friction)
    assert f.torque_per_length == 0.05
    assert cannula.load_task(TASK).friction is None
    assert cannula.design(cannula.load_task(TASK), top=1)["candidates"][0]["friction_band"] is None
