"""The Python results equal the CLI's --json output for the examples, to the last bit."""

import json
import math
import sys

import numpy as np
import pytest

import cannula
from conftest import CONSTANT_EXAMPLES, EXAMPLES, REPO


def same(a, b):
    """Bitwise equality of two float arrays (NaN equal to NaN, shapes equal)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape
    return np.array_equal(a.view(np.uint64), b.view(np.uint64))


def nan_for_null(values):
    return [math.nan if v is None else v for v in values]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
@pytest.mark.parametrize("points", [100, 7])
def test_solve_equals_cli(cli_json, path, points):
    expected = cli_json("solve", path, "--points", points)
    sol = cannula.solve(cannula.load(path))
    assert same(sol.tip_position, expected["tip_position"])
    assert same(sol.tip_rotation, expected["tip_rotation"])
    assert same(sol.base_twist, nan_for_null(expected["base_twist"]))
    assert sol.length == expected["length"]
    s, p = sol.backbone(points) if points != 100 else sol.backbone()
    assert same(s, expected["backbone"]["s"])
    assert same(p, expected["backbone"]["position"])
    # positions(s) at the same arc lengths is the same dense solution.
    assert same(sol.positions(s), expected["backbone"]["position"])


@pytest.mark.parametrize("path", CONSTANT_EXAMPLES, ids=lambda p: p.name)
def test_solve_from_python_objects_equals_cli(cli_json, path):
    """The same robot built in Python (not loaded) gives the same bits, under the file's
    loads or friction when it has them."""
    expected = cli_json("solve", path)
    loaded = cannula.load(path)
    tubes = [
        cannula.Tube(
            length=t.length,
            curvature=t.curvature,
            bending_stiffness=t.bending_stiffness,
            torsional_stiffness=t.torsional_stiffness,
            curved_length=t.curved_length,
            torsion=t.torsion,
            outer_diameter=t.outer_diameter,
            inner_diameter=t.inner_diameter,
            density=t.density,
        )
        for t in loaded.robot.tubes
    ]
    c = loaded.configuration
    sol = cannula.Robot(tubes).solve(
        c.extension.tolist(),
        rotation=c.rotation,
        actuator_rotation=c.actuator_rotation,
        loads=loaded.loads,
        friction=loaded.friction,
    )
    assert same(sol.tip_position, expected["tip_position"])
    assert same(sol.tip_rotation, expected["tip_rotation"])


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_ftl_equals_cli(cli_json, path):
    expected = cli_json("ftl", path)
    r = cannula.ftl(cannula.load(path))
    assert r.ftl_error == expected["ftl_error"]
    w = expected["worst"]
    assert r.worst == (w["t1"], w["t2"], w["s"])
    assert r.worst_steps == (w["step1"], w["step2"])
    assert r.exact_possible == expected["exact"]["possible"]
    assert r.exact_reason == expected["exact"]["reason"]
    assert r.exact_case == expected["exact"]["case"]
    assert r.eq10_residual == expected["exact"]["eq10_residual"]
    assert r.bifurcation_parameter == expected["bifurcation_parameter"]
    assert r.bifurcation_margin == expected["bifurcation_margin"]
    assert same(r.profile, expected["profile"]["d"])
    assert same(r.times, expected["profile"]["t"])
    assert r.steps == expected["steps"] and r.samples == expected["samples"]
    snaps = [(s["step"], s["t"], s["jump"], s["determinant_sign_change"]) for s in expected["snaps"]]
    assert r.snaps == snaps


def test_ftl_of_python_deployment_equals_cli(cli_json, paper_pair):
    """robot.ftl(Deployment(...)) built in Python = `cannula ftl` on the paper pair file."""
    path = REPO / "examples" / "paper-pair.toml"
    expected = cli_json("ftl", path)
    d = cannula.Deployment(
        waypoints=[
            {"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 2.792526803190927]},
            {"t": 1.0, "extension": [0.10, 0.10], "rotation": [0.0, 2.792526803190927]},
        ],
        steps=200,
        samples=1000,
    )
    r = paper_pair.ftl(d)
    assert r.ftl_error == expected["ftl_error"]
    assert same(r.profile, expected["profile"]["d"])


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib (to write the JSON copy) needs Python 3.11")
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_json_input_equals_toml_input(cli_json, path, tmp_path):
    import tomllib

    copy = tmp_path / (path.stem + ".json")
    copy.write_text(json.dumps(tomllib.loads(path.read_text())))
    expected = cli_json("solve", copy)
    sol = cannula.solve(cannula.load(copy))
    assert same(sol.tip_position, expected["tip_position"])
    assert same(sol.tip_position, cannula.solve(cannula.load(path)).tip_position)
