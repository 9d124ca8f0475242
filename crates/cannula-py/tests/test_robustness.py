"""Odd but well-formed inputs: every outcome is a result, an InputError or a SolveError —
never a panic (pyo3's PanicException), another exception or a crash."""

import math

import numpy as np
import pytest

import cannula

VALUES = [0.0, -0.0, 1e-300, -1e-300, 1e-12, 0.05, 0.3, -0.2, 1e3, 1e12, 1e300, -1e300,
          math.nan, math.inf, -math.inf]


def outcome(call):
    try:
        call()
        return "ok"
    except (cannula.InputError, cannula.SolveError) as e:
        assert str(e)
        return type(e).__name__
    # Anything else (PanicException is a BaseException) propagates and fails the test.


def test_odd_tubes_and_configurations():
    rng = np.random.default_rng(11)
    seen = set()
    ordinary = dict(length=0.3, curvature=5.0, bending_stiffness=1.0, torsional_stiffness=0.8,
                    torsion=0.0)
    for k in range(300):
        # The first tube is an ordinary one, so that the solving path is always exercised
        # (random extreme values are mostly tubes no tube can be: docs/limits.md).
        kw = ordinary if k == 0 else dict(
            length=rng.choice(VALUES), curvature=rng.choice(VALUES),
            bending_stiffness=rng.choice(VALUES), torsional_stiffness=rng.choice(VALUES),
            torsion=rng.choice(VALUES))
        try:
            tube = cannula.Tube(**kw)
        except cannula.InputError:
            seen.add("InputError")
            continue
        robot = cannula.Robot([tube, cannula.Tube(length=0.3, curvature=5.0, bending_stiffness=1.0,
                                                  torsional_stiffness=0.8)])
        ext = [rng.choice(VALUES), rng.choice(VALUES)]
        rot = [rng.choice(VALUES), rng.choice(VALUES)]
        seen.add(outcome(lambda: robot.solve(ext, rot, max_iterations=5)))
        seen.add(outcome(lambda: robot.solve_many([ext, ext], [rot, rot], max_iterations=5)))
    assert "ok" in seen and "InputError" in seen


def test_huge_and_tiny_but_valid_numbers():
    # κ = 2000 1/m over 0.3 m is 95 turns, just inside the bound of docs/limits.md; the twist
    # rate κ√(EI/GJ) of the third case is far beyond it: refused when made, naming the file's
    # limits.
    for kappa, ei, gj, e, psi in [(2e3, 1.0, 1.0, 0.1, 1.0), (1e-9, 1e-9, 1e9, 0.3, 3.0),
                                   (50.0, 1e9, 1e-9, 0.2, 1e6), (12.0, 1.0, 0.77, 1e-12, 1e300)]:
        try:
            a = cannula.Tube(length=0.3, curvature=kappa, bending_stiffness=ei,
                             torsional_stiffness=gj)
            b = cannula.Tube(length=0.3, curvature=-kappa, bending_stiffness=1.0,
                             torsional_stiffness=1.0, torsion=kappa / 3)
        except cannula.InputError as err:
            assert "docs/limits.md" in str(err), err
            continue
        robot = cannula.Robot([a, b])
        for options in [{}, {"max_iterations": 3, "continuation": False}]:
            result = outcome(lambda: robot.solve([e, e / 2], [0.0, psi], **options))
            assert result in {"ok", "SolveError", "InputError"}
            if result == "ok":
                sol = robot.solve([e, e / 2], [0.0, psi], **options)
                assert np.all(np.isfinite(sol.tip_position))


@pytest.mark.parametrize("steps,samples", [(1, 2), (3, 2)])
def test_smallest_deployments(paper_pair, steps, samples):
    d = cannula.Deployment(waypoints=[{"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 0.0]},
                                      {"t": 1.0, "extension": [0.1, 0.0], "rotation": [0.0, 0.0]}],
                           steps=steps, samples=samples)
    r = paper_pair.ftl(d)
    assert r.profile.shape == (steps,) and math.isfinite(r.ftl_error)


def test_nothing_extended(paper_pair):
    sol = paper_pair.solve([0.0, -0.1], [0.0, 1.0])
    assert sol.length == 0.0 and np.all(np.isnan(sol.base_twist))
    s, p = sol.backbone(3)
    assert np.all(s == 0.0) and np.all(p == 0.0)
    assert np.array_equal(sol.frames(0.0), np.eye(3))
