"""Loads through the library's model seam (docs/python.md, "Loads"): the file's `[loads]`
and `loads=` give the CLI's numbers, bit for bit; bad loads are refused naming the key."""

import math
import pickle

import numpy as np
import pytest

import cannula
from conftest import REPO

LOADED = REPO / "examples" / "loaded-pair.toml"


def bits(a):
    return np.asarray(a, dtype=float).view(np.uint64)


def test_a_loaded_file_is_solved_under_its_loads(cli_json):
    expected = cli_json("solve", LOADED, "--compliance", "--jacobian")
    loaded = cannula.load(LOADED)
    assert loaded.loads is not None and not loaded.loads.is_zero()
    sol = cannula.solve(loaded)
    assert np.array_equal(bits(sol.tip_position), bits(expected["tip_position"]))
    assert np.max(np.abs(sol.tip_position - expected["tip_position"])) <= 1e-12
    assert np.array_equal(bits(sol.base_force), bits(expected["base_force"]))
    assert np.array_equal(bits(sol.base_moment), bits(expected["base_moment"]))
    assert np.array_equal(bits(sol.compliance()), bits(expected["tip_compliance"]))
    assert np.array_equal(bits(sol.actuation_jacobian()), bits(expected["actuation_jacobian"]))
    st = sol.stability
    assert st["stable"] == expected["stability"]["stable"]
    assert st["measure"] == expected["stability"]["measure"]
    # The same robot without the loads is another shape: nothing fell back on it silently.
    free = loaded.robot.solve(loaded.configuration)
    assert np.linalg.norm(free.tip_position - sol.tip_position) > 1e-9
    assert np.array_equal(free.base_force, np.zeros(3))
    # And with them as an argument, the file's numbers again.
    again = loaded.robot.solve(loaded.configuration, loads=loaded.loads)
    assert np.array_equal(bits(again.tip_position), bits(sol.tip_position))


def test_ftl_under_loads_equals_the_cli(cli_json):
    expected = cli_json("ftl", LOADED)
    loaded = cannula.load(LOADED)
    r = cannula.ftl(loaded)
    assert r.ftl_error == expected["ftl_error"]
    assert r.unloaded_ftl_error == expected["unloaded_ftl_error"]
    assert r.exact_reason == expected["exact"]["reason"]
    same = loaded.robot.ftl(loaded.deployment, loads=loaded.loads)
    assert same.ftl_error == r.ftl_error
    # Without loads: the torsion model's E, which is the unloaded E above.
    free = loaded.robot.ftl(loaded.deployment)
    assert free.ftl_error == expected["unloaded_ftl_error"] and free.unloaded_ftl_error is None


def test_loads_survive_toml_and_pickling():
    loaded = cannula.load(LOADED)
    for copy in (cannula.loads(loaded.to_toml()), pickle.loads(pickle.dumps(loaded))):
        assert copy.loads == loaded.loads
        assert np.array_equal(cannula.solve(copy).tip_position, cannula.solve(loaded).tip_position)
    sol = cannula.solve(loaded)
    back = pickle.loads(pickle.dumps(sol))
    assert back.loads == sol.loads
    assert np.array_equal(back.tip_position, sol.tip_position)
    push = cannula.Loads(tip_force=(0.0, 0.01, 0.0), point_forces=[(0.05, (0.0, 0.0, -0.01))])
    assert pickle.loads(pickle.dumps(push)) == push


def test_a_small_tip_force_bends_a_straight_tube_as_the_cantilever_formula():
    tube = cannula.Tube(length=0.3, curvature=0.0, bending_stiffness=2.0, torsional_stiffness=1.5)
    robot = cannula.Robot([tube])
    f, length = 2e-3, 0.1
    sol = robot.solve([length], rotation=[0.0], loads=cannula.Loads(tip_force=(0.0, f, 0.0)))
    expected = f * length**3 / (3 * 2.0)
    assert abs(sol.tip_position[1] - expected) < 1e-6 * expected
    assert np.allclose(sol.base_force, [0.0, f, 0.0], atol=1e-12)
    c = sol.compliance()
    assert abs(c[1, 1] - length**3 / 6.0) < 1e-10


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"tip_force": (0.0, math.nan, 0.0)}, "tip_force"),
        ({"tip_moment": (1.0, 2.0)}, "tip_moment"),
        ({"point_forces": [(-0.1, (0.0, 0.0, 1.0))]}, "point_forces[1].s"),
        ({"point_forces": [(0.1, (0.0, math.inf, 1.0))]}, "point_forces[1].force"),
    ],
)
def test_bad_loads_name_the_key(kwargs, key):
    with pytest.raises(cannula.InputError) as info:
        cannula.Loads(**kwargs)
    assert info.value.key.startswith(key)


def test_gravity_needs_density_and_diameters():
    tube = cannula.Tube(length=0.3, curvature=5.0, bending_stiffness=1.0, torsional_stiffness=0.8)
    robot = cannula.Robot([tube])
    with pytest.raises(cannula.InputError) as info:
        robot.solve([0.1], rotation=[0.0], loads=cannula.Loads(gravity=(0.0, -9.81, 0.0)))
    assert "density" in str(info.value)
