"""The package under test is the installed distribution, and, in ci.sh's run of the suite
against the wheel, no Rust toolchain is on the PATH."""

import importlib.metadata
import os
import shutil
import sysconfig
from pathlib import Path

import pytest

import cannula

# The distribution's name on the package index (the import name is `cannula`): see
# docs/python.md, "Install".
DISTRIBUTION = "cannula-ctr"


def test_cannula_is_the_installed_wheel():
    dist = importlib.metadata.distribution(DISTRIBUTION)
    assert dist.version == cannula.__version__
    # Imported from the environment's site-packages, not from the source tree.
    site = Path(sysconfig.get_paths()["platlib"]).resolve()
    assert Path(cannula.__file__).resolve().parent == site / "cannula"
    # One wheel for every CPython >= 3.9: the stable ABI.
    tags = [line.split(":", 1)[1].strip() for line in dist.read_text("WHEEL").splitlines()
            if line.startswith("Tag:")]
    assert tags and all(t.startswith("cp39-abi3-") for t in tags), tags
    assert dist.metadata["Requires-Python"] == ">=3.9"


@pytest.mark.skipif(
    os.environ.get("CANNULA_EXPECT_NO_RUST") != "1",
    reason="only in ci.sh's run against the wheel (CANNULA_EXPECT_NO_RUST=1)",
)
def test_no_rust_on_the_path():
    assert shutil.which("cargo") is None, shutil.which("cargo")
    assert shutil.which("rustc") is None, shutil.which("rustc")
    # ... and the package works without it.
    tube = cannula.Tube(length=0.3, curvature=12.0, bending_stiffness=1.0,
                        torsional_stiffness=1 / 1.3)
    sol = cannula.Robot([tube, tube]).solve([0.1, 0.1], rotation=[0.0, 2.792526803190927])
    assert abs(sol.tip_position[2] - 0.096744) < 1e-6
