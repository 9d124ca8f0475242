"""FtlResult.shapes(): every step's solved shape, sampled as the metric of eq. 14 samples it —
the numbers of `cannula ftl --csv`'s worst_shapes.csv for the worst pair — kept in the result,
and solved again (the same bits) after unpickling."""

import csv
import pickle

import numpy as np
import pytest

import cannula
from conftest import REPO
from jsonmatch import bits_equal

ROBOTS = sorted(
    p for p in (REPO / "examples").glob("*.toml") if not p.name.endswith("-task.toml")
)


def worst_shapes(cli, path, tmp_path):
    """{shape number: (s, positions)} of worst_shapes.csv."""
    out = tmp_path / "csv"
    cli("ftl", path, "--csv", out)
    rows = {}
    with open(out / "worst_shapes.csv", newline="") as f:
        for row in csv.DictReader(f):
            rows.setdefault(int(row["shape"]), []).append(
                [float(row[k]) for k in ("s", "x", "y", "z")]
            )
    return {k: (np.array(v)[:, 0], np.array(v)[:, 1:]) for k, v in rows.items()}


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.name)
def test_worst_pair_is_the_clis_worst_shapes(cli, path, tmp_path):
    r = cannula.ftl(cannula.load(path))
    shapes = r.shapes()
    expected = worst_shapes(cli, path, tmp_path)
    k1, k2 = r.worst_steps
    for number, k in [(1, k1), (2, k2)]:
        s, p = shapes[k - 1]
        assert bits_equal(s, expected[number][0])
        assert bits_equal(p, expected[number][1])


def test_one_shape_per_step_with_the_deployments_samples():
    loaded = cannula.load(REPO / "examples" / "paper-pair.toml")
    d = cannula.Deployment(waypoints=loaded.deployment.waypoints, steps=25, samples=40)
    r = loaded.robot.ftl(d)
    shapes = r.shapes()
    assert len(shapes) == 25
    for (s, p), t in zip(shapes, r.times):
        assert s.shape == (40,) and p.shape == (40, 3)
        length = d.configuration_at(t).length
        # Evenly spaced from 0 to the shape's length, ends included; p(0) = 0.
        assert s[0] == 0.0 and s[-1] == length
        assert np.allclose(np.diff(s), length / 39, rtol=1e-12, atol=0)
        assert bits_equal(p[0], [0.0, 0.0, 0.0])
        # Arc length: no chord longer than its arc (|p'| = 1).
        assert np.all(np.linalg.norm(np.diff(p, axis=0), axis=1) <= np.diff(s) * (1 + 1e-12))
        for a in (s, p):
            assert a.flags.c_contiguous and a.flags.writeable and a.flags.owndata


def test_shapes_are_the_solved_configurations_of_the_steps():
    """Each step's shape is the equilibrium at t_k: an independent solve of that
    configuration (cold, from the solver's default start) gives the same shape to the Newton
    tolerance (1e-11 rad on the base angles: ~1e-12 m over 10 cm)."""
    loaded = cannula.load(REPO / "examples" / "paper-pair.toml")
    d = cannula.Deployment(waypoints=loaded.deployment.waypoints, steps=10, samples=50)
    r = loaded.robot.ftl(d)
    for (s, p), t in zip(r.shapes(), r.times):
        cold = loaded.robot.solve(d.configuration_at(t))
        assert np.max(np.abs(cold.positions(s) - p)) < 1e-10


def test_a_retracted_step_has_all_samples_at_the_base():
    tube = cannula.Tube(length=0.3, curvature=10.0, bending_stiffness=1.0, torsional_stiffness=0.77)
    robot = cannula.Robot([tube])
    d = cannula.Deployment(
        waypoints=[
            {"t": 0.0, "extension": [-0.05], "rotation": [0.0]},
            {"t": 1.0, "extension": [0.05], "rotation": [0.0]},
        ],
        steps=4,
        samples=5,
    )
    shapes = robot.ftl(d).shapes()
    s, p = shapes[0]  # t = 0.25: extension -0.025, nothing out
    assert bits_equal(s, np.zeros(5)) and bits_equal(p, np.zeros((5, 3)))


@pytest.mark.parametrize("name", ["paper-pair.toml", "loaded-pair.toml"])
def test_unpickled_result_solves_its_shapes_again_to_the_bit(name):
    r = cannula.ftl(cannula.load(REPO / "examples" / name))
    data = pickle.dumps(r)
    # The values and the inputs travel, not the 200 × 1000 samples (4.8 MB).
    assert len(data) < 100_000
    copy = pickle.loads(data)
    assert copy.ftl_error == r.ftl_error
    for (s1, p1), (s2, p2) in zip(r.shapes(), copy.shapes()):
        assert bits_equal(s1, s2) and bits_equal(p1, p2)
    # Pickled again after its shapes were solved: the same.
    again = pickle.loads(pickle.dumps(copy))
    assert bits_equal(again.shapes()[-1][1], r.shapes()[-1][1])


def test_a_state_without_inputs_refuses_shapes_clearly():
    r = cannula.ftl(cannula.load(REPO / "examples" / "paper-pair.toml"))
    restore, (state, _source) = r.__reduce__()
    old = restore(state)  # a state pickled without the inputs of its analysis
    assert old.ftl_error == r.ftl_error
    with pytest.raises(cannula.InputError, match="without the inputs of its analysis"):
        old.shapes()
