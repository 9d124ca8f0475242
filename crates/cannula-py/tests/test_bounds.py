"""The bounds of docs/limits.md through Python (issue 25): `Robot.bifurcation_parameter`
refuses lengths that are no overlap, a robot of more tubes than the limit, loads past their
bending number and files past the input size are InputErrors naming the key, and a loaded
solve stopped by its work bound is a SolveError with its residual, as the CLI says."""

import math

import pytest

import cannula
from conftest import REPO

REPRO = REPO / "crates" / "cannula" / "tests" / "data" / "repro"
DATA = REPO / "crates" / "cannula" / "tests" / "data"


@pytest.mark.parametrize("length", [math.nan, math.inf, -math.inf, 1e308, -1.0, -1e-300, 0.3000001])
def test_bifurcation_parameter_refuses_a_length_that_is_no_overlap(paper_pair, length):
    with pytest.raises(cannula.InputError) as info:
        paper_pair.bifurcation_parameter(length)
    assert info.value.key == "length"
    assert str(info.value).startswith("length: must be an overlapped length in [0, 0.3] m")


def test_bifurcation_parameter_of_an_overlap_is_eq_13(paper_pair):
    # Two equal tubes: λ = L² κ² EI/GJ = L² κ² · 1.3.
    for length in [0.0, 0.1, 0.3]:
        assert paper_pair.bifurcation_parameter(length) == pytest.approx(
            length**2 * 144.0 * 1.3, rel=1e-14, abs=0.0
        )


def tube(i):
    return cannula.Tube(
        length=0.5 - 0.05 * i, curvature=5.0, bending_stiffness=1.0 + i, torsional_stiffness=(1.0 + i) / 1.3
    )


def test_more_tubes_than_the_limit_are_refused():
    assert len(cannula.Robot([tube(i) for i in range(6)])) == 6
    with pytest.raises(cannula.InputError, match=r"^tubes: 7 tubes are more than the maximum of 6") as info:
        cannula.Robot([tube(i) for i in range(7)])
    assert info.value.key == "tubes"


def test_a_huge_tip_force_is_refused_naming_the_load(cli):
    path = REPRO / "loads_huge_tip_force.toml"
    loaded = cannula.load(path)
    with pytest.raises(cannula.InputError) as info:
        cannula.solve(loaded)
    assert info.value.key == "loads.tip_force"
    assert "bending number is Θ = 2.500e6 rad" in str(info.value)
    assert cli("solve", path, check=False).stderr.endswith(f": {info.value}\n")
    # The same through `loads=`.
    with pytest.raises(cannula.InputError) as info:
        loaded.robot.solve(loaded.configuration, loads=cannula.Loads(tip_force=(1e300, 0.0, 0.0)))
    assert info.value.key == "loads.tip_force"


def test_a_loaded_solve_stopped_by_its_work_bound_is_a_solve_error(cli):
    path = DATA / "loads_work_bound.toml"
    with pytest.raises(cannula.SolveError) as info:
        cannula.solve(cannula.load(path))
    err = info.value
    assert "Runge–Kutta steps a loaded solve may integrate are spent" in str(err)
    assert err.residual > 0 and math.isfinite(err.residual) and err.iterations > 0
    assert cli("solve", path, check=False).stderr.endswith(f"{err}\n")


def test_gravity_past_the_work_of_one_integration_is_refused_at_its_step(cli):
    path = REPRO / "loads_huge_gravity_slow_failure.toml"
    with pytest.raises(cannula.InputError) as info:
        cannula.ftl(cannula.load(path))
    assert info.value.key == "loads.gravity"
    assert f"{path}: deployment step 7 of 23 (t = 0.3043): loads.gravity: " in str(info.value)
    assert cli("ftl", path, check=False).stderr.splitlines()[-1] == f"error: {info.value}"


def test_optimize_says_why_a_baseline_is_excluded(cli_json):
    path = DATA / "optimize_plan_snaps.toml"
    flags = dict(knots=1, budget=6, steps=12, samples=30, seed=1)
    o = cannula.optimize(cannula.load(path), **flags)
    args = [f"--{k}={v}" for k, v in flags.items()]
    expected = cli_json("optimize", path, *args, "--quiet")
    assert o["baseline"] == expected["baseline"]
    assert o["baseline"]["plan_excluded"] == "snaps at t = 0.8937"
    assert o["baseline"]["together_excluded"] is None


def test_a_file_past_the_input_size_is_refused_unread(tmp_path):
    path = tmp_path / "big.toml"
    with open(path, "wb") as f:
        f.write((REPO / "examples" / "paper-pair.toml").read_bytes())
        f.truncate(33 * 2**20)  # zero bytes beyond: never read
    with pytest.raises(cannula.InputError) as info:
        cannula.load(path)
    assert "an input file may have at most 33554432 bytes" in str(info.value)
    assert info.value.file == str(path)
