"""The studies' entry points fed values of the wrong type, shape or size (the WEIRD values of
test_wrong_types.py): each call returns or raises InputError, SolveError, TypeError,
OverflowError or MemoryError — never a panic, another exception or a crash."""

import pickle

import pytest

import cannula
from conftest import REPO
from test_wrong_types import WEIRD, outcome

PAIR = REPO / "examples" / "paper-pair.toml"
TASK = REPO / "examples" / "design-task.toml"


@pytest.fixture(scope="module")
def pair():
    return cannula.load(PAIR)


# Small studies, so that a call that accepts a value returns quickly.
SMALL_OPTIMIZE = dict(knots=1, budget=4, steps=5, samples=10)


@pytest.mark.parametrize("key", ["steps", "samples"])
def test_plan_counts(pair, key):
    kinds = {outcome(lambda: cannula.plan(pair, **{key: w})) for w in WEIRD}
    assert "InputError" in kinds and "TypeError" in kinds


@pytest.mark.parametrize("key", ["knots", "budget", "seed", "steps", "samples"])
def test_optimize_keywords(pair, key):
    def call(w):
        kw = dict(SMALL_OPTIMIZE)
        kw[key] = w
        return lambda: cannula.optimize(pair, **kw)

    kinds = {outcome(call(w)) for w in WEIRD if not (isinstance(w, int) and w > 10**6)}
    assert "TypeError" in kinds


def test_studies_of_something_that_is_not_an_input():
    for w in WEIRD:
        for run in (cannula.plan, cannula.optimize, cannula.design):
            assert outcome(lambda: run(w)) == "TypeError"
        assert outcome(lambda: cannula.sweep(w, "tubes.curvature", 1.0, 2.0, 2)) == "TypeError"


@pytest.mark.parametrize("position", [1, 2, 3, 4])
def test_sweep_arguments(pair, position):
    def call(w):
        args = ["tubes[1].curvature", 11.0, 12.0, 1]
        args[position - 1] = w
        return lambda: cannula.sweep(pair, *args)

    kinds = {outcome(call(w)) for w in WEIRD}
    assert "TypeError" in kinds


@pytest.mark.parametrize("which", ["configuration", "tube", "points"])
def test_branches_arguments(pair, which):
    def call(w):
        args = dict(configuration=pair.configuration, tube=2, points=20)
        args[which] = w
        return lambda: pair.robot.branches(**args)

    kinds = {outcome(call(w)) for w in WEIRD}
    assert "TypeError" in kinds


def test_snap_free_and_design_arguments(pair):
    task = cannula.load_task(TASK)
    for w in WEIRD:
        outcome(lambda: pair.robot.snap_free(w))
        outcome(lambda: pair.robot.snap_free(pair.configuration, loads=w))
        outcome(lambda: cannula.design(task, top=w))
        outcome(lambda: cannula.load_task(w))
        outcome(lambda: pair.robot.solve([0.1, 0.1], rotation=[0.0, 160.0], degrees=w))


def test_tampered_pickles_of_results_are_refused_or_harmless(pair):
    r = pair.robot.ftl(cannula.Deployment(pair.deployment.waypoints, steps=5, samples=10))
    restore, (state, source) = r.__reduce__()
    robot, deployment, options, loads = source
    bad_sources = [
        (robot, deployment, {"tolerance": -1.0}, loads),
        (robot, deployment, {"colour": 1}, loads),
        (cannula.Robot([robot.tubes[0]]), deployment, options, loads),
        (robot, deployment, options, cannula.Loads(tip_force=(0.0, 1.0, 0.0))),
    ]
    for bad in bad_sources:
        def shapes(bad=bad):
            return restore(state, bad).shapes()

        assert outcome(shapes) in {"ok", "InputError"}
    for w in WEIRD:
        assert outcome(lambda: restore(state, w)) in {"ok", "TypeError", "InputError"}
    task = cannula.load_task(TASK)
    restore, (text, fmt, label) = task.__reduce__()
    for bad_text in ["", "[[catalog]]", text.replace("[target]", "[target]\nx = 1", 1)]:
        assert outcome(lambda: restore(bad_text, fmt, label)) == "InputError"
    assert pickle.loads(pickle.dumps(task)).label == label
