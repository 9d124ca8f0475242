"""`degrees=True`: rotation values given in degrees, converted once to radians by x·π/180 (Rust's
`f64::to_radians`, numpy's `radians`, the input files' `[units] angle = "degree"`), so a call in
degrees is the call in radians, bit for bit."""

import math

import numpy as np
import pytest

import cannula
from jsonmatch import bits_equal

DEGREES = [0.0, 160.0, -37.5, 359.9, 1e-300, 720.0, -0.0]


def test_the_conversion_is_x_times_pi_over_180():
    for x in DEGREES:
        c = cannula.Configuration([0.1], rotation=[x], degrees=True)
        assert bits_equal(c.rotation, [x * (math.pi / 180.0)])
        assert bits_equal(c.rotation, np.radians([x]))


def test_configuration_keeps_radians(paper_pair):
    c = cannula.Configuration([0.1, 0.1], rotation=[0.0, 160.0], degrees=True)
    assert bits_equal(c.rotation, np.radians([0.0, 160.0]))
    assert c == cannula.Configuration([0.1, 0.1], rotation=np.radians([0.0, 160.0]))
    a = cannula.Configuration([0.1, 0.1], actuator_rotation=[10.0, 170.0], degrees=True)
    assert bits_equal(a.actuator_rotation, np.radians([10.0, 170.0])) and a.rotation is None
    # Extensions stay metres.
    assert bits_equal(c.extension, [0.1, 0.1])
    # Without the flag the values are radians, as always.
    assert bits_equal(cannula.Configuration([0.1], rotation=[160.0]).rotation, [160.0])


def test_solve_in_degrees_is_solve_in_radians(paper_pair):
    deg = paper_pair.solve([0.1, 0.1], rotation=[0.0, 160.0], degrees=True)
    rad = paper_pair.solve([0.1, 0.1], rotation=np.radians([0.0, 160.0]))
    assert bits_equal(deg.tip_position, rad.tip_position)
    assert bits_equal(deg.configuration.rotation, rad.configuration.rotation)
    deg = paper_pair.solve([0.1, 0.08], actuator_rotation=[5.0, 150.0], degrees=True)
    rad = paper_pair.solve([0.1, 0.08], actuator_rotation=np.radians([5.0, 150.0]))
    assert bits_equal(deg.tip_position, rad.tip_position)


def test_solve_in_degrees_is_the_paper_file(paper_pair):
    # examples/paper-pair.toml writes 160° as 2.792526803190927 rad.
    assert math.radians(160.0) == 2.792526803190927
    sol = paper_pair.solve([0.1, 0.1], rotation=[0.0, 160.0], degrees=True)
    assert bits_equal(sol.configuration.rotation, [0.0, 2.792526803190927])


def test_solve_many_in_degrees(paper_pair):
    angles = np.linspace(0.0, 180.0, 300)
    rot = np.column_stack([np.zeros_like(angles), angles])
    ext = np.full_like(rot, 0.1)
    deg = paper_pair.solve_many(ext, rot, degrees=True)
    rad = paper_pair.solve_many(ext, np.radians(rot))
    assert bits_equal(deg, rad)
    act = paper_pair.solve_many(ext, actuator_rotation=rot, degrees=True)
    assert bits_equal(act, paper_pair.solve_many(ext, actuator_rotation=np.radians(rot)))
    # The input array is not changed.
    assert rot[-1, 1] == 180.0


def test_degrees_with_a_configuration_is_refused(paper_pair):
    c = cannula.Configuration([0.1, 0.1], rotation=[0.0, 2.79])
    with pytest.raises(cannula.InputError) as info:
        paper_pair.solve(c, degrees=True)
    assert info.value.key == "degrees"
    assert "radians already" in str(info.value)


def test_bad_degrees_name_the_key():
    with pytest.raises(cannula.InputError, match=r"^rotation\[2\]: must be a finite number"):
        cannula.Configuration([0.1, 0.1], rotation=[0.0, float("inf")], degrees=True)
    with pytest.raises(TypeError):
        cannula.Configuration([0.1], [0.0], None, True)  # keyword only
