"""cannula: mechanics of concentric tube robots and follow-the-leader deployment.

The Rust library behind the ``cannula`` command, for Python: load an input file or build
tubes and robots, solve configurations (one, or many in parallel), analyse deployments, and
run the studies of the command line (plan, optimize, design, branches, the snap-free test,
sweep, the hysteresis loop under friction). SI units everywhere (m, rad, N·m², 1/m); tubes
innermost first. See docs/python.md.

>>> import cannula
>>> tube = cannula.Tube(length=0.3, curvature=12.0, bending_stiffness=1.0,
...                     torsional_stiffness=1 / 1.3)
>>> robot = cannula.Robot([tube, tube])
>>> sol = robot.solve([0.1, 0.1], rotation=[0.0, 2.792526803190927])
>>> round(float(sol.tip_position[2]), 6)
0.096744
"""

from ._cannula import (
    Configuration,
    Deployment,
    Friction,
    FtlResult,
    Input,
    InputError,
    Loads,
    Robot,
    Solution,
    SolveError,
    Task,
    Tube,
    __version__,
    design,
    ftl,
    hysteresis,
    load,
    load_task,
    loads,
    optimize,
    plan,
    solve,
    sweep,
)

__all__ = [
    "Configuration",
    "Deployment",
    "Friction",
    "FtlResult",
    "Input",
    "InputError",
    "Loads",
    "Robot",
    "Solution",
    "SolveError",
    "Task",
    "Tube",
    "__version__",
    "design",
    "ftl",
    "hysteresis",
    "load",
    "load_task",
    "loads",
    "optimize",
    "plan",
    "solve",
    "sweep",
]
