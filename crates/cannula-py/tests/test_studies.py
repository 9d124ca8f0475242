"""The studies of the command line from Python (docs/python.md, "Studies"): each returns the
numbers of the matching `--json`, bit for bit, with the JSON's keys, arrays where the JSON has
lists of numbers; under loads through the library's model seam, as the CLI."""

import json
import pickle

import numpy as np
import pytest

import cannula
from conftest import REPO
from jsonmatch import as_json, assert_matches, bits_equal

# Every robot example, with or without [loads] (the studies take the file's model).
ROBOTS = sorted(
    p for p in (REPO / "examples").glob("*.toml") if not p.name.endswith("-task.toml")
)
PAIR = REPO / "examples" / "paper-pair.toml"
LOADED = REPO / "examples" / "loaded-pair.toml"
HELICAL = REPO / "examples" / "helical-pair.toml"
THREE = REPO / "examples" / "nitinol-three-tube.toml"
TASK = REPO / "examples" / "design-task.toml"


def cli_error(cli, *args):
    """The message of a failing command, without `error: ` and the newline."""
    done = cli(*args, check=False)
    assert done.returncode != 0 and done.stdout == ""
    assert done.stderr.startswith("error: ")
    return done.stderr[len("error: ") :].rstrip("\n")


# ---------------------------------------------------------------- plan


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.name)
def test_plan_equals_cli(cli_json, path):
    expected = cli_json("plan", path)
    r = cannula.plan(cannula.load(path))
    assert_matches(r, expected)
    assert ("unloaded_ftl_error" in r) == ("\n[loads]" in path.read_text())
    # The planned deployment is the one of the planned file, and its analysis the plan's.
    assert isinstance(r["deployment"], cannula.Deployment)
    assert cannula.loads(r["toml"]).deployment == r["deployment"]
    assert r["analysis"].ftl_error == r["ftl_error"]
    assert r["analysis"].steps == r["steps"] and r["analysis"].samples == r["samples"]


@pytest.mark.parametrize("path", [PAIR, LOADED], ids=lambda p: p.name)
def test_plan_counts_equal_the_flags(cli_json, path):
    expected = cli_json("plan", path, "--steps", 37, "--samples", 90)
    r = cannula.plan(cannula.load(path), steps=37, samples=90)
    assert_matches(r, expected)
    assert r["deployment"].steps == 37 and r["deployment"].samples == 90


@pytest.mark.parametrize("path", [PAIR, LOADED, HELICAL], ids=lambda p: p.name)
def test_plan_analysis_is_cannula_ftl_of_the_planned_file(cli_json, path, tmp_path):
    r = cannula.plan(cannula.load(path))
    planned = tmp_path / "planned.toml"
    planned.write_text(r["toml"])
    expected = cli_json("ftl", planned)
    a = r["analysis"]
    assert a.ftl_error == expected["ftl_error"]
    assert bits_equal(a.profile, expected["profile"]["d"])
    assert a.exact_possible == expected["exact"]["possible"]
    assert a.unloaded_ftl_error == expected.get("unloaded_ftl_error")


def test_plan_solver_options_reach_the_library(cli_json):
    expected = cli_json("plan", PAIR, "--tolerance", "1e-9", "--max-iterations", 12)
    r = cannula.plan(cannula.load(PAIR), tolerance=1e-9, max_iterations=12)
    assert_matches(r, expected)


def test_plan_refusals_are_the_clis(cli, tmp_path):
    bare = tmp_path / "bare.toml"
    bare.write_text(
        "[[tubes]]\nlength = 0.3\ncurvature = 12.0\nbending_stiffness = 1.0\n"
        "torsional_stiffness = 0.77\n"
    )
    loaded = cannula.load(bare)
    for run, command in [(cannula.plan, "plan"), (cannula.optimize, "optimize")]:
        with pytest.raises(cannula.InputError) as info:
            run(loaded)
        assert info.value.key == "configuration" and info.value.file == str(bare)
        assert str(info.value) == cli_error(cli, command, bare)
    with pytest.raises(cannula.InputError, match="^steps: must be at least 1, got 0$"):
        cannula.plan(cannula.load(PAIR), steps=0)
    with pytest.raises(cannula.InputError, match="^samples: must be at least 2, got 1$"):
        cannula.plan(cannula.load(PAIR), samples=1)
    assert cli_error(cli, "plan", PAIR, "--steps", 0) == "--steps: must be at least 1, got 0"


# ---------------------------------------------------------------- optimize

OPTIMIZE_CASES = [
    (PAIR, dict(knots=2, budget=60, seed=3, steps=40, samples=200)),
    (LOADED, dict(budget=40, steps=20, samples=100)),
    (HELICAL, dict(knots=1, budget=30, steps=30, samples=100)),
]


@pytest.mark.parametrize("path, kw", OPTIMIZE_CASES, ids=lambda c: getattr(c, "name", ""))
def test_optimize_equals_cli(cli_json, path, kw):
    flags = [x for k, v in kw.items() for x in (f"--{k}", v)]
    expected = cli_json("optimize", path, "--quiet", *flags)
    r = cannula.optimize(cannula.load(path), **kw)
    assert "seconds" not in r
    assert_matches(r, expected, leave_out=("seconds",))
    assert r["analysis"].ftl_error == r["ftl_error"]
    assert r["analysis"].steps == kw["steps"]
    if "\n[loads]" in path.read_text():
        # E under the file's loads, not the unloaded E.
        assert r["analysis"].unloaded_ftl_error is not None
        assert r["ftl_error"] != r["analysis"].unloaded_ftl_error


def test_optimize_takes_the_files_settings(cli_json, tmp_path):
    text = PAIR.read_text() + "\n[optimize]\nknots = 1\nbudget = 30\nsteps = 25\nsamples = 80\n"
    path = tmp_path / "with-settings.toml"
    path.write_text(text)
    expected = cli_json("optimize", path, "--quiet")
    r = cannula.optimize(cannula.load(path))
    assert_matches(r, expected, leave_out=("seconds",))
    assert r["deployment"].steps == 25 and r["knots"] == 1
    # A keyword overrides the file, as a flag does.
    expected = cli_json("optimize", path, "--quiet", "--seed", 7)
    assert_matches(cannula.optimize(cannula.load(path), seed=7), expected, leave_out=("seconds",))


def test_optimize_is_deterministic_and_its_errors_name_the_keyword(cli):
    loaded = cannula.load(PAIR)
    kw = dict(knots=1, budget=20, steps=15, samples=50)
    a, b = cannula.optimize(loaded, **kw), cannula.optimize(loaded, **kw)
    assert a["ftl_error"] == b["ftl_error"] and a["deployment"] == b["deployment"]
    with pytest.raises(cannula.InputError) as info:
        cannula.optimize(loaded, knots=0)
    assert info.value.key == "knots"
    assert "--" + str(info.value) == cli_error(cli, "optimize", PAIR, "--knots", 0, "--quiet")
    with pytest.raises(cannula.InputError, match="^seed: must be a non-negative integer"):
        cannula.optimize(loaded, seed=-1)
    with pytest.raises(cannula.InputError, match="^budget: must be a non-negative integer"):
        cannula.optimize(loaded, budget=-5)


# ---------------------------------------------------------------- design


@pytest.mark.parametrize("top", [None, 2])
def test_design_equals_cli(cli_json, top):
    flags = [] if top is None else ["--top", top]
    expected = cli_json("design", TASK, *flags)
    task = cannula.load_task(TASK)
    r = cannula.design(task) if top is None else cannula.design(task, top=top)
    assert_matches(r, expected)
    assert len(r["candidates"]) == len(expected["candidates"])


def test_design_candidates_are_the_written_file(cli, tmp_path):
    out = tmp_path / "best.toml"
    cli("design", TASK, "-o", out)
    written = cannula.load(out)
    best = cannula.design(cannula.load_task(TASK))["candidates"][0]
    assert best["robot"] == written.robot
    assert best["deployment"] == written.deployment
    assert bits_equal(written.configuration.extension, best["configuration"]["extension"])
    # The best design's analysis is `cannula ftl` of that file.
    r = cannula.design(cannula.load_task(TASK))
    expected = json.loads(cli("ftl", out, "--json").stdout)
    assert r["analysis"].ftl_error == expected["ftl_error"]
    assert r["analysis"].ftl_error == best["ftl_error"]


def test_task_reads_like_the_cli_and_pickles(cli, tmp_path):
    task = cannula.load_task(TASK)
    assert task.label == str(TASK)
    assert [t.name for t in task.catalog][:2] == ["inner-20", "inner-14"]
    assert task.target["point"].shape == (3,)
    copy = pickle.loads(pickle.dumps(task))
    assert_matches(cannula.design(copy), json.loads(cli("design", TASK, "--json").stdout))
    bad = tmp_path / "bad-task.toml"
    bad.write_text(TASK.read_text().replace("[target]", "[target]\nwobble = 1", 1))
    with pytest.raises(cannula.InputError) as info:
        cannula.load_task(bad)
    assert str(info.value) == cli_error(cli, "design", bad)
    with pytest.raises(cannula.InputError) as info:
        cannula.load_task(tmp_path / "nowhere.toml")
    assert str(info.value) == cli_error(cli, "design", tmp_path / "nowhere.toml")


def test_no_feasible_design_is_the_clis_message(cli, tmp_path):
    far = tmp_path / "far-task.toml"
    text = TASK.read_text()
    start = text.index("[target]")
    end = text.index("\n[", start + 1)
    far.write_text(text[:start] + "[target]\npoint = [0.0, 0.0, 5.0]\n" + text[end:])
    with pytest.raises(cannula.InputError) as info:
        cannula.design(cannula.load_task(far))
    assert info.value.file == str(far)
    assert str(info.value) == cli_error(cli, "design", far)
    with pytest.raises(cannula.InputError, match="^top: must be at least 1, got 0$"):
        cannula.design(cannula.load_task(TASK), top=0)


# ---------------------------------------------------------------- branches and snap-free


@pytest.mark.parametrize("tube, points", [(2, 360), (1, 360), (2, 61)])
def test_branches_equal_cli(cli_json, tube, points):
    expected = cli_json("branches", PAIR, "--tube", tube, "--points", points)
    loaded = cannula.load(PAIR)
    r = loaded.robot.branches(loaded.configuration, tube, points=points)
    assert_matches(r, expected)
    assert len(r["points"]) == len(expected["points"]) and r["tube"] == tube


def test_branches_of_a_snapping_pair_have_folds(cli_json, tmp_path):
    # Longer overlap: λ above π²/4, so the curve folds and a rotation snaps.
    path = tmp_path / "long-pair.toml"
    path.write_text(PAIR.read_text().replace("extension = [0.10, 0.10]", "extension = [0.2, 0.2]", 1))
    expected = cli_json("branches", path, "--tube", 2)
    loaded = cannula.load(path)
    r = loaded.robot.branches(loaded.configuration, 2)
    assert r["folds"] and not r["monotone"]
    assert_matches(r, expected)


@pytest.mark.parametrize("path", [PAIR, HELICAL, THREE], ids=lambda p: p.name)
def test_snap_free_equals_cli(cli_json, path):
    expected = cli_json("stability", path)
    loaded = cannula.load(path)
    r = loaded.robot.snap_free(loaded.configuration)
    assert_matches(r, expected)


def test_stability_studies_refuse_loads_with_the_librarys_message(cli):
    loaded = cannula.load(LOADED)
    robot, config = loaded.robot, loaded.configuration
    for run, command in [
        (lambda: robot.branches(config, 2, loads=loaded.loads), ("branches", "--tube", 2)),
        (lambda: robot.snap_free(config, loads=loaded.loads), ("stability",)),
    ]:
        with pytest.raises(cannula.InputError) as info:
            run()
        assert info.value.key == "loads"
        assert cli_error(cli, command[0], LOADED, *command[1:]) == f"{LOADED}: {info.value}"
    # Loads all zero are the torsion model, as a file without [loads].
    zero = cannula.Loads()
    assert_matches(robot.snap_free(config, loads=zero), as_json(robot.snap_free(config)))


def test_branches_refusals_name_the_argument(cli):
    loaded = cannula.load(PAIR)
    robot, config = loaded.robot, loaded.configuration
    with pytest.raises(cannula.InputError, match="^tube: must be a tube of the robot, 1 to 2, got 3$"):
        robot.branches(config, 3)
    with pytest.raises(cannula.InputError, match="^points: must be between 2 and 100000, got 1$"):
        robot.branches(config, 2, points=1)
    one_out = cannula.Configuration([0.1, 0.0], rotation=[0.0, 0.0])
    with pytest.raises(cannula.InputError) as info:
        robot.branches(one_out, 1)
    assert "two present tubes" in str(info.value)


# ---------------------------------------------------------------- sweep

SWEEP_CASES = [
    (PAIR, "configuration.rotation[2]", 0.0, 3.0, 7),
    (PAIR, "tubes.curvature", 8.0, 14.0, 4),
    (LOADED, "loads.tip_force[2]", 0.0, 0.2, 3),
    (HELICAL, "deployment.waypoints.rotation[2]", 0.0, 0.5, 3),
    (PAIR, "tubes[1].curvature", 12.0, 12.0, 1),
]


@pytest.mark.parametrize("path, param, start, stop, count", SWEEP_CASES)
def test_sweep_equals_cli(cli_json, tmp_path, path, param, start, stop, count):
    expected = cli_json(
        "sweep", path, "--param", param, "--from", start, "--to", stop, "--count", count,
        "--out", tmp_path / "out", "--quiet",
    )
    r = cannula.sweep(cannula.load(path), param, start, stop, count)
    assert "out" not in r
    assert_matches(r, expected, leave_out=("out",))
    assert r["values"].shape == (count,)
    assert r[r["measure"]].shape == ((count,) if r["measure"] == "ftl_error" else (count, 3))


def test_sweep_refusals_are_the_clis(cli, tmp_path):
    loaded = cannula.load(PAIR)
    out = tmp_path / "out"
    base = ["sweep", PAIR, "--from", 0, "--to", 1, "--out", out, "--quiet"]
    with pytest.raises(cannula.InputError) as info:
        cannula.sweep(loaded, "tubes[1].colour", 0.0, 1.0, 3)
    assert info.value.key == "param"
    assert "--" + str(info.value) == cli_error(cli, *base, "--param", "tubes[1].colour", "--count", 3)
    with pytest.raises(cannula.InputError, match="^count: must be at least 1, got 0$"):
        cannula.sweep(loaded, "tubes.curvature", 0.0, 1.0, 0)
    with pytest.raises(cannula.InputError, match="^count: 100001 is more than the maximum"):
        cannula.sweep(loaded, "tubes.curvature", 0.0, 1.0, 100_001)
    with pytest.raises(cannula.InputError, match="^stop: must be a finite number, got NaN$"):
        cannula.sweep(loaded, "tubes.curvature", 0.0, float("nan"), 3)
    # A value that makes the file invalid: the library's message, after the file's label.
    with pytest.raises(cannula.InputError) as info:
        cannula.sweep(loaded, "tubes[1].length", 0.05, 0.3, 2)
    assert info.value.file == str(PAIR)
    args = ["--param", "tubes[1].length", "--count", 2]
    assert str(info.value) == cli_error(cli, *base[:2], "--from", 0.05, "--to", 0.3, "--out", out, *args)


# ---------------------------------------------------------------- results are plain data


def test_study_results_are_new_arrays_and_pickle():
    loaded = cannula.load(PAIR)
    r = loaded.robot.branches(loaded.configuration, 2, points=20)
    a = r["points"][0]["tip_angles"]
    assert a.flags.c_contiguous and a.flags.writeable and a.flags.owndata
    s = cannula.sweep(loaded, "configuration.rotation[2]", 0.0, 1.0, 3)
    copy = pickle.loads(pickle.dumps(s))
    assert bits_equal(copy["tip_position"], s["tip_position"])
    p = pickle.loads(pickle.dumps(cannula.plan(loaded, steps=20, samples=50)))
    assert p["deployment"].steps == 20 and p["analysis"].ftl_error == p["ftl_error"]
    assert np.isfinite(p["ftl_error"])
