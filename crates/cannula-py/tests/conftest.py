"""Shared fixtures: the repository, the example files and the `cannula` CLI binary.

The CLI is found through the environment variable CANNULA_BIN, else at
target/release/cannula in the repository (build it with `cargo build --release -p
cannula-cli`); tests that compare with it are skipped, saying so, when it is not there.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
# The robot examples: not the design tasks (`*-task.toml`, `cannula design`'s input).
EXAMPLES = sorted(p for p in (REPO / "examples").glob("*.toml") if not p.name.endswith("-task.toml"))
# Those whose tubes are all of the constant form, unkeyed (what `cannula.Tube`'s constant-form
# keywords rebuild).
CONSTANT_EXAMPLES = [
    p
    for p in EXAMPLES
    if not any(k in p.read_text() for k in ("[[tubes.segments]]", "[tubes.profile]", "keyed = true"))
]


def cli_path():
    return Path(os.environ.get("CANNULA_BIN", REPO / "target" / "release" / "cannula"))


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI: cli(*args) -> CompletedProcess (text)."""
    path = cli_path()
    if not path.is_file():
        pytest.skip(
            f"the cannula CLI is not at {path}: build it with "
            "`cargo build --release -p cannula-cli` or set CANNULA_BIN"
        )

    def run(*args, check=True):
        done = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if check and done.returncode != 0:
            raise AssertionError(f"cannula {' '.join(map(str, args))} failed: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli_json(*args) -> the parsed --json output of a successful command."""

    def run(*args):
        return json.loads(cli(*args, "--json").stdout)

    return run


@pytest.fixture()
def paper_pair():
    """The paper's pair: two 0.3-m tubes, κ = 12 1/m, EI = 1, GJ = 1/1.3."""
    import cannula

    tube = cannula.Tube(
        length=0.30, curvature=12.0, bending_stiffness=1.0, torsional_stiffness=1.0 / 1.3
    )
    return cannula.Robot([tube, tube])
