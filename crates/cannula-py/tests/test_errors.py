"""Every documented error: InputError (a ValueError) naming the key as the CLI does,
SolveError (a RuntimeError) with the residual; bad shapes and NaN rejected before the solver
runs."""

import math
import pickle

import numpy as np
import pytest

import cannula

TUBES = """
[[tubes]]
name = "inner"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[[tubes]]
name = "outer"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692
"""
CONFIG = "\n[configuration]\nextension = [0.10, 0.10]\nrotation = [0.0, 2.8]\n"
DEPLOY = """
[deployment]
steps = 20
samples = 50
[[deployment.waypoints]]
t = 0.0
extension = [0.0, 0.0]
rotation = [0.0, 2.8]
[[deployment.waypoints]]
t = 1.0
extension = [0.10, 0.10]
rotation = [0.0, 2.8]
"""

NESTED = """
[[tubes]]
length = 0.3
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.77
outer_diameter = {od1}
inner_diameter = 0.001

[[tubes]]
length = 0.3
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.77
outer_diameter = 0.003
inner_diameter = {id2}
"""

# (name, file text, key the message must name); each is a bad input file.
BAD_FILES = [
    ("missing-curvature", "[[tubes]]\nlength = 0.3\nbending_stiffness = 1\ntorsional_stiffness = 1\n", "tubes[1]"),
    ("unknown-key", TUBES.replace("curvature = 12.0", "curvature = 12.0\ncurvatur = 1", 1), "tubes[1]"),
    ("nan-curvature", TUBES.replace("curvature = 12.0", "curvature = nan", 1), "tubes[1].curvature"),
    ("negative-length", TUBES.replace("length = 0.30", "length = -0.3", 1), "tubes[1].length"),
    ("curved-too-long", TUBES.replace("length = 0.30", "length = 0.30\ncurved_length = 0.4", 1), "tubes[1].curved_length"),
    ("both-stiffness", TUBES.replace("bending_stiffness = 1.0", "bending_stiffness = 1.0\nyoungs_modulus = 5e10", 1), "tubes[1]"),
    ("no-stiffness", "[[tubes]]\nlength = 0.3\ncurvature = 1\n", "tubes[1]"),
    ("bad-poisson", "[[tubes]]\nlength = 0.3\ncurvature = 1\nyoungs_modulus = 5e10\npoisson_ratio = 0.7\nouter_diameter = 0.002\ninner_diameter = 0.001\n", "tubes[1].poisson_ratio"),
    ("cannot-nest", NESTED.format(od1=0.002, id2=0.0015), "tubes[1].outer_diameter"),
    ("extension-count", TUBES + "\n[configuration]\nextension = [0.1]\nrotation = [0.0, 0.0]\n", "configuration.extension"),
    ("extension-too-long", TUBES + "\n[configuration]\nextension = [0.4, 0.1]\nrotation = [0.0, 0.0]\n", "configuration.extension[1]"),
    ("rotation-nan", TUBES + "\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0.0, nan]\n", "configuration.rotation[2]"),
    ("two-rotations", TUBES + "\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0.0, 0.0]\nactuator_rotation = [0.0, 0.0]\n", "configuration"),
    ("no-rotation", TUBES + "\n[configuration]\nextension = [0.1, 0.1]\n", "configuration"),
    ("steps-zero", TUBES + DEPLOY.replace("steps = 20", "steps = 0"), "deployment.steps"),
    ("waypoint-order", TUBES + DEPLOY.replace("t = 1.0", "t = 0.0"), "deployment.waypoints[2].t"),
    ("mixed-rotation", TUBES + DEPLOY.replace("extension = [0.10, 0.10]\nrotation", "extension = [0.10, 0.10]\nactuator_rotation"), "deployment.waypoints[2].actuator_rotation"),
    ("toml-syntax", TUBES + "\n[configuration\n", ""),
    ("unknown-table", TUBES + "\n[configurations]\nx = 1\n", ""),
]


def write(tmp_path, name, text, suffix=".toml"):
    path = tmp_path / (name + suffix)
    path.write_text(text)
    return path


@pytest.mark.parametrize("name,text,key", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_file_message_is_the_clis(cli, tmp_path, name, text, key):
    path = write(tmp_path, name, text)
    with pytest.raises(cannula.InputError) as info:
        cannula.load(str(path))
    err = info.value
    assert isinstance(err, ValueError)
    assert str(err).startswith(f"{path}: {key}") if key else str(err).startswith(f"{path}: ")
    if key:
        assert err.key == key
    assert err.file == str(path)
    done = cli("solve", path, check=False)
    assert done.returncode != 0 and done.stdout == ""
    assert done.stderr == f"error: {err}\n"


def test_bad_json_file_message_is_the_clis(cli, tmp_path):
    path = write(tmp_path, "bad", '{"tubes": [ {"length": 0.3,, } ] }', ".json")
    with pytest.raises(cannula.InputError) as info:
        cannula.load(path)
    assert "JSON syntax error" in str(info.value) and "line 1" in str(info.value)
    assert cli("solve", path, check=False).stderr == f"error: {info.value}\n"


def test_missing_file(cli, tmp_path):
    path = tmp_path / "nothing.toml"
    with pytest.raises(cannula.InputError) as info:
        cannula.load(path)
    assert str(info.value).startswith(f"{path}: cannot read the file")
    assert cli("solve", path, check=False).stderr == f"error: {info.value}\n"


def test_missing_tables_are_the_clis(cli, tmp_path):
    path = write(tmp_path, "tubes-only", TUBES)
    loaded = cannula.load(path)
    assert loaded.configuration is None and loaded.deployment is None
    with pytest.raises(cannula.InputError) as info:
        cannula.solve(loaded)
    assert info.value.key == "configuration"
    assert cli("solve", path, check=False).stderr == f"error: {info.value}\n"
    with pytest.raises(cannula.InputError) as info:
        cannula.ftl(loaded)
    assert info.value.key == "deployment"
    assert cli("ftl", path, check=False).stderr == f"error: {info.value}\n"


def test_no_convergence_is_a_solve_error_with_the_residual(cli, tmp_path):
    path = write(tmp_path, "pair", TUBES + CONFIG + DEPLOY)
    loaded = cannula.load(path)
    # No Newton iteration can reach a residual of 1e-300 rad.
    with pytest.raises(cannula.SolveError) as info:
        cannula.solve(loaded, tolerance=1e-300)
    err = info.value
    assert isinstance(err, RuntimeError)
    assert err.residual > 1e-300 and f"residual {err.residual:.3e} rad" in str(err)
    assert err.iterations > 0 and err.bifurcation_parameter == pytest.approx(1.872)
    assert cli("solve", path, "--tolerance", "1e-300", check=False).stderr == f"error: {err}\n"
    with pytest.raises(cannula.SolveError) as info:
        cannula.ftl(loaded, tolerance=1e-300)
    err = info.value
    # The first steps, nearly straight, can meet even this tolerance; a later one cannot.
    assert 1 <= err.step <= 20 and err.t == err.step / 20 and err.residual > 1e-300
    assert f"deployment step {err.step} of 20" in str(err)
    assert cli("ftl", path, "--tolerance", "1e-300", check=False).stderr == f"error: {err}\n"


# ---- errors of objects made in Python -----------------------------------------------------

def tube(**kw):
    args = dict(length=0.3, curvature=12.0, bending_stiffness=1.0, torsional_stiffness=0.77)
    args.update(kw)
    return cannula.Tube(**args)


MATERIAL = dict(youngs_modulus=50e9, poisson_ratio=0.33, outer_diameter=0.002, inner_diameter=0.0016)


@pytest.mark.parametrize("kw,key", [
    (dict(length=math.nan), "length"),
    (dict(length=0.0), "length"),
    (dict(curvature=math.inf), "curvature"),
    (dict(torsion=math.nan), "torsion"),
    (dict(bending_stiffness=-1.0), "bending_stiffness"),
    (dict(torsional_stiffness=0.0), "torsional_stiffness"),
    (dict(curved_length=0.5), "curved_length"),
    (dict(curved_length=-0.1), "curved_length"),
    (dict(torsional_stiffness=None), "torsional_stiffness"),
    (dict(youngs_modulus=1e9), ""),
    (dict(outer_diameter=math.nan), "outer_diameter"),
    (dict(bending_stiffness=None, torsional_stiffness=None), ""),
    (dict(bending_stiffness=None, torsional_stiffness=None, **dict(MATERIAL, poisson_ratio=0.6)), "poisson_ratio"),
    (dict(bending_stiffness=None, torsional_stiffness=None, **dict(MATERIAL, youngs_modulus=math.nan)), "youngs_modulus"),
    (dict(bending_stiffness=None, torsional_stiffness=None, **dict(MATERIAL, inner_diameter=0.003)), "inner_diameter"),
    (dict(bending_stiffness=None, torsional_stiffness=None, **dict(MATERIAL, inner_diameter=None)), "inner_diameter"),
    (dict(bending_stiffness=None, torsional_stiffness=None, **dict(MATERIAL, poisson_ratio=None)), "poisson_ratio"),
    (dict(bending_stiffness=None, torsional_stiffness=None, shear_modulus=1e10, **MATERIAL), ""),
])
def test_tube_errors_name_the_keyword(kw, key):
    with pytest.raises(cannula.InputError) as info:
        tube(**kw)
    assert info.value.key == key
    if key:
        assert str(info.value).startswith(f"{key}: ")


def test_robot_errors():
    with pytest.raises(cannula.InputError, match=r"^tubes: a robot needs at least one tube"):
        cannula.Robot([])
    with pytest.raises(cannula.InputError, match=r"^tubes\[2\]: must be a cannula.Tube, got int"):
        cannula.Robot([tube(), 3])
    inner = tube(outer_diameter=0.002, inner_diameter=0.001)
    outer = tube(outer_diameter=0.003, inner_diameter=0.0015)
    with pytest.raises(cannula.InputError) as info:
        cannula.Robot([inner, outer])
    assert info.value.key == "tubes[1].outer_diameter" and "cannot nest" in str(info.value)


@pytest.mark.parametrize("call,key,pattern", [
    (lambda r: r.solve([0.1], rotation=[0.0, 0.0]), "extension", "has 1 values but there are 2 tubes"),
    (lambda r: r.solve([0.1, 0.1], rotation=[0.0]), "rotation", "has 1 values but there are 2 tubes"),
    (lambda r: r.solve([[0.1, 0.1]], rotation=[0.0, 0.0]), "extension", r"must be a 1-D array, got shape \(1, 2\)"),
    (lambda r: r.solve(np.zeros((2, 2)), rotation=[0.0, 0.0]), "extension", r"got shape \(2, 2\)"),
    (lambda r: r.solve(0.1, rotation=[0.0, 0.0]), "extension", r"got shape \(\)"),
    (lambda r: r.solve(["a", 0.1], rotation=[0.0, 0.0]), "extension", "must be an array of numbers"),
    (lambda r: r.solve([0.1, math.nan], rotation=[0.0, 0.0]), "extension[2]", "must be a finite number, got NaN"),
    (lambda r: r.solve(np.array([0.1, 0.1]), rotation=np.array([math.inf, 0.0])), "rotation[1]", "must be a finite number"),
    (lambda r: r.solve([0.1, 0.1], actuator_rotation=[0.0, math.nan]), "actuator_rotation[2]", "finite"),
    (lambda r: r.solve([0.1, 0.4], rotation=[0.0, 0.0]), "extension[2]", "more than the tube's length"),
    (lambda r: r.solve([0.1, 0.1]), "", "give exactly one of `rotation` and `actuator_rotation`; neither"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], [0, 0]), "", "not both"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], tolerance=-1.0), "tolerance", "must be a positive number"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], max_step=math.nan), "max_step", "must be positive"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], max_iterations=0), "max_iterations", "at least 1"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], max_iterations=-3), "max_iterations", "non-negative integer"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], continuation="yes"), "continuation", "True or False"),
    (lambda r: r.solve([0.1, 0.1], [0, 0], tolerence=1e-9), "tolerence", "unknown solver option"),
    (lambda r: r.solve_many(np.full((4, 3), 0.1), np.zeros((4, 2))), "extension", r"shape \(M, 2\).*got shape \(4, 3\)"),
    (lambda r: r.solve_many(np.full(4, 0.1), np.zeros((4, 2))), "extension", r"got shape \(4,\)"),
    (lambda r: r.solve_many(np.full((4, 2), 0.1), np.zeros((3, 2))), "rotation", "has 3 rows but `extension` has 4"),
    (lambda r: r.solve_many(np.full((4, 2), 0.1), np.zeros((4, 2)), threads=0), "threads", "at least 1"),
    (lambda r: r.solve_many(np.full((4, 2), 0.1), np.zeros((4, 2)), np.zeros((4, 2))), "", "not both"),
    (lambda r: r.solve([0.1, 0.1], [0, 0]).backbone(1), "points", "at least 2, got 1"),
    (lambda r: r.solve([0.1, 0.1], [0, 0]).positions([0.0, 0.2]), "s[2]", r"in \[0, 0.1\]"),
    (lambda r: r.solve([0.1, 0.1], [0, 0]).positions(math.nan), "s", "arc length"),
    (lambda r: r.solve([0.1, 0.1], [0, 0]).frames([[0.0]]), "s", "1-D"),
])
def test_call_errors_name_the_key(paper_pair, call, key, pattern):
    with pytest.raises(cannula.InputError, match=pattern) as info:
        call(paper_pair)
    assert info.value.key == key
    if key:
        assert str(info.value).startswith(f"{key}: ") or str(info.value).startswith("row ")


def test_solve_many_names_the_bad_row(paper_pair):
    ext = np.full((5, 2), 0.1)
    ext[3, 1] = math.nan
    with pytest.raises(cannula.InputError) as info:
        paper_pair.solve_many(ext, np.zeros((5, 2)))
    assert str(info.value) == "row 3 (from 0): extension[2]: must be a finite number, got NaN"


def test_solve_many_no_convergence_names_the_row(paper_pair):
    with pytest.raises(cannula.SolveError) as info:
        rot = np.array([[0.0, 0.0], [0.0, 2.8], [0.0, 2.9]])  # Δ = 0 converges exactly
        paper_pair.solve_many(np.full((3, 2), 0.1), rot, tolerance=1e-300)
    assert info.value.row == 1 and str(info.value).startswith("row 1 (from 0): the torsional")
    assert info.value.residual > 1e-300


WP = [{"t": 0.0, "extension": [0.0, 0.0], "rotation": [0.0, 1.0]},
      {"t": 1.0, "extension": [0.1, 0.1], "rotation": [0.0, 1.0]}]


@pytest.mark.parametrize("kw,key,pattern", [
    (dict(waypoints=WP, steps=0), "steps", "at least 1"),
    (dict(waypoints=WP, samples=1), "samples", "at least 2"),
    (dict(waypoints=WP[:1]), "waypoints", "at least two waypoints"),
    (dict(waypoints=[WP[0], dict(WP[1], t=0.0)]), "waypoints[2].t", "does not come after"),
    (dict(waypoints=[dict(WP[0], t=0.5), WP[1]]), "waypoints[1].t", "first waypoint must be at t = 0"),
    (dict(waypoints=[WP[0], dict(WP[1], t=0.9)]), "waypoints[2].t", "last waypoint must be at t = 1"),
    (dict(waypoints=[WP[0], dict(WP[1], t=math.nan)]), "waypoints[2].t", r"in \[0, 1\]"),
    (dict(waypoints=[WP[0], {"t": 1.0, "extension": [0.1, 0.1], "actuator_rotation": [0.0, 1.0]}]),
     "waypoints[2].actuator_rotation", "same rotation input"),
    (dict(waypoints=[WP[0], dict(WP[1], extension=[0.1])]), "waypoints[2].extension", r"has 1 values but waypoints\[1\] has 2"),
    (dict(waypoints=[WP[0], dict(WP[1], extension=[0.1, math.nan])]), "waypoints[2].extension[2]", "finite"),
    (dict(waypoints=[WP[0], dict(WP[1], speed=1)]), "waypoints[2]", "unknown key `speed`"),
    (dict(waypoints=[WP[0], {"t": 1.0, "rotation": [0.0, 1.0]}]), "waypoints[2]", "missing key `extension`"),
    (dict(waypoints=[WP[0], {"extension": [0.1, 0.1], "rotation": [0.0, 1.0]}]), "waypoints[2]", "missing key `t`"),
    (dict(waypoints=[WP[0], {"t": 1.0, "extension": [0.1, 0.1]}]), "waypoints[2]", "neither is given"),
    (dict(waypoints=[WP[0], 7]), "waypoints[2]", "must be a mapping"),
])
def test_deployment_errors_name_the_key(kw, key, pattern):
    with pytest.raises(cannula.InputError, match=pattern) as info:
        cannula.Deployment(**kw)
    assert info.value.key == key


def test_deployment_that_does_not_fit_the_robot(paper_pair):
    d = cannula.Deployment(waypoints=[{"t": 0.0, "extension": [0.0, 0.0, 0.0], "rotation": [0.0] * 3},
                                      {"t": 1.0, "extension": [0.1] * 3, "rotation": [0.0] * 3}])
    with pytest.raises(cannula.InputError) as info:
        paper_pair.ftl(d)
    assert str(info.value) == "waypoints[1].extension: has 3 values but there are 2 tubes"
    d = cannula.Deployment(waypoints=[WP[0], dict(WP[1], extension=[0.5, 0.1])])
    with pytest.raises(cannula.InputError, match=r"^waypoints\[2\].extension\[1\]: 0.5 is more than"):
        paper_pair.ftl(d)


def test_loads_errors():
    with pytest.raises(cannula.InputError, match='^format: must be "toml", "json" or None'):
        cannula.loads("", format="yaml")
    with pytest.raises(cannula.InputError, match=r"^robot.toml: tubes\[1\]: missing key `curvature`"):
        cannula.loads("[[tubes]]\nlength = 0.3\n", label="robot.toml")


def test_impractical_tubes_and_configurations_are_refused_before_solving(paper_pair):
    """A tube no tube can be (more than 100 turns of curvature over its curved part,
    docs/limits.md) is an InputError naming its key when it is made, and a configuration
    whose integration would need more Runge–Kutta steps than the library's bound is an
    InputError before solving, not hours of work."""
    with pytest.raises(cannula.InputError, match=r"^curvature: .*more than the 100 turns"):
        tube(curvature=1e9)
    with pytest.raises(cannula.InputError, match="Runge–Kutta steps"):
        paper_pair.solve([0.1, 0.1], [0.0, 1.0], max_step=1e-12)
    with pytest.raises(cannula.InputError, match="Runge–Kutta steps"):
        paper_pair.solve_many([[0.1, 0.1]], [[0.0, 1.0]], max_step=1e-12)
    # The limits are far from physical robots: 1000 1/m over 10 cm is ~333 steps.
    assert cannula.Robot([tube(curvature=1000.0)]).solve([0.1], [0.0]).stats["rk_steps"] < 1000
