"""Every entry point fed values of the wrong type, shape or size: each call returns, or raises
InputError, SolveError, or Python's own TypeError / OverflowError (an argument of a type that
cannot be a number at all, an integer beyond 64 bits) or MemoryError (a result no machine
holds), or the exception an argument's own ``__float__`` raises, unchanged — never a panic (pyo3's PanicException, a BaseException that this test would not
catch), another exception, or a crash of the interpreter."""

import math
import pickle

import numpy as np
import pytest

import cannula

class Refused(Exception):
    """What the odd arguments below raise when asked for their value."""


ALLOWED = (cannula.InputError, cannula.SolveError, TypeError, OverflowError, MemoryError, Refused)


class FloatRaises:
    def __float__(self):
        raise Refused("no float for you")


class ArrayRaises:
    def __array__(self, dtype=None, copy=None):
        raise Refused("no array for you")


class LyingSequence:
    def __len__(self):
        return 2

    def __getitem__(self, i):
        raise IndexError(i)


WEIRD = [
    None, "abc", "0.1", b"\x00", {}, {"a": 1}, set(), [], [[]], [1.0, [2.0]], [[0.1, 0.1], [0.1]],
    object(), 1j, [1j, 0.0], True, 10**400, -(10**30), math.nan, math.inf, np.float32(0.1),
    np.array([0.1, 0.1], dtype=object), np.array(["a", "b"]), np.zeros((2, 0)), np.zeros((0, 2)),
    np.zeros((2, 2, 2)), np.array(0.1), (x for x in [0.1, 0.1]), FloatRaises(), [FloatRaises()] * 2,
    ArrayRaises(), LyingSequence(), np.array([np.datetime64("2020-01-01")] * 2),
    np.zeros(2, dtype=[("a", "f8")]), np.ma.masked_array([0.1, 0.1], mask=[True, False]),
    np.array([0.1, 0.1, 0.1, 0.1])[::2], np.full(2, np.nan, dtype=np.float16), 0.1, -1, 0, 2**63,
]


def outcome(call):
    """The result's kind: 'ok' or the name of an allowed exception; anything else fails."""
    try:
        call()
        return "ok"
    except ALLOWED as e:
        assert str(e), f"{type(e).__name__} without a message"
        return type(e).__name__


def tube(**kw):
    base = dict(length=0.3, curvature=12.0, bending_stiffness=1.0, torsional_stiffness=1 / 1.3)
    base.update(kw)
    return cannula.Tube(**base)


WAYPOINTS = [{"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 2.79]},
             {"t": 1.0, "extension": [0.1, 0.1], "rotation": [0.0, 2.79]}]


@pytest.mark.parametrize("key", ["length", "curvature", "bending_stiffness", "torsional_stiffness",
                                 "curved_length", "torsion", "name"])
def test_tube_keywords(key):
    kinds = {outcome(lambda: tube(**{key: w})) for w in WEIRD}
    assert "InputError" in kinds or key == "name"


@pytest.mark.parametrize("key", ["youngs_modulus", "poisson_ratio", "shear_modulus",
                                 "outer_diameter", "inner_diameter"])
def test_material_keywords(key):
    base = dict(length=0.3, curvature=12.0, youngs_modulus=5e10, poisson_ratio=0.33,
                outer_diameter=2e-3, inner_diameter=1e-3)
    if key == "shear_modulus":
        base.pop("poisson_ratio")
    for w in WEIRD:
        outcome(lambda: cannula.Tube(**{**base, key: w}))


def test_robot_and_configuration():
    for w in WEIRD:
        outcome(lambda: cannula.Robot(w))
        outcome(lambda: cannula.Robot([tube(), w]))
        outcome(lambda: cannula.Configuration(w))
        outcome(lambda: cannula.Configuration([0.1, 0.1], rotation=w))
        outcome(lambda: cannula.Configuration([0.1, 0.1], actuator_rotation=w))


def test_solve_arguments(paper_pair):
    three = cannula.Configuration([0.1, 0.1, 0.1], rotation=[0.0, 0.0, 0.0])
    assert outcome(lambda: paper_pair.solve(three)) == "InputError"
    for w in WEIRD:
        outcome(lambda: paper_pair.solve(w))
        outcome(lambda: paper_pair.solve([0.1, 0.1], rotation=w))
        outcome(lambda: paper_pair.solve([0.1, 0.1], actuator_rotation=w))
        outcome(lambda: paper_pair.bifurcation_parameter(w))
        for option in ["tolerance", "max_iterations", "max_step", "max_step_angle",
                       "continuation", "prefer_stable", "no_such_option"]:
            outcome(lambda: paper_pair.solve([0.1, 0.1], [0.0, 1.0], **{option: w}))


def test_solve_many_arguments(paper_pair):
    good = np.full((3, 2), 0.1)
    for w in WEIRD:
        outcome(lambda: paper_pair.solve_many(w, good))
        outcome(lambda: paper_pair.solve_many(good, w))
        outcome(lambda: paper_pair.solve_many(good, actuator_rotation=w))
        outcome(lambda: paper_pair.solve_many(good, good, threads=w))
        outcome(lambda: paper_pair.solve_many(good, good, warm_start=w))
    for bad in [np.full((3, 2, 1), 0.1), np.full((3,), 0.1), np.full((3, 3), 0.1)]:
        assert outcome(lambda: paper_pair.solve_many(bad, good)) == "InputError"


def test_threads_are_bounded(paper_pair):
    good = np.full((2, 2), 0.1)
    with pytest.raises(cannula.InputError, match=r"^threads: must be at most 1024, got 1000000$"):
        paper_pair.solve_many(good, good, threads=10**6)
    with pytest.raises(cannula.InputError, match=r"^threads: must be at least 1, got 0$"):
        paper_pair.solve_many(good, good, threads=0)


def test_solution_methods(paper_pair):
    sol = paper_pair.solve([0.1, 0.1], [0.0, 2.79])
    for w in WEIRD + [[0.0, 0.2], [[0.05]], -0.01, 0.1000001]:
        outcome(lambda: sol.backbone(w))
        outcome(lambda: sol.positions(w))
        outcome(lambda: sol.frames(w))


def test_results_too_large_for_memory_are_memory_errors(paper_pair):
    sol = paper_pair.solve([0.1, 0.1], [0.0, 2.79])
    with pytest.raises(MemoryError, match=r"^points: 1000000000000000 values of 56 bytes"):
        sol.backbone(10**15)
    # Deployment sizes beyond the library's documented maxima are refused up front, naming
    # the key and the memory they would need (docs/limits.md).
    with pytest.raises(cannula.InputError, match=r"^steps: 10000000000000 is more than the maximum"):
        paper_pair.ftl(cannula.Deployment(waypoints=WAYPOINTS, steps=10**13, samples=2))
    with pytest.raises(cannula.InputError, match=r"^samples: 1000000000000 is more than the maximum"):
        paper_pair.ftl(cannula.Deployment(waypoints=WAYPOINTS, steps=1000, samples=10**12))
    # 10⁵ steps of up to 10⁵ Runge–Kutta steps each (max_step = 1 µm over 10 cm): the steps
    # past the library's bound on the work of one integration are refused (docs/limits.md).
    with pytest.raises(cannula.InputError, match=r"Runge–Kutta steps per integration than the"):
        paper_pair.ftl(cannula.Deployment(waypoints=WAYPOINTS, steps=10**5, samples=2),
                       max_step=1e-6)


def test_deployment_arguments(paper_pair):
    for w in WEIRD:
        outcome(lambda: cannula.Deployment(waypoints=w))
        outcome(lambda: cannula.Deployment(waypoints=[w, w]))
        outcome(lambda: cannula.Deployment(waypoints=WAYPOINTS, steps=w))
        outcome(lambda: cannula.Deployment(waypoints=WAYPOINTS, samples=w))
        for key in ["t", "extension", "rotation", "actuator_rotation", "unknown"]:
            wp = [dict(p) for p in WAYPOINTS]
            wp[1][key] = w
            outcome(lambda: cannula.Deployment(waypoints=wp, steps=2, samples=2))
        d = cannula.Deployment(waypoints=WAYPOINTS, steps=2, samples=2)
        outcome(lambda: d.configuration_at(w))
        outcome(lambda: paper_pair.ftl(w))
        outcome(lambda: paper_pair.ftl(d, tolerance=w))


def test_load_and_loads(tmp_path):
    for w in WEIRD:
        outcome(lambda: cannula.load(w))
        outcome(lambda: cannula.loads(w))
        outcome(lambda: cannula.loads("[[tubes]]\n", format=w))
        outcome(lambda: cannula.loads("[[tubes]]\n", label=w))
        outcome(lambda: cannula.solve(w))
        outcome(lambda: cannula.ftl(w))
    for text in ["\x00", "[[tubes]]\nlength = 1e999\n", "{" * 10000, "[" * 10000 + "]" * 10000,
                 '{"tubes": [' + "{}," * 1000 + "{}]}", "tubes = 3", "\ufeff[[tubes]]"]:
        outcome(lambda: cannula.loads(text))
        outcome(lambda: cannula.loads(text, format="json"))
    (tmp_path / "dir.toml").mkdir()
    assert outcome(lambda: cannula.load(tmp_path / "dir.toml")) == "InputError"
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00garbage")
    assert outcome(lambda: cannula.load(tmp_path / "bin.toml")) == "InputError"


def test_unpickling_tampered_state(paper_pair):
    """Objects unpickle through their constructors, so tampered arguments are checked too."""
    for obj in [tube(), paper_pair, cannula.Deployment(waypoints=WAYPOINTS, steps=2, samples=2),
                cannula.Configuration([0.1, 0.1], rotation=[0.0, 1.0])]:
        ctor, args = obj.__reduce__()[:2]
        for w in [math.nan, None, "x", -1.0]:
            for i in range(len(args)):
                bad = list(args)
                bad[i] = w
                outcome(lambda: ctor(*bad))
        assert pickle.loads(pickle.dumps(obj)) == obj
