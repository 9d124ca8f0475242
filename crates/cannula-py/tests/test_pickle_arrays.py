"""Pickle round trips (so multiprocessing, Dask and Ray can ship objects to workers) and
results that are plain numpy arrays owning their memory."""

import copy
import pickle

import numpy as np
import pytest

import cannula
from conftest import EXAMPLES


def bits(a):
    return np.asarray(a, dtype=float).view(np.uint64)


def roundtrip(x):
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        y = pickle.loads(pickle.dumps(x, protocol=protocol))
        assert type(y) is type(x)
    return y


def test_tube_robot_configuration_deployment(paper_pair):
    t = cannula.Tube(length=0.4, curvature=15.0, youngs_modulus=50e9, poisson_ratio=0.33,
                     outer_diameter=0.00092, inner_diameter=0.00064, curved_length=0.1,
                     torsion=2.5, name="inner")
    u = roundtrip(t)
    assert u == t and u.name == "inner" and u.torsional_stiffness == t.torsional_stiffness
    assert copy.deepcopy(t) == t
    assert roundtrip(paper_pair) == paper_pair
    c = cannula.Configuration([0.1, 0.05], actuator_rotation=[0.0, 1.0])
    assert roundtrip(c) == c and roundtrip(c).rotation is None
    d = cannula.Deployment(waypoints=[{"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 0.1]},
                                      {"t": 1.0, "extension": [0.1, 0.1], "rotation": [0.0, 0.1]}],
                           steps=17, samples=33)
    e = roundtrip(d)
    assert e == d and e.steps == 17 and e.samples == 33 and e.waypoints == d.waypoints


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_input_solution_and_ftl_result(path):
    loaded = cannula.load(path)
    again = roundtrip(loaded)
    assert again.robot == loaded.robot and again.label == loaded.label
    assert again.configuration == loaded.configuration and again.deployment == loaded.deployment

    sol = cannula.solve(loaded)
    copy_ = roundtrip(sol)
    assert np.array_equal(bits(copy_.tip_position), bits(sol.tip_position))
    assert np.array_equal(bits(copy_.tip_rotation), bits(sol.tip_rotation))
    assert np.array_equal(bits(copy_.backbone(33)[1]), bits(sol.backbone(33)[1]))
    assert copy_.configuration == sol.configuration and copy_.robot == sol.robot

    r = cannula.ftl(loaded, max_iterations=40)
    q = roundtrip(r)
    for name in ["ftl_error", "worst", "worst_steps", "exact_possible", "exact_reason", "exact_case",
                 "eq10_residual", "bifurcation_parameter", "bifurcation_margin", "snaps", "steps", "samples"]:
        assert getattr(q, name) == getattr(r, name), name
    assert np.array_equal(bits(q.profile), bits(r.profile))
    assert np.array_equal(bits(q.times), bits(r.times))


def test_solution_keeps_its_options(paper_pair):
    sol = paper_pair.solve([0.1, 0.1], [0.0, 2.8], tolerance=1e-6, max_step=0.005)
    again = roundtrip(sol)
    assert np.array_equal(bits(again.tip_position), bits(sol.tip_position))
    assert again.stats == sol.stats


def owns(a):
    return isinstance(a, np.ndarray) and a.flags.owndata and a.base is None and a.flags.writeable \
        and a.flags.c_contiguous and a.dtype == np.float64


def test_results_are_plain_arrays_that_own_their_memory(paper_pair):
    sol = paper_pair.solve([0.1, 0.08], [0.0, 2.8])
    s, p = sol.backbone(10)
    arrays = [sol.tip_position, sol.tip_rotation, sol.base_twist, sol.tip_angles, s, p,
              sol.positions([0.0, 0.05]), sol.positions(0.05), sol.frames([0.01]), sol.frames(0.01),
              paper_pair.solve_many(np.full((3, 2), 0.1), np.zeros((3, 2))),
              sol.configuration.extension, sol.configuration.rotation]
    d = cannula.Deployment(waypoints=[{"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 2.8]},
                                      {"t": 1.0, "extension": [0.1, 0.1], "rotation": [0.0, 2.8]}],
                           steps=10, samples=20)
    r = paper_pair.ftl(d)
    arrays += [r.profile, r.times]
    assert all(owns(a) for a in arrays)
    shapes = [a.shape for a in arrays]
    assert shapes == [(3,), (3, 3), (2,), (2,), (10,), (10, 3), (2, 3), (3,), (1, 3, 3), (3, 3),
                      (3, 3), (2,), (2,), (10,), (10,)]
    # Writing into a result changes nothing else: every access is a new array.
    tip = sol.tip_position
    tip[:] = 0.0
    assert np.all(sol.tip_position != 0.0)
    # The arrays outlive the objects they came from.
    del sol, r
    assert np.isfinite(p).all() and p[-1, 2] > 0.07
