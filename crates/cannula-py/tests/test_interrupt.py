"""Ctrl-C interrupts the long calls: a child process starts one that would run for minutes, gets
SIGINT a moment later, and must see KeyboardInterrupt at once (not when the call ends), with
the package still working afterwards. Where the library reports progress (`optimize`, `sweep`)
the computation itself stops too: the child goes idle soon after the interrupt."""

import json
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import REPO

# Each case builds its arguments, then prints "ready" and makes the call; each call would run
# for minutes on two cores (ftl: 20 000 loaded steps; sweep: 4000 deployments; optimize: a
# budget of 10⁷ evaluations; design: 48 catalog tubes in sets of up to three) but hysteresis:
# 12 500 friction steps, about 14 s, as the loop keeps every state (about 150 kB each).
CASES = {
    "ftl": """
        l = cannula.load(REPO / "examples" / "loaded-pair.toml")
        d = cannula.Deployment(l.deployment.waypoints, steps=20_000, samples=2)
        call = lambda: l.robot.ftl(d, loads=l.loads)
    """,
    "sweep": """
        l = cannula.load(REPO / "examples" / "paper-pair.toml")
        call = lambda: cannula.sweep(l, "tubes.curvature", 6.0, 14.0, 4000)
    """,
    "optimize": """
        l = cannula.load(REPO / "examples" / "paper-pair.toml")
        call = lambda: cannula.optimize(l, budget=10_000_000)
    """,
    "design": """
        task = cannula.load_task(sys.argv[2])
        call = lambda: cannula.design(task, top=20)
    """,
    "hysteresis": """
        l = cannula.load(REPO / "examples" / "friction-pair.toml")
        call = lambda: cannula.hysteresis(l, 2, 0.5, step=1e-4)
    """,
}

CHILD = """
import json, signal, sys, time
from pathlib import Path
# Python raises KeyboardInterrupt on SIGINT only if SIGINT was not ignored when it started,
# and a shell's background job (or a CI runner) may start it ignored: restore the handler a
# terminal session has.
signal.signal(signal.SIGINT, signal.default_int_handler)
import cannula
REPO = Path({repo!r})
{setup}
print("ready", flush=True)
start = time.monotonic()
try:
    call()
    print(json.dumps({{"outcome": "finished", "after": time.monotonic() - start}}))
except KeyboardInterrupt:
    after = time.monotonic() - start
    # The package works after an interrupt.
    sol = cannula.solve(cannula.load(REPO / "examples" / "paper-pair.toml"))
    # When the process (every thread) goes idle: the first half second, within 10 s, in
    # which it spends under 10 ms of CPU; None if it keeps working.
    idle = None
    for k in range(20 if sys.argv[1] in ("optimize", "sweep") else 0):
        cpu0 = time.process_time()
        time.sleep(0.5)
        if time.process_time() - cpu0 < 0.01:
            idle = 0.5 * k
            break
    print(json.dumps({{"outcome": "interrupted", "after": after, "idle_after": idle,
                       "tip": float(sol.tip_position[2])}}))
"""


def big_task(path):
    """examples/design-task.toml with its catalog four times over (curvatures 3 % apart) and
    sets of up to three tubes."""
    import re

    text = (REPO / "examples" / "design-task.toml").read_text()
    head, rest = text.split("[target]", 1)
    blocks = []
    for k in range(4):
        for b in head.split("[[catalog]]")[1:]:
            b = re.sub(r'name = "([^"]+)"', lambda m: f'name = "{m.group(1)}-{k}"', b)
            b = re.sub(
                r"^curvature = ([0-9.]+)",
                lambda m: f"curvature = {float(m.group(1)) * (1 + 0.03 * k)}",
                b,
                flags=re.M,
            )
            blocks.append("[[catalog]]" + b)
    path.write_text("".join(blocks) + "[target]" + rest.replace("max_tubes = 2", "max_tubes = 3"))
    return path


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child needs POSIX signals")
@pytest.mark.parametrize("case", sorted(CASES))
def test_ctrl_c_interrupts_promptly(case, tmp_path):
    script = CHILD.format(repo=str(REPO), setup=textwrap.dedent(CASES[case]))
    task = big_task(tmp_path / "big-task.toml")
    child = subprocess.Popen(
        [sys.executable, "-c", script, case, str(task)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(1.0)  # well inside the call
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
        assert child.returncode == 0, err
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    report = json.loads(out.strip().splitlines()[-1])
    assert report["outcome"] == "interrupted", report
    # KeyboardInterrupt at once: the waiting thread looks for signals every 20 ms. (The
    # bound is generous for a loaded machine; uninterrupted, each call runs for minutes.)
    assert report["after"] < 1.0 + 10.0, report
    assert time.monotonic() - sent < 60.0
    assert report["tip"] > 0.09
    if case in ("optimize", "sweep"):
        # The library's progress reports stop the work itself: the process goes idle once the
        # variants or the generation in progress are done (uninterrupted it would work on
        # for minutes).
        assert report["idle_after"] is not None, report
