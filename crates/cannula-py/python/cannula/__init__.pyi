"""Type stubs of the cannula package (the API of docs/python.md, "Python")."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = Union[Sequence[float], npt.NDArray[Any]]
FloatArray = npt.NDArray[np.float64]

class InputError(ValueError):
    """Bad input; the message names the key (and the file) and the problem."""

    key: str
    file: Optional[str]

class SolveError(RuntimeError):
    """The solver did not converge; the message gives the residual."""

    residual: float
    iterations: int
    bifurcation_parameter: Optional[float]
    step: int  # deployments only
    t: float  # deployments only
    row: int  # solve_many only

class Tube:
    """A precurved tube (SI units), stiffness given directly or from the material."""

    def __init__(
        self,
        length: float,
        curvature: Optional[float] = None,
        bending_stiffness: Optional[float] = None,
        torsional_stiffness: Optional[float] = None,
        curved_length: Optional[float] = None,
        torsion: float = 0.0,
        name: Optional[str] = None,
        youngs_modulus: Optional[float] = None,
        poisson_ratio: Optional[float] = None,
        shear_modulus: Optional[float] = None,
        outer_diameter: Optional[float] = None,
        inner_diameter: Optional[float] = None,
        density: Optional[float] = None,
        segments: Optional[Sequence[Mapping[str, Any]]] = None,
        profile: Optional[Mapping[str, ArrayLike]] = None,
        keyed: bool = False,
        key_angle: float = 0.0,
    ) -> None: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def length(self) -> float: ...
    @property
    def curved_length(self) -> Optional[float]: ...
    @property
    def curvature(self) -> Optional[float]: ...
    @property
    def torsion(self) -> Optional[float]: ...
    @property
    def density(self) -> Optional[float]: ...
    @property
    def segments(self) -> Optional[List[dict]]: ...
    @property
    def profile(self) -> Optional[dict]: ...
    @property
    def keyed(self) -> bool: ...
    @property
    def key_angle(self) -> float: ...
    @property
    def bending_stiffness(self) -> float: ...
    @property
    def torsional_stiffness(self) -> float: ...
    @property
    def outer_diameter(self) -> Optional[float]: ...
    @property
    def inner_diameter(self) -> Optional[float]: ...
    def __eq__(self, other: object) -> bool: ...

class Loads:
    """External loads in the base frame, with the keys of `[loads]`."""

    def __init__(
        self,
        tip_force: Optional[ArrayLike] = None,
        tip_moment: Optional[ArrayLike] = None,
        distributed_force: Optional[ArrayLike] = None,
        gravity: Optional[ArrayLike] = None,
        point_forces: Optional[Sequence[Tuple[float, ArrayLike]]] = None,
    ) -> None: ...
    @property
    def tip_force(self) -> FloatArray: ...  # (3,)
    @property
    def tip_moment(self) -> FloatArray: ...  # (3,)
    @property
    def distributed_force(self) -> FloatArray: ...  # (3,)
    @property
    def gravity(self) -> FloatArray: ...  # (3,)
    @property
    def point_forces(self) -> List[Tuple[float, Tuple[float, float, float]]]: ...
    def is_zero(self) -> bool: ...
    def __eq__(self, other: object) -> bool: ...

class Friction:
    """Coulomb friction between adjacent tubes, with the keys of `[friction]`."""

    def __init__(
        self,
        torque_per_length: float = 0.0,
        moment_jump_coefficient: float = 0.0,
        initial: str = "frictionless",  # or "assembled"
    ) -> None: ...
    @property
    def torque_per_length(self) -> float: ...  # τ, N·m/m
    @property
    def moment_jump_coefficient(self) -> float: ...  # μ_c
    @property
    def initial(self) -> str: ...
    def is_zero(self) -> bool: ...
    def __eq__(self, other: object) -> bool: ...

class Configuration:
    """Joint values: extension and exactly one of rotation and actuator_rotation."""

    def __init__(
        self,
        extension: ArrayLike,
        rotation: Optional[ArrayLike] = None,
        actuator_rotation: Optional[ArrayLike] = None,
        *,
        degrees: bool = False,
    ) -> None: ...
    @property
    def extension(self) -> FloatArray: ...
    @property
    def rotation(self) -> Optional[FloatArray]: ...
    @property
    def actuator_rotation(self) -> Optional[FloatArray]: ...
    @property
    def length(self) -> float: ...
    def __eq__(self, other: object) -> bool: ...

class Solution:
    """The equilibrium of one configuration, with its dense solution."""

    @property
    def tip_position(self) -> FloatArray: ...  # (3,)
    @property
    def tip_rotation(self) -> FloatArray: ...  # (3, 3)
    @property
    def base_twist(self) -> FloatArray: ...  # (N,), NaN for a tube absent at s = 0
    @property
    def tip_angles(self) -> FloatArray: ...  # (N,)
    @property
    def length(self) -> float: ...
    @property
    def configuration(self) -> Configuration: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def stats(self) -> dict: ...
    @property
    def stability(self) -> Optional[dict]: ...  # stable, conjugate_points, measure
    @property
    def base_force(self) -> FloatArray: ...  # (3,), zero without loads
    @property
    def base_moment(self) -> FloatArray: ...  # (3,), zero without loads
    @property
    def loads(self) -> Optional[Loads]: ...
    @property
    def friction(self) -> Optional[Friction]: ...
    @property
    def friction_band(self) -> Optional[dict]: ...  # low, high: {tip_angles (N,), tip_position (3,)}
    def compliance(self) -> FloatArray: ...  # (6, 6)
    def actuation_jacobian(self) -> FloatArray: ...  # (6, 2N)
    def backbone(self, points: int = 100) -> Tuple[FloatArray, FloatArray]: ...
    @overload
    def positions(self, s: float) -> FloatArray: ...  # (3,)
    @overload
    def positions(self, s: ArrayLike) -> FloatArray: ...  # (n, 3)
    @overload
    def frames(self, s: float) -> FloatArray: ...  # (3, 3)
    @overload
    def frames(self, s: ArrayLike) -> FloatArray: ...  # (n, 3, 3)

class Deployment:
    """A piecewise-linear path in joint space through waypoints at t in [0, 1]."""

    def __init__(
        self,
        waypoints: Sequence[Mapping[str, Any]],
        steps: int = 200,
        samples: int = 1000,
    ) -> None: ...
    @property
    def steps(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def waypoints(self) -> List[dict]: ...
    def configuration_at(self, t: float) -> Configuration: ...
    def __eq__(self, other: object) -> bool: ...

class FtlResult:
    """The follow-the-leader analysis of a deployment (the keys of `cannula ftl --json`)."""

    ftl_error: float
    worst: Optional[Tuple[float, float, float]]  # (t1, t2, s)
    worst_steps: Optional[Tuple[int, int]]
    exact_possible: bool
    exact_reason: str
    exact_case: Optional[str]
    eq10_residual: Optional[float]
    bifurcation_parameter: Optional[float]
    bifurcation_margin: Optional[float]
    snaps: List[Tuple[int, float, float, bool]]
    steps: int
    samples: int
    unloaded_ftl_error: Optional[float]
    frictionless_ftl_error: Optional[float]
    refined_steps: List[int]
    @property
    def friction_effect(self) -> Optional[dict]: ...  # t, d, frictionless_d
    @property
    def profile(self) -> FloatArray: ...  # (steps,)
    @property
    def times(self) -> FloatArray: ...  # (steps,)
    @property
    def stability(self) -> Optional[dict]: ...  # least_measure, least_measure_step, unstable_steps
    def shapes(self) -> List[Tuple[FloatArray, FloatArray]]: ...  # steps × ((samples,), (samples, 3))

class Robot:
    """A set of nested tubes, innermost first."""

    def __init__(self, tubes: Sequence[Tube]) -> None: ...
    @property
    def tubes(self) -> List[Tube]: ...
    def __len__(self) -> int: ...
    def __eq__(self, other: object) -> bool: ...
    def bifurcation_parameter(self, length: float) -> Optional[float]: ...
    @overload
    def solve(
        self,
        extension: Configuration,
        *,
        loads: Optional[Loads] = None,
        friction: Optional[Friction] = None,
        **options: Any,
    ) -> Solution: ...
    @overload
    def solve(
        self,
        extension: ArrayLike,
        rotation: Optional[ArrayLike] = None,
        actuator_rotation: Optional[ArrayLike] = None,
        *,
        degrees: bool = False,
        loads: Optional[Loads] = None,
        friction: Optional[Friction] = None,
        **options: Any,
    ) -> Solution: ...
    def solve_many(
        self,
        extension: ArrayLike,
        rotation: Optional[ArrayLike] = None,
        actuator_rotation: Optional[ArrayLike] = None,
        *,
        threads: Optional[int] = None,
        warm_start: Optional[bool] = None,  # None: True, False under friction
        degrees: bool = False,
        loads: Optional[Loads] = None,
        friction: Optional[Friction] = None,
        **options: Any,
    ) -> FloatArray: ...  # (M, 3)
    def ftl(
        self,
        deployment: Deployment,
        *,
        loads: Optional[Loads] = None,
        friction: Optional[Friction] = None,
        **options: Any,
    ) -> FtlResult: ...
    def hysteresis(
        self,
        configuration: Configuration,
        tube: int,
        amplitude: float,
        cycles: int = 1,
        step: Optional[float] = None,  # None: 0.01 rad
        *,
        friction: Optional[Friction] = None,
        degrees: bool = False,
        **options: Any,
    ) -> Dict[str, Any]: ...  # the keys of `cannula hysteresis --json`
    def branches(
        self,
        configuration: Configuration,
        tube: int,
        points: int = 360,
        *,
        loads: Optional[Loads] = None,
        **options: Any,
    ) -> Dict[str, Any]: ...  # the keys of `cannula branches --json`
    def snap_free(
        self, configuration: Configuration, *, loads: Optional[Loads] = None, **options: Any
    ) -> Dict[str, Any]: ...  # the keys of `cannula stability --json`

class Input:
    """The contents of an input file."""

    @property
    def robot(self) -> Robot: ...
    @property
    def configuration(self) -> Optional[Configuration]: ...
    @property
    def deployment(self) -> Optional[Deployment]: ...
    @property
    def loads(self) -> Optional[Loads]: ...
    @property
    def friction(self) -> Optional[Friction]: ...
    @property
    def label(self) -> str: ...
    def to_toml(self) -> str: ...

class Task:
    """A design task: a catalog of named tubes, a target, obstacles, a lumen, options."""

    @property
    def label(self) -> str: ...
    @property
    def catalog(self) -> List[Tube]: ...
    @property
    def target(self) -> dict: ...  # point, tolerance, direction, direction_tolerance
    @property
    def options(self) -> dict: ...  # clearance, max_tubes, stability_margin, steps, samples
    @property
    def friction(self) -> Optional[Friction]: ...  # [friction], None when absent or zero

def load(path: Union[str, "os.PathLike[str]"]) -> Input: ...
def loads(text: str, format: Optional[str] = None, label: str = "<string>") -> Input: ...
def solve(loaded: Input, **options: Any) -> Solution: ...
def ftl(loaded: Input, **options: Any) -> FtlResult: ...
def plan(
    loaded: Input, steps: Optional[int] = None, samples: Optional[int] = None, **options: Any
) -> Dict[str, Any]: ...  # the keys of `cannula plan --json`, deployment, analysis
def optimize(
    loaded: Input,
    knots: Optional[int] = None,
    budget: Optional[int] = None,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    samples: Optional[int] = None,
    **options: Any,
) -> Dict[str, Any]: ...  # the keys of `cannula optimize --json` but seconds, analysis
def load_task(path: Union[str, "os.PathLike[str]"]) -> Task: ...
def design(
    task: Task, top: int = 5, **options: Any
) -> Dict[str, Any]: ...  # `cannula design --json` (friction_band under [friction]), analysis
def sweep(
    loaded: Input, param: str, start: float, stop: float, count: int, **options: Any
) -> Dict[str, Any]: ...  # the keys of `cannula sweep --json` but out
def hysteresis(
    loaded: Input,
    tube: int,
    amplitude: float,
    cycles: int = 1,
    step: Optional[float] = None,  # None: 0.01 rad
    *,
    degrees: bool = False,
    **options: Any,
) -> Dict[str, Any]: ...  # the keys of `cannula hysteresis --json`
