"""The Fig. 4 sweep of examples/fig4_ray.py: through multiprocessing (always) and as Ray
tasks (when Ray is installed), equal bit for bit to the same sweep in this process."""

import importlib.util
import math
import os
import sys

import pytest

from conftest import REPO

EXAMPLES_DIR = REPO / "crates" / "cannula-py" / "examples"
# Few angles, coarse deployments: the test runs in seconds.
ANGLES = [0.0, 90.0, 160.0, 180.0]
STEPS, SAMPLES = 40, 200


@pytest.fixture(scope="module")
def fig4():
    # On the path, so that spawned worker processes can import it too.
    sys.path.insert(0, str(EXAMPLES_DIR))
    spec = importlib.util.spec_from_file_location("fig4_ray", EXAMPLES_DIR / "fig4_ray.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["fig4_ray"] = module
    spec.loader.exec_module(module)
    yield module
    sys.path.remove(str(EXAMPLES_DIR))


@pytest.fixture(scope="module")
def serial(fig4):
    return fig4.sweep_serial(ANGLES, STEPS, SAMPLES)


def same_results(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.ftl_error == y.ftl_error and x.worst == y.worst
        assert x.exact_possible == y.exact_possible and x.exact_reason == y.exact_reason
        assert x.profile.tobytes() == y.profile.tobytes()


def test_the_sweep_shows_fig4(serial):
    e = {a: r.ftl_error for a, r in zip(ANGLES, serial)}
    # Coplanar pairs (0°, 180°) follow the leader exactly; at 90° and 160° they do not.
    assert e[0.0] <= 1e-9 and e[180.0] <= 1e-9
    assert serial[0].exact_possible and serial[-1].exact_possible
    assert e[90.0] > 1e-4 and e[160.0] > 1e-4
    assert not serial[1].exact_possible


def test_multiprocessing_sweep(fig4, serial):
    same_results(fig4.sweep_multiprocessing(ANGLES, STEPS, SAMPLES, processes=2), serial)


def import_ray():
    """Ray, set up for a local cluster that stays on this machine: no usage statistics sent,
    and every Ray process bound to 127.0.0.1 (Ray's single-machine mode) rather than to the
    machine's outward address. With CANNULA_REQUIRE_RAY=1 (ci.sh sets it) a missing Ray
    fails the test instead of skipping it."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    if os.environ.get("CANNULA_REQUIRE_RAY") == "1":
        import ray  # an ImportError fails the test

        return ray
    return pytest.importorskip(
        "ray", reason="Ray is not installed (`pip install ray` to run the Ray example's test)"
    )


def test_ray_sweep(fig4, serial):
    """The sweep as Ray tasks on a local cluster of two worker processes (no dashboard)."""
    ray = import_ray()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        assert ray.cluster_resources()["CPU"] == 2
        if os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] == "0":
            assert [n["NodeManagerAddress"] for n in ray.nodes()] == ["127.0.0.1"]
        same_results(fig4.sweep_ray(ANGLES, STEPS, SAMPLES), serial)
    finally:
        ray.shutdown()


def test_the_160_degree_point_is_the_clis(cli_json, fig4):
    """At the paper's settings (200 × 1000) the 160° point is `cannula ftl` of
    examples/paper-pair.toml, bit for bit (E = 2.52 mm)."""
    assert math.radians(160.0) == 2.792526803190927
    r = fig4.fig4_point(fig4.pair(), 160.0, 200, 1000)
    expected = cli_json("ftl", REPO / "examples" / "paper-pair.toml")
    assert r.ftl_error == expected["ftl_error"]
    assert abs(r.ftl_error - 2.52e-3) < 5e-6
