"""Tubes as they are made (docs/tubes.md) from Python: segments, profiles and keys, as the
input files give them, bit-identical to the CLI; bad ones refused naming the keyword."""

import math
import pickle

import numpy as np
import pytest

import cannula
from conftest import REPO

EXAMPLES = ["segmented-tube.toml", "profiled-tube.toml", "keyed-three.toml"]


def bits(a):
    return np.asarray(a, dtype=float).view(np.uint64)


def rebuilt(tube):
    """The same tube through the constructor's keywords of its own form."""
    form = (
        {"segments": tube.segments}
        if tube.segments is not None
        else {"profile": tube.profile}
        if tube.profile is not None
        else {"curvature": tube.curvature, "curved_length": tube.curved_length, "torsion": tube.torsion}
    )
    return cannula.Tube(
        name=tube.name,
        length=tube.length,
        bending_stiffness=tube.bending_stiffness,
        torsional_stiffness=tube.torsional_stiffness,
        keyed=tube.keyed,
        key_angle=tube.key_angle,
        **form,
    )


@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_from_python_objects_equal_the_cli(cli_json, name):
    path = REPO / "examples" / name
    expected = cli_json("solve", path)
    loaded = cannula.load(path)
    robot = cannula.Robot([rebuilt(t) for t in loaded.robot.tubes])
    assert robot == loaded.robot
    c = loaded.configuration
    sol = robot.solve(c.extension, rotation=c.rotation)
    assert np.array_equal(bits(sol.tip_position), bits(expected["tip_position"]))
    assert np.array_equal(bits(sol.tip_rotation), bits(expected["tip_rotation"]))
    for tube in loaded.robot.tubes:
        assert pickle.loads(pickle.dumps(tube)) == tube


def test_keyed_three_follows_the_leader_exactly(cli_json):
    path = REPO / "examples" / "keyed-three.toml"
    expected = cli_json("ftl", path)
    r = cannula.ftl(cannula.load(path))
    assert r.exact_possible and r.exact_case == "keyed_chain"
    assert r.ftl_error == expected["ftl_error"] and r.ftl_error < 1e-9


def test_keyed_rotations_must_agree():
    inner = cannula.Tube(length=0.3, curvature=10.0, bending_stiffness=1.0, torsional_stiffness=0.8,
                         keyed=True, key_angle=0.5)
    outer = cannula.Tube(length=0.3, curvature=5.0, bending_stiffness=1.0, torsional_stiffness=0.8)
    robot = cannula.Robot([inner, outer])
    with pytest.raises(cannula.InputError, match="rotation"):
        robot.solve([0.1, 0.1], rotation=[0.0, 0.0])
    sol = robot.solve([0.1, 0.1], rotation=[0.5, 0.0])
    assert sol.base_twist[0] == sol.base_twist[1]
    with pytest.raises(cannula.InputError, match="keyed"):
        cannula.Robot([outer, inner])  # the outermost tube cannot be keyed


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"segments": [{"length": 0.2}]}, "segments"),
        ({"segments": [{"length": -0.1}, {"length": 0.4}]}, "segments[1].length"),
        ({"segments": [{"length": 0.3, "precurvature": [1.0, 2.0]}]}, "segments[1].precurvature"),
        ({"profile": {"arc_length": [0.0, 0.2, 0.1, 0.3], "precurvature": np.zeros((4, 3))}},
         "profile.arc_length[3]"),
        ({"profile": {"arc_length": [0.0, 0.3], "precurvature": np.zeros((3, 3))}}, "profile.precurvature"),
        ({"profile": {"arc_length": [0.0, 0.3], "precurvature": np.zeros((2, 2))}}, "profile.precurvature"),
        ({"profile": {"arc_length": [0.0, math.nan], "precurvature": np.zeros((2, 3))}}, "profile.arc_length"),
        ({"curvature": 3.0, "segments": [{"length": 0.3}]}, ""),
        ({"segments": [{"length": 0.3}], "torsion": 2.0}, "torsion"),
        ({"curvature": 3.0, "key_angle": 0.2}, "key_angle"),
    ],
)
def test_bad_forms_name_the_keyword(kwargs, key):
    with pytest.raises(cannula.InputError) as info:
        cannula.Tube(length=0.3, bending_stiffness=1.0, torsional_stiffness=0.8, **kwargs)
    assert info.value.key.startswith(key), (info.value.key, str(info.value))
