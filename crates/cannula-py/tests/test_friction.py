"""Friction between tubes through the library's model seam (docs/python.md, "Friction"): the
file's `[friction]` and `friction=` give the CLI's numbers, bit for bit (`solve`'s friction band,
`ftl`'s frictionless baseline, the `hysteresis` loop); τ = 0 is the frictionless model, bit for
bit; bad values are refused naming the keyword, with the library's messages."""

import math
import pickle

import numpy as np
import pytest

import cannula
from conftest import REPO
from jsonmatch import as_json, assert_matches, bits_equal

FRICTION = REPO / "examples" / "friction-pair.toml"
PAIR = REPO / "examples" / "paper-pair.toml"
LOADED = REPO / "examples" / "loaded-pair.toml"


def cli_error(cli, *args):
    """The message of a failing command, without `error: ` and the newline."""
    done = cli(*args, check=False)
    assert done.returncode != 0 and done.stdout == ""
    assert done.stderr.startswith("error: ")
    return done.stderr[len("error: ") :].rstrip("\n")


def relative_tip_angle(tip_angles):
    """ψ_N − ψ_1 at the tip (the band's order and the loop's output)."""
    present = [a for a in tip_angles if not math.isnan(a)]
    return present[-1] - present[0]


def with_friction(path, table):
    """The text of the file at `path` with a `[friction]` table of the lines `table` added."""
    return path.read_text() + "\n[friction]\n" + table + "\n"


@pytest.fixture(scope="module")
def pair():
    return cannula.load(FRICTION)


# ---------------------------------------------------------------- the Friction object


def test_the_file_gives_its_friction(pair):
    f = pair.friction
    assert f == cannula.Friction(torque_per_length=0.5)
    assert f.torque_per_length == 0.5 and f.moment_jump_coefficient == 0.0
    assert f.initial == "frictionless" and not f.is_zero()
    assert pair.loads is None
    assert cannula.load(PAIR).friction is None and cannula.load(LOADED).friction is None
    # Both bounds zero is no friction, as for loads all zero.
    zero = cannula.loads(with_friction(PAIR, "torque_per_length = 0.0"))
    assert zero.friction is None


def test_repr_equality_and_pickling():
    f = cannula.Friction(0.25, 0.1, "assembled")
    assert eval(repr(f), {"Friction": cannula.Friction}) == f
    assert f != cannula.Friction(0.25, 0.1) and f == cannula.Friction(0.25, 0.1, initial="assembled")
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        g = pickle.loads(pickle.dumps(f, protocol=protocol))
        assert type(g) is cannula.Friction and g == f
    assert cannula.Friction() == cannula.Friction(0.0, 0.0, "frictionless")
    assert cannula.Friction().is_zero()


@pytest.mark.parametrize(
    "kwargs, key, problem",
    [
        ({"torque_per_length": -1.0}, "torque_per_length", "must not be negative"),
        ({"torque_per_length": math.nan}, "torque_per_length", "must be a finite number"),
        ({"torque_per_length": math.inf}, "torque_per_length", "must be a finite number"),
        ({"moment_jump_coefficient": -0.5}, "moment_jump_coefficient", "must not be negative"),
        ({"moment_jump_coefficient": -math.inf}, "moment_jump_coefficient", "finite"),
        ({"initial": "Assembled"}, "initial", "must be one of"),
    ],
)
def test_bad_values_name_the_keyword(kwargs, key, problem):
    with pytest.raises(cannula.InputError) as info:
        cannula.Friction(**kwargs)
    assert info.value.key == key
    assert str(info.value).startswith(f"{key}: ") and problem in str(info.value)


@pytest.mark.parametrize(
    "table, key",
    [
        ("torque_per_length = -1.0", "torque_per_length"),
        ("torque_per_length = 0.5\nmoment_jump_coefficient = -0.25", "moment_jump_coefficient"),
    ],
)
def test_bad_values_are_the_librarys_messages(cli, tmp_path, table, key):
    """The message of `Friction(...)` is the file's (`friction.KEY: problem`) without `friction.`:
    the library's validate, not a copy of its checks."""
    path = tmp_path / "bad.toml"
    path.write_text(with_friction(PAIR, table))
    expected = cli_error(cli, "solve", path)
    values = dict(line.split(" = ") for line in table.splitlines())
    with pytest.raises(cannula.InputError) as info:
        cannula.Friction(**{k: float(v) for k, v in values.items()})
    assert f"friction.{str(info.value)}" in expected
    with pytest.raises(cannula.InputError) as file_info:
        cannula.load(path)
    assert str(file_info.value) == expected and file_info.value.key == f"friction.{key}"


def test_loads_with_friction_is_the_librarys_refusal(cli, tmp_path, pair):
    path = tmp_path / "both.toml"
    path.write_text(with_friction(LOADED, "torque_per_length = 0.5"))
    expected = cli_error(cli, "solve", path)
    push = cannula.Loads(tip_force=(0.0, 0.01, 0.0))
    robot, c, d = pair.robot, pair.configuration, pair.deployment
    for call in [
        lambda: robot.solve(c, loads=push, friction=pair.friction),
        lambda: robot.solve_many([[0.1, 0.1]], [[0.0, 1.0]], loads=push, friction=pair.friction),
        lambda: robot.ftl(d, loads=push, friction=pair.friction),
    ]:
        with pytest.raises(cannula.InputError) as info:
            call()
        assert info.value.key == "friction"
        assert expected.endswith(str(info.value)), (expected, str(info.value))
    # Loads all zero beside friction are no loads (the library's rule).
    zero = robot.solve(c, loads=cannula.Loads(), friction=pair.friction)
    assert zero.friction == pair.friction and zero.loads is None


# ---------------------------------------------------------------- closed forms


@pytest.fixture()
def straight_pair():
    """A co-terminating pair at L = 0.1 m, the inner tube curved and the outer straight, so
    λ = 0 and nothing drives the relative angle θ = ψ_2 − ψ_1 but the base angles and friction:
    g θ'' = f with g = GJ_1 GJ_2 / (GJ_1 + GJ_2) = 0.48 N·m²."""
    inner = cannula.Tube(length=0.3, curvature=10.0, bending_stiffness=1.0, torsional_stiffness=0.8)
    outer = cannula.Tube(length=0.3, curvature=0.0, bending_stiffness=1.5, torsional_stiffness=1.2)
    return cannula.Robot([inner, outer]), cannula.Configuration([0.1, 0.1], rotation=[0.0, 0.3])


G, L, TAU = 0.8 * 1.2 / 2.0, 0.1, 0.4


def test_the_band_of_a_straight_pair_is_tau_l2_over_g_wide(straight_pair):
    robot, c = straight_pair
    band = robot.solve(c, friction=cannula.Friction(TAU)).friction_band
    # g θ'' = ±τ, θ(0) = 0.3, θ'(L) = 0: θ(L) = 0.3 ∓ τL²/(2g).
    half = TAU * L * L / (2.0 * G)
    assert abs(relative_tip_angle(band["low"]["tip_angles"]) - (0.3 - half)) < 1e-10
    assert abs(relative_tip_angle(band["high"]["tip_angles"]) - (0.3 + half)) < 1e-10


def test_planar_segments_take_friction():
    """The inner tube as planar segments of three curvatures: still no coupling with the
    straight outer tube, so the band is the closed form; a segment out of the plane is refused
    naming the tube."""
    def robot(y):
        inner = cannula.Tube(
            length=0.3, bending_stiffness=1.0, torsional_stiffness=0.8,
            segments=[
                {"length": 0.22, "precurvature": [4.0, 0.0, 0.0]},
                {"length": 0.05, "precurvature": [12.0, y, 0.0]},
                {"length": 0.03, "precurvature": [20.0, 0.0, 0.0]},
            ],
        )
        outer = cannula.Tube(length=0.3, curvature=0.0, bending_stiffness=1.5, torsional_stiffness=1.2)
        return cannula.Robot([inner, outer])
    c = cannula.Configuration([0.1, 0.1], rotation=[0.0, 0.3])
    band = robot(0.0).solve(c, friction=cannula.Friction(TAU)).friction_band
    half = TAU * L * L / (2.0 * G)
    assert abs(relative_tip_angle(band["low"]["tip_angles"]) - (0.3 - half)) < 1e-10
    assert abs(relative_tip_angle(band["high"]["tip_angles"]) - (0.3 + half)) < 1e-10
    with pytest.raises(cannula.SolveError, match=r"tubes\[1\].*`segments`"):
        robot(-3.0).solve(c, friction=cannula.Friction(TAU))


def test_the_loop_of_a_straight_pair_is_a_play_operator(straight_pair):
    robot, c = straight_pair
    a, step = 0.2, 0.005
    r = robot.hysteresis(c, 2, a, step=step, friction=cannula.Friction(TAU))
    alpha = TAU * L * L / (2.0 * G)
    # At equal output the branches are 2α apart in input; after a reversal the output waits
    # while the input travels 2α (to within one step); a cycle dissipates 4τL(A − 2α/3).
    assert abs(r["width"] - 2.0 * alpha) < 1e-9
    assert 2.0 * alpha - step < r["dead_band"] <= 2.0 * alpha
    expected = 4.0 * TAU * L * (a - 2.0 * alpha / 3.0)
    assert abs(r["dissipated_energy"] - expected) < 1e-4 * expected
    assert len(r["points"]) == 1 + 40 + 80 + 80


# ---------------------------------------------------------------- solve and the band


def test_solve_and_band_equal_the_cli(cli_json, pair):
    expected = cli_json("solve", FRICTION)
    sol = cannula.solve(pair)
    assert sol.friction == pair.friction and sol.loads is None
    assert bits_equal(sol.tip_position, expected["tip_position"])
    assert bits_equal(sol.tip_rotation, expected["tip_rotation"])
    assert expected["stability"] is None and sol.stability is None
    band = sol.friction_band
    assert_matches(band, expected["friction_band"], "friction_band")
    assert sol.friction_band["low"]["tip_angles"] is not band["low"]["tip_angles"]  # new arrays
    # The same with the friction as an argument.
    again = pair.robot.solve(pair.configuration, friction=pair.friction)
    assert bits_equal(again.tip_position, sol.tip_position)
    assert_matches(again.friction_band, expected["friction_band"], "friction_band")
    # The band brackets the state, and friction makes it wide: every history ends in it.
    low, high = (relative_tip_angle(band[k]["tip_angles"]) for k in ("low", "high"))
    here = relative_tip_angle(sol.tip_angles)
    assert low <= here <= high and high - low > 1e-3
    # Without friction there is no band, and the stability test is back.
    free = pair.robot.solve(pair.configuration)
    assert free.friction_band is None and free.stability is not None and free.friction is None


def test_the_initial_state_reaches_the_library(cli_json, tmp_path):
    path = tmp_path / "assembled.toml"
    path.write_text(FRICTION.read_text().replace('initial = "frictionless"', 'initial = "assembled"'))
    expected = cli_json("solve", path)
    loaded = cannula.load(path)
    assert loaded.friction.initial == "assembled"
    sol = cannula.solve(loaded)
    assert bits_equal(sol.tip_position, expected["tip_position"])
    assert_matches(sol.friction_band, expected["friction_band"], "friction_band")
    # The assembled state is another state than the frictionless one.
    other = cannula.solve(cannula.load(FRICTION))
    assert not bits_equal(sol.tip_angles, other.tip_angles)


def test_no_compliance_or_jacobian_under_friction(cli, pair):
    expected = cli_error(cli, "solve", FRICTION, "--compliance")
    sol = cannula.solve(pair)
    for method in (sol.compliance, sol.actuation_jacobian):
        with pytest.raises(cannula.SolveError) as info:
            method()
        assert expected.endswith(str(info.value)), (expected, str(info.value))
        assert "has no tip compliance or actuation Jacobian" in str(info.value)


def test_solve_many_rows_are_solves_from_the_initial_state(pair):
    f = pair.friction
    angles = np.linspace(2.0, 3.0, 7)
    rot = np.column_stack([np.zeros_like(angles), angles])
    ext = np.full_like(rot, 0.1)
    tips = pair.robot.solve_many(ext, rot, friction=f)
    assert bits_equal(tips, pair.robot.solve_many(ext, rot, friction=f, warm_start=False))
    for row, r in enumerate(rot):
        one = pair.robot.solve(ext[row], rotation=r, friction=f)
        assert bits_equal(tips[row], one.tip_position)
    with pytest.raises(cannula.InputError) as info:
        pair.robot.solve_many(ext, rot, friction=f, warm_start=True)
    assert info.value.key == "warm_start"


# ---------------------------------------------------------------- ftl


def test_ftl_equals_the_cli(cli_json, pair):
    expected = cli_json("ftl", FRICTION)
    assert "unloaded_ftl_error" not in expected
    r = cannula.ftl(pair)
    assert r.ftl_error == expected["ftl_error"]
    assert bits_equal(r.profile, expected["profile"]["d"])
    assert r.frictionless_ftl_error == expected["frictionless_ftl_error"]
    assert isinstance(r.frictionless_ftl_error, float)
    assert_matches(r.friction_effect, expected["friction_effect"], "friction_effect")
    assert r.unloaded_ftl_error is None and r.stability is None
    assert expected["stability"] is None
    same = pair.robot.ftl(pair.deployment, friction=pair.friction)
    assert same.ftl_error == r.ftl_error and bits_equal(same.profile, r.profile)
    # The baseline is the frictionless deployment, and friction changes the deployment.
    free = pair.robot.ftl(pair.deployment)
    assert free.ftl_error == expected["frictionless_ftl_error"]
    assert free.frictionless_ftl_error is None and free.friction_effect is None
    assert not bits_equal(free.profile, r.profile)
    # friction_effect is where the two profiles differ most.
    gaps = np.abs(r.profile - free.profile)
    k = int(np.argmax(gaps))
    assert r.friction_effect == {"t": r.times[k], "d": r.profile[k], "frictionless_d": free.profile[k]}


def test_ftl_result_pickles_with_its_friction(pair):
    d = cannula.Deployment(pair.deployment.waypoints, steps=20, samples=50)
    r = pair.robot.ftl(d, friction=pair.friction)
    q = pickle.loads(pickle.dumps(r))
    assert q.ftl_error == r.ftl_error and q.frictionless_ftl_error == r.frictionless_ftl_error
    assert q.friction_effect == r.friction_effect and q.unloaded_ftl_error is None
    # Its shapes are solved again under the same friction: the same bits.
    for (s1, p1), (s2, p2) in zip(q.shapes(), r.shapes()):
        assert bits_equal(s1, s2) and bits_equal(p1, p2)


# ---------------------------------------------------------------- hysteresis


@pytest.mark.parametrize(
    "flags, kwargs",
    [
        ((), {}),
        (("--cycles", 2, "--step", 0.02), {"cycles": 2, "step": 0.02}),
    ],
)
def test_hysteresis_equals_the_cli(cli_json, pair, flags, kwargs):
    expected = cli_json("hysteresis", FRICTION, "--tube", 2, "--amplitude", 0.5, *flags)
    r = cannula.hysteresis(pair, 2, 0.5, **kwargs)
    assert_matches(r, expected)
    assert set(r) == set(expected)
    same = pair.robot.hysteresis(pair.configuration, 2, 0.5, friction=pair.friction, **kwargs)
    assert_matches(same, expected)


def test_the_hysteresis_loop_is_open_under_friction(pair):
    r = cannula.hysteresis(pair, 2, 0.5)
    points = r["points"]
    assert r["width"] > 1e-3 and r["dissipated_energy"] > 0.0
    assert all(p["dissipation"] >= 0.0 for p in points)
    # Each leg of ⌈|Δ|/S⌉ steps: 50, 100 and 100 steps of 0.01 rad, after the start.
    assert len(points) == 1 + 50 + 100 + 100
    inputs = np.array([p["rotation"] for p in points])
    r0 = pair.configuration.rotation[1]
    assert inputs[0] == r0 and inputs[50] == r0 + 0.5 and inputs[150] == r0 - 0.5
    assert inputs[-1] == r0 + 0.5
    assert r["input_work"] is not None and all(p["input_torque"] is not None for p in points)


def test_the_actuator_work_of_a_cycle_is_its_dissipation(pair):
    """Over the last cycle the robot returns to its state, so the work tube 2's actuator puts in
    (the trapezoidal rule on its torque) is the energy friction dissipates, to the rule's error:
    smaller with the step."""

    def mismatch(step):
        r = cannula.hysteresis(pair, 2, 0.5, step=step)
        return abs(r["input_work"] - r["dissipated_energy"]) / r["dissipated_energy"]

    coarse, fine = mismatch(0.01), mismatch(0.001)
    assert coarse < 5e-3 and fine < coarse / 10


def test_hysteresis_without_friction_is_closed(cli_json, pair):
    expected = cli_json("hysteresis", PAIR, "--tube", 2, "--amplitude", 0.5)
    plain = cannula.load(PAIR)
    r = cannula.hysteresis(plain, 2, 0.5)
    assert_matches(r, expected)
    # Closed to the solver's tolerance (1e-11 rad); under τ = 0.5 N·m/m it is 0.0126 rad wide.
    assert r["width"] < 1e-9 and r["dissipated_energy"] == 0.0 and r["input_work"] is None
    zero = pair.robot.hysteresis(pair.configuration, 2, 0.5, friction=cannula.Friction(0.0))
    assert_matches(zero, as_json(r))
    none = pair.robot.hysteresis(pair.configuration, 2, 0.5)
    assert_matches(none, as_json(r))


def test_hysteresis_in_degrees(pair):
    rad = pair.robot.hysteresis(pair.configuration, 2, math.radians(20.0), step=math.radians(0.5),
                                friction=pair.friction)
    deg = pair.robot.hysteresis(pair.configuration, 2, 20.0, step=0.5, friction=pair.friction,
                                degrees=True)
    assert_matches(deg, as_json(rad))
    assert deg["amplitude"] == math.radians(20.0) and deg["step"] == math.radians(0.5)


@pytest.mark.parametrize(
    "args, kwargs, key",
    [
        ((0, 0.5), {}, "tube"),
        ((3, 0.5), {}, "tube"),
        ((2, -0.5), {}, "amplitude"),
        ((2, math.nan), {}, "amplitude"),
        ((2, 0.5), {"step": 0.0}, "step"),
        ((2, 0.5), {"step": 1e-9}, "step"),
        ((2, 0.5), {"cycles": 0}, "cycles"),
        ((2, 0.5), {"tolerance": -1.0}, "tolerance"),
    ],
)
def test_bad_hysteresis_settings_name_the_keyword(pair, args, kwargs, key):
    for call in (
        lambda: cannula.hysteresis(pair, *args, **kwargs),
        lambda: pair.robot.hysteresis(pair.configuration, *args, friction=pair.friction, **kwargs),
    ):
        with pytest.raises(cannula.InputError) as info:
            call()
        assert info.value.key == key, str(info.value)


def test_hysteresis_refusals_are_the_clis(cli, tmp_path, pair):
    expected = cli_error(cli, "hysteresis", LOADED, "--tube", 2, "--amplitude", 0.5)
    with pytest.raises(cannula.InputError) as info:
        cannula.hysteresis(cannula.load(LOADED), 2, 0.5)
    assert str(info.value) == expected
    bare = tmp_path / "bare.toml"
    bare.write_text(FRICTION.read_text().split("\n[configuration]")[0])
    expected = cli_error(cli, "hysteresis", bare, "--tube", 2, "--amplitude", 0.5)
    with pytest.raises(cannula.InputError) as info:
        cannula.hysteresis(cannula.load(bare), 2, 0.5)
    assert str(info.value) == expected and info.value.key == "configuration"
    retracted = cannula.Configuration([0.1, 0.0], rotation=[0.0, 1.0])
    with pytest.raises(cannula.InputError) as info:
        pair.robot.hysteresis(retracted, 2, 0.5, friction=pair.friction)
    assert info.value.key == "tube" and "retracted" in str(info.value)


# ---------------------------------------------------------------- τ = 0 is the frictionless model


def test_zero_friction_is_frictionless_bit_for_bit(cli_json, tmp_path, pair):
    robot, c = pair.robot, pair.configuration
    zero = cannula.Friction(0.0, 0.0, "assembled")
    free = robot.solve(c)
    sol = robot.solve(c, friction=zero)
    assert sol.friction is None and sol.friction_band is None
    for name in ("tip_position", "tip_rotation", "base_twist", "tip_angles"):
        assert bits_equal(getattr(sol, name), getattr(free, name)), name
    assert bits_equal(sol.backbone(33)[1], free.backbone(33)[1])
    assert sol.stability["measure"] == free.stability["measure"]
    assert bits_equal(sol.compliance(), free.compliance())

    rot = np.column_stack([np.zeros(5), np.linspace(0.0, 3.0, 5)])
    ext = np.full_like(rot, 0.1)
    assert bits_equal(robot.solve_many(ext, rot, friction=zero), robot.solve_many(ext, rot))

    d = cannula.Deployment(pair.deployment.waypoints, steps=40, samples=100)
    a, b = robot.ftl(d, friction=zero), robot.ftl(d)
    assert a.ftl_error == b.ftl_error and bits_equal(a.profile, b.profile)
    assert a.frictionless_ftl_error is None and a.friction_effect is None

    # A file with a zero [friction] is the file without it, as the CLI has it.
    path = tmp_path / "zero.toml"
    path.write_text(with_friction(PAIR, "torque_per_length = 0.0"))
    expected = cli_json("solve", PAIR)
    assert bits_equal(cannula.solve(cannula.load(path)).tip_position, expected["tip_position"])
    assert bits_equal(cli_json("solve", path)["tip_position"], expected["tip_position"])


# ---------------------------------------------------------------- studies and pickling


def test_the_file_keeps_its_friction_through_toml_and_pickling(pair):
    for copy in (cannula.loads(pair.to_toml()), pickle.loads(pickle.dumps(pair))):
        assert copy.friction == pair.friction
    sol = cannula.solve(pair)
    back = pickle.loads(pickle.dumps(sol))
    assert back.friction == sol.friction and back.loads is None
    assert bits_equal(back.tip_position, sol.tip_position)
    assert as_json(back.friction_band) == as_json(sol.friction_band)


def test_sweep_of_a_friction_bound_equals_the_cli(cli_json, pair):
    args = ("--param", "friction.torque_per_length", "--from", 0.0, "--to", 0.5, "--count", 3)
    expected = cli_json("sweep", FRICTION, *args)
    expected.pop("out", None)
    r = cannula.sweep(pair, "friction.torque_per_length", 0.0, 0.5, 3)
    assert_matches(r, expected)
    # The file's bound gives the file's E, and no friction the frictionless E.
    assert r["ftl_error"][2] == cannula.ftl(pair).ftl_error
    assert r["ftl_error"][0] == pair.robot.ftl(pair.deployment).ftl_error


def test_sweep_of_a_configuration_under_friction_equals_the_cli(cli_json, pair):
    args = ("--param", "configuration.rotation[2]", "--from", 2.0, "--to", 3.0, "--count", 3)
    expected = cli_json("sweep", FRICTION, *args)
    expected.pop("out", None)
    r = cannula.sweep(pair, "configuration.rotation[2]", 2.0, 3.0, 3)
    assert_matches(r, expected)
    assert r["stable"] == [None, None, None]  # no stability test for frictional states


def test_plan_and_optimize_under_friction_equal_the_cli(cli_json, pair, tmp_path):
    expected = cli_json("plan", FRICTION, "--steps", 40, "--samples", 100)
    p = cannula.plan(pair, steps=40, samples=100)
    assert_matches(p, expected)
    assert "frictionless_ftl_error" in p and "friction_effect" in p
    assert cannula.loads(p["toml"]).friction == pair.friction  # the planned file keeps it
    assert p["analysis"].frictionless_ftl_error == p["frictionless_ftl_error"]
    kw = dict(knots=1, budget=30, steps=30, samples=100)
    flags = [x for k, v in kw.items() for x in (f"--{k}", v)]
    expected = cli_json("optimize", FRICTION, "--quiet", *flags)
    o = cannula.optimize(pair, **kw)
    assert_matches(o, expected, leave_out=("seconds",))
    # E under the file's friction, not the frictionless E.
    assert o["analysis"].ftl_error == o["ftl_error"]
    assert o["analysis"].frictionless_ftl_error != o["ftl_error"]


# ---------------------------------------------------------------- wrong types and sizes


def test_hysteresis_arguments_of_the_wrong_type(pair):
    from test_wrong_types import WEIRD, outcome

    c, f = pair.configuration, pair.friction
    calls = {
        "tube": lambda w: pair.robot.hysteresis(c, w, 0.5, friction=f),
        "amplitude": lambda w: pair.robot.hysteresis(c, 2, w, friction=f),
        "cycles": lambda w: pair.robot.hysteresis(c, 2, 0.05, w, friction=f),
        "step": lambda w: pair.robot.hysteresis(c, 2, 0.05, step=w, friction=f),
        "friction": lambda w: pair.robot.hysteresis(c, 2, 0.05, friction=w),
        "configuration": lambda w: pair.robot.hysteresis(w, 2, 0.05, friction=f),
    }
    for name, call in calls.items():
        kinds = {outcome(lambda: call(w)) for w in WEIRD}
        assert kinds - {"ok"}, name
    for w in WEIRD:
        outcome(lambda: cannula.Friction(w))
        outcome(lambda: cannula.Friction(0.1, w))
        outcome(lambda: cannula.Friction(0.1, 0.0, w))
        outcome(lambda: pair.robot.solve(c, friction=w))


def test_a_loop_no_memory_holds_is_a_memory_error(pair):
    with pytest.raises(MemoryError):
        pair.robot.hysteresis(pair.configuration, 2, 0.5, cycles=10**15, friction=pair.friction)
