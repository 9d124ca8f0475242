"""robot.solve_many: the same numbers as robot.solve, parallel and deterministic."""

import threading

import numpy as np
import pytest

import cannula


def bits(a):
    return np.asarray(a, dtype=float).view(np.uint64)


def batch(m, seed=1):
    rng = np.random.default_rng(seed)
    ext = rng.uniform(0.0, 0.12, size=(m, 2))
    rot = np.column_stack([np.zeros(m), rng.uniform(0.0, np.pi, size=m)])
    return ext, rot


def test_cold_rows_are_robot_solve_exactly(paper_pair):
    ext, rot = batch(600)
    tips = paper_pair.solve_many(ext, rot, warm_start=False)
    assert tips.shape == (600, 3)
    for i in range(0, 600, 37):
        assert np.array_equal(bits(tips[i]), bits(paper_pair.solve(ext[i], rot[i]).tip_position))


def test_warm_rows_agree_with_cold_within_the_solver_tolerance(paper_pair):
    # A path: the angle grows along the batch, as warm starts are meant for.
    angles = np.linspace(0.0, np.pi, 700)
    rot = np.column_stack([np.zeros_like(angles), angles])
    ext = np.full_like(rot, 0.1)
    warm = paper_pair.solve_many(ext, rot)
    cold = paper_pair.solve_many(ext, rot, warm_start=False)
    # λ = 1.87 < π²/4: one equilibrium, reached from either start to the Newton tolerance.
    assert np.max(np.abs(warm - cold)) < 1e-12


def test_result_does_not_depend_on_threads(paper_pair):
    ext, rot = batch(1000, seed=7)
    one = paper_pair.solve_many(ext, rot, threads=1)
    two = paper_pair.solve_many(ext, rot, threads=2)
    default = paper_pair.solve_many(ext, rot)
    assert np.array_equal(bits(one), bits(two)) and np.array_equal(bits(one), bits(default))


def test_actuator_rotation_and_lists(paper_pair):
    ext = [[0.1, 0.1], [0.08, 0.05]]
    act = [[0.0, 1.0], [0.0, 2.0]]
    tips = paper_pair.solve_many(ext, actuator_rotation=act, warm_start=False)
    for i in range(2):
        want = paper_pair.solve(ext[i], actuator_rotation=act[i]).tip_position
        assert np.array_equal(bits(tips[i]), bits(want))


def test_empty_batch(paper_pair):
    assert paper_pair.solve_many(np.zeros((0, 2)), np.zeros((0, 2))).shape == (0, 3)


def test_non_contiguous_and_other_dtypes(paper_pair):
    ext, rot = batch(50)
    big = np.zeros((50, 4))
    big[:, ::2] = ext  # a strided view
    a = paper_pair.solve_many(big[:, ::2], np.asfortranarray(rot))
    b = paper_pair.solve_many(np.ascontiguousarray(ext), rot)
    assert np.array_equal(bits(a), bits(b))
    ints = paper_pair.solve_many(np.zeros((2, 2), dtype=int), np.zeros((2, 2), dtype=int))
    assert np.array_equal(ints, np.zeros((2, 3)))


def test_python_threads_can_solve_concurrently(paper_pair):
    """solve and solve_many release the GIL; threads get the same numbers as one thread."""
    ext, rot = batch(300, seed=3)
    want = paper_pair.solve_many(ext, rot)
    out = [None] * 4

    def work(k):
        out[k] = paper_pair.solve_many(ext, rot, threads=1) if k % 2 else \
            np.array([paper_pair.solve(e, r).tip_position for e, r in zip(ext[:50], rot[:50])])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert np.array_equal(bits(out[1]), bits(want)) and np.array_equal(bits(out[3]), bits(want))
    cold = paper_pair.solve_many(ext[:50], rot[:50], warm_start=False)
    assert np.array_equal(bits(out[0]), bits(cold)) and np.array_equal(bits(out[2]), bits(cold))
