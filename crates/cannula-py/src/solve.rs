//! Solving configurations: `robot.solve(...)` → `Solution`, `robot.solve_many(...)` (many
//! configurations in parallel, without the GIL) and `cannula.solve(loaded)`.
//!
//! `robot.solve` goes through the library's model seam (`cannula::Model`: the torsion model,
//! with `loads=` the loaded model, with `friction=` the friction model) with the same options
//! as the CLI, so its numbers are those of `cannula solve --json`, bit for bit; under friction
//! `Solution.friction_band` is its `friction_band`.

use std::sync::{Arc, OnceLock};

use cannula::mechanics::friction::{FrictionBand, FrictionSolution};
use cannula::mechanics::torsion::integration_steps;
use cannula::model::limits::MAX_INTEGRATION_STEPS;
use cannula::{
    Configuration, Equilibrium, Mechanics, Model, ModelShape, ModelSolver, Robot, Rotation,
    SolverOptions,
};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use crate::args::{array, array1, array1_or_nan, matrix, vector};
use crate::errors::{guard, Failure};
use crate::friction::{friction_of, model_of, model_of_parameters, parameters_of, PyFriction};
use crate::io::PyInput;
use crate::loads::{loads_of, PyLoads};
use crate::model::{configuration, PyConfiguration, PyRobot};

/// Rows of `solve_many` solved one after the other by one task, each warm-started from the
/// previous row. Fixed, so the result does not depend on the number of threads.
pub const CHUNK: usize = 256;

/// The equilibrium of one configuration (eq. 7–9 and eq. 1), with its dense solution:
/// positions at any arc length are evaluated on the integrator's own interpolant, not
/// interpolated between samples. Every array returned is new and owns its memory.
///
/// Pickles as its robot, configuration, loads or friction and solver options; unpickling
/// solves again, which gives the same numbers (the solver is deterministic).
#[pyclass(module = "cannula", name = "Solution", frozen)]
pub struct PySolution {
    sol: ModelShape,
    model: Model,
    robot: Arc<Robot>,
    config: Configuration,
    options: SolverOptions,
    /// Under friction, the band of reachable shapes, once asked for.
    band: OnceLock<FrictionBand>,
}

/// Arc lengths (n,) and positions (n, 3) of a sampled backbone.
type Sampled<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArrayDyn<f64>>);

/// The solver options as keyword arguments.
pub fn options_dict<'py>(py: Python<'py>, o: &SolverOptions) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tolerance", o.tolerance)?;
    d.set_item("max_iterations", o.max_iterations)?;
    d.set_item("max_step", o.max_step)?;
    d.set_item("max_step_angle", o.max_step_angle)?;
    d.set_item("continuation", o.continuation)?;
    d.set_item("prefer_stable", o.prefer_stable)?;
    Ok(d)
}

/// Most Runge–Kutta steps one integration may take: the library's own bound
/// (docs/limits.md). A physical robot needs hundreds (κ·L / 0.3 rad per step); a configuration
/// that needs more is refused before the solver starts (checked here, with the GIL, so that
/// nothing is released that the library would refuse anyway).
pub const MAX_STEPS: usize = MAX_INTEGRATION_STEPS;

/// Refuses `config` (valid for `robot`) if one integration needs more than [`MAX_STEPS`];
/// otherwise returns the number of steps it needs.
pub fn check_cost(
    robot: &Robot,
    config: &Configuration,
    options: &SolverOptions,
) -> Result<usize, Failure> {
    let steps = integration_steps(robot, config, options);
    if steps > MAX_STEPS {
        let needs = if steps == usize::MAX {
            // The library refuses it itself (SolveError::TooMuchWork).
            "more Runge–Kutta steps per integration than the library's bound (docs/limits.md)"
                .to_owned()
        } else {
            format!("{steps} Runge–Kutta steps per integration, more than {MAX_STEPS}")
        };
        return Err(Failure::input(
            "",
            format!(
                "this configuration needs {needs}: its curvatures, torsions or stiffness ratios \
                 are too large for its length (or `max_step` too small) to be solved in practice"
            ),
        ));
    }
    Ok(steps)
}

/// Solves `config` (checked against `robot` first) under `model` without the GIL.
fn solve_one(
    py: Python<'_>,
    robot: &Arc<Robot>,
    config: Configuration,
    model: Model,
    options: SolverOptions,
) -> PyResult<PySolution> {
    config.validate(robot, "").map_err(|e| Failure::from(&e))?;
    model.validate(robot).map_err(|e| Failure::from(&e))?;
    check_cost(robot, &config, &options)?;
    let sol = py.detach(|| {
        guard(|| {
            model
                .solve(robot, &config, &options)
                .map_err(|e| Failure::from(&e))
        })
    })?;
    Ok(PySolution {
        sol,
        model,
        robot: Arc::clone(robot),
        config,
        options,
        band: OnceLock::new(),
    })
}

/// One side of a friction band as `friction_band`'s JSON has it: `tip_angles` (N,), NaN for
/// a retracted tube, and `tip_position` (3,).
fn band_side<'py>(py: Python<'py>, side: &FrictionSolution) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tip_angles", array1_or_nan(py, &side.tip_angles()))?;
    let p = side.tip_position();
    d.set_item("tip_position", array1(py, &[p.x, p.y, p.z]))?;
    Ok(d)
}

/// A (6, n) matrix as a numpy array, rows first.
fn matrix6<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArrayDyn<f64>> {
    let rows: Vec<f64> = (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect();
    array(py, &rows, &[m.nrows(), m.ncols()])
}

/// Arc lengths for `positions`/`frames`: a number or a 1-D array, each finite and in [0, L].
fn arc_lengths(s: &Bound<'_, PyAny>, length: f64) -> Result<(Vec<f64>, bool), Failure> {
    let (values, scalar) = match s.extract::<f64>() {
        Ok(x) => (vec![x], true),
        Err(_) => (vector(s, "s")?, false),
    };
    for (i, &x) in values.iter().enumerate() {
        if !(0.0..=length).contains(&x) {
            let key = if scalar {
                "s".to_owned()
            } else {
                format!("s[{}]", i + 1)
            };
            return Err(Failure::input(
                key,
                format!("must be an arc length in [0, {length}] (the robot's length), got {x}"),
            ));
        }
    }
    Ok((values, scalar))
}

#[pymethods]
impl PySolution {
    /// Tip position p(L) (m), shape (3,).
    #[getter]
    fn tip_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let p = self.sol.tip_position();
        array1(py, &[p.x, p.y, p.z])
    }

    /// Tip frame R(L), shape (3, 3): rows as in the CLI's JSON; the third column is the tip
    /// direction.
    #[getter]
    fn tip_rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let r = self.sol.tip_rotation();
        let rows: Vec<f64> = (0..3)
            .flat_map(|i| (0..3).map(move |j| r[(i, j)]))
            .collect();
        array(py, &rows, &[3, 3])
    }

    /// Base twist u_iz(0) per tube (rad/m), shape (N,); NaN for a tube absent at s = 0
    /// (extension ≤ 0).
    #[getter]
    fn base_twist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .sol
            .base_twist()
            .into_iter()
            .map(|u| u.unwrap_or(f64::NAN))
            .collect();
        array1(py, &v)
    }

    /// ψ_i at each tube's own tip (rad), shape (N,); NaN for a tube that is not present.
    #[getter]
    fn tip_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .sol
            .tip_angles()
            .into_iter()
            .map(|u| u.unwrap_or(f64::NAN))
            .collect();
        array1(py, &v)
    }

    /// The robot's length L = max e_i (m).
    #[getter]
    fn length(&self) -> f64 {
        self.sol.length()
    }

    /// The configuration that was solved.
    #[getter]
    fn configuration(&self) -> PyConfiguration {
        PyConfiguration {
            inner: self.config.clone(),
        }
    }

    /// The robot that was solved.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: Arc::clone(&self.robot),
        }
    }

    /// Solver statistics: ``iterations``, ``integrations``, ``rk_steps``, ``residual`` (rad),
    /// ``continuation_stages``, ``jacobian_determinant`` (or None).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let st = self.sol.stats();
        let d = PyDict::new(py);
        d.set_item("iterations", st.iterations)?;
        d.set_item("integrations", st.integrations)?;
        d.set_item("rk_steps", st.steps)?;
        d.set_item("residual", st.residual)?;
        d.set_item("continuation_stages", st.continuation_stages)?;
        d.set_item("jacobian_determinant", st.jacobian_determinant)?;
        d.set_item("load_steps", st.load_steps)?;
        Ok(d)
    }

    /// The Jacobi test of the equilibrium (docs/stability.md), as ``stability`` in
    /// ``cannula solve --json``: a dict with ``stable`` (bool), ``conjugate_points`` (m, sorted)
    /// and ``measure``; None for a model without a test.
    #[getter]
    fn stability<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(st) = self.sol.stability() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("stable", st.stable)?;
        d.set_item("conjugate_points", array1(py, &st.conjugate_points))?;
        d.set_item("measure", st.measure)?;
        Ok(Some(d))
    }

    /// The internal force n(0) at the base (N, base frame), shape (3,): what the robot
    /// transmits to its base; zero without loads.
    #[getter]
    fn base_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.sol.base_force().as_slice())
    }

    /// The internal moment m(0) at the base (N·m, base frame), shape (3,); zero without loads.
    #[getter]
    fn base_moment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.sol.base_moment().as_slice())
    }

    /// The loads the configuration was solved under (a Loads), or None for the torsion model.
    #[getter]
    fn loads(&self) -> Option<PyLoads> {
        loads_of(&self.model)
    }

    /// The friction the configuration was solved under (a Friction), or None without it.
    #[getter]
    fn friction(&self) -> Option<PyFriction> {
        friction_of(&self.model)
    }

    /// Under friction, the band of reachable shapes (docs/friction.md; ``friction_band`` of
    /// ``cannula solve --json``): a dict with ``low`` and ``high``, each a dict with
    /// ``tip_angles`` (N,) (ψ_i at each tube's end, NaN for a retracted tube) and
    /// ``tip_position`` (3,): the two equilibria with friction saturated one way along every
    /// common length; every equilibrium any history reaches lies between them, ``low`` has
    /// the smaller ψ_N − ψ_1 at the tip. None without friction. Solved on first access (two
    /// solves of the friction model, without the GIL; SolveError if one does not converge)
    /// and kept.
    #[getter]
    fn friction_band<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(band) = self.band(py)? else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("low", band_side(py, &band.low)?)?;
        d.set_item("high", band_side(py, &band.high)?)?;
        Ok(Some(d))
    }

    /// The tip compliance, shape (6, 6): rows and columns [x, y, z, θx, θy, θz], mapping a
    /// small change of [tip_force; tip_moment] to the change of [tip position; tip rotation
    /// vector] (``tip_compliance`` of ``cannula solve --json --compliance``). Releases the GIL.
    fn compliance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let s = self.sensitivity(py)?;
        let c = nalgebra::DMatrix::from_iterator(6, 6, s.tip_compliance.iter().copied());
        Ok(matrix6(py, &c))
    }

    /// The actuation Jacobian, shape (6, 2N): columns [extension_1..N, rotation_1..N] (the
    /// rotation input the configuration uses), rows as ``compliance`` (``actuation_jacobian``
    /// of ``cannula solve --json --jacobian``). Releases the GIL.
    fn actuation_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let s = self.sensitivity(py)?;
        Ok(matrix6(py, &s.actuation_jacobian))
    }

    /// ``points`` evenly spaced samples from 0 to L, ends included: ``(s, positions)`` with
    /// shapes (points,) and (points, 3); the same numbers as ``backbone`` in
    /// ``cannula solve --json --points N``. InputError if ``points`` < 2, MemoryError if the
    /// arrays cannot be allocated.
    #[pyo3(signature = (points=100))]
    fn backbone<'py>(&self, py: Python<'py>, points: i64) -> PyResult<Sampled<'py>> {
        if points < 2 {
            return Err(
                Failure::input("points", format!("must be at least 2, got {points}")).into(),
            );
        }
        // s, x, y, z per point, plus the library's Vector3 samples.
        crate::args::ensure_memory("points", points as usize, 7 * 8)?;
        let b = self.sol.sample(points as usize);
        let flat: Vec<f64> = b.position.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        Ok((array1(py, &b.s), array(py, &flat, &[b.s.len(), 3])))
    }

    /// Backbone positions p(s) (m) at arc lengths ``s`` (a number, shape (3,), or a 1-D array,
    /// shape (n, 3)), each in [0, L], evaluated on the dense solution.
    fn positions<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (s, scalar) = arc_lengths(s, self.sol.length())?;
        let flat: Vec<f64> = s
            .iter()
            .flat_map(|&x| {
                let p = self.sol.position(x);
                [p.x, p.y, p.z]
            })
            .collect();
        let shape: &[usize] = if scalar { &[3] } else { &[s.len(), 3] };
        Ok(array(py, &flat, shape))
    }

    /// Backbone frames R(s) (the material frame of the innermost tube present at s) at arc
    /// lengths ``s``: shape (3, 3) for a number, (n, 3, 3) for a 1-D array.
    fn frames<'py>(
        &self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (s, scalar) = arc_lengths(s, self.sol.length())?;
        let flat: Vec<f64> = s
            .iter()
            .flat_map(|&x| {
                let r = self.sol.frame(x);
                (0..3).flat_map(move |i| (0..3).map(move |j| r[(i, j)]))
            })
            .collect();
        let shape: &[usize] = if scalar { &[3, 3] } else { &[s.len(), 3, 3] };
        Ok(array(py, &flat, shape))
    }

    fn __repr__(&self) -> String {
        let p = self.sol.tip_position();
        format!(
            "Solution(length={}, tip_position=[{}, {}, {}])",
            self.sol.length(),
            p.x,
            p.y,
            p.z
        )
    }

    /// Pickles as (robot, configuration, options, loads or friction); unpickling solves
    /// again.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let restore = py
            .import("cannula._cannula")?
            .getattr("_solution_from_state")?;
        let args = (
            me.robot(),
            me.configuration(),
            options_dict(py, &me.options)?,
            parameters_of(py, &me.model)?,
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }
}

impl PySolution {
    /// Under friction, the band at this solution's configuration, solved once (without the
    /// GIL) as `cannula solve` solves it: a new solver of the model solves the configuration,
    /// then the band; `None` without friction.
    fn band(&self, py: Python<'_>) -> PyResult<Option<&FrictionBand>> {
        if self.model.friction().is_none() {
            return Ok(None);
        }
        if let Some(b) = self.band.get() {
            return Ok(Some(b));
        }
        let run = || {
            let fail = |e: &cannula::SolveError| Failure::from(e);
            let mut solver = self.model.solver(&self.options).map_err(|e| fail(&e))?;
            let ModelSolver::Friction(s) = &mut solver else {
                return Err(Failure::Internal(
                    "the friction model's solver is not the friction solver".into(),
                ));
            };
            s.solve(&self.robot, &self.config).map_err(|e| fail(&e))?;
            s.band(&self.robot, &self.config).map_err(|e| fail(&e))
        };
        let band = py.detach(|| guard(run))?;
        Ok(Some(self.band.get_or_init(|| band)))
    }

    /// The compliance and actuation Jacobian of this solution, without the GIL.
    fn sensitivity(
        &self,
        py: Python<'_>,
    ) -> PyResult<cannula::mechanics::loaded::sensitivity::Sensitivity> {
        let run = || {
            let mut solver = self
                .model
                .solver(&self.options)
                .map_err(|e| Failure::from(&e))?;
            solver
                .sensitivity(&self.robot, &self.config, &self.sol)
                .map_err(|e| Failure::from(&e))
        };
        Ok(py.detach(|| guard(run))?)
    }
}

/// Unpickles a Solution: solves `configuration` of `robot` with `options` (under `model`,
/// its Loads or Friction) again.
#[pyfunction]
#[pyo3(signature = (robot, configuration, options, model=None))]
fn _solution_from_state(
    py: Python<'_>,
    robot: &PyRobot,
    configuration: &PyConfiguration,
    options: &Bound<'_, PyDict>,
    model: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySolution> {
    let o = crate::args::options(Some(options))?;
    let model = model_of_parameters(model, "model")?;
    solve_one(py, &robot.inner, configuration.inner.clone(), model, o)
}

/// Solves `configs` (already checked) in chunks of [`CHUNK`] rows in parallel; within a
/// chunk each row is warm-started from the previous one when `warm`. Returns the tip
/// positions row by row, or the first row (in order) that failed.
pub fn tips(
    robot: &Robot,
    configs: &[Configuration],
    model: &Model,
    options: &SolverOptions,
    warm: bool,
) -> Result<Vec<f64>, Failure> {
    let chunks: Vec<Result<Vec<f64>, Failure>> = configs
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut solver = model.solver(options).map_err(|e| Failure::from(&e))?;
            let mut out = Vec::with_capacity(3 * chunk.len());
            let mut prev: Option<ModelShape> = None;
            for (i, config) in chunk.iter().enumerate() {
                let row = c * CHUNK + i;
                let result = match (&prev, warm) {
                    (Some(p), true) => solver.solve_warm(robot, config, p, &chunk[i - 1]),
                    _ => solver.solve(robot, config),
                };
                let sol = result.map_err(|e| {
                    Failure::from(&e)
                        .within(&format!("row {row} (from 0): "), Some(("row", row as f64)))
                })?;
                let p = sol.tip_position();
                out.extend([p.x, p.y, p.z]);
                prev = Some(sol);
            }
            Ok(out)
        })
        .collect();
    let mut all = Vec::with_capacity(3 * configs.len());
    for chunk in chunks {
        all.extend(chunk?);
    }
    Ok(all)
}

/// `solve_many`'s arrays, read with the GIL: extensions and rotations row by row, the
/// rotation input's key, the number of rows.
struct Batch {
    ext: Vec<f64>,
    rot: Vec<f64>,
    key: &'static str,
    rows: usize,
}

/// Reads `solve_many`'s arrays, checking their shapes against `robot`.
fn arrays(
    robot: &Robot,
    extension: &Bound<'_, PyAny>,
    rotation: Option<&Bound<'_, PyAny>>,
    actuator_rotation: Option<&Bound<'_, PyAny>>,
) -> Result<Batch, Failure> {
    let n = robot.len();
    let (ext, m) = matrix(extension, "extension", n)?;
    let (key, rot) = match (rotation, actuator_rotation) {
        (Some(r), None) => ("rotation", r),
        (None, Some(a)) => ("actuator_rotation", a),
        (Some(_), Some(_)) => {
            return Err(Failure::input(
                "",
                "give exactly one of `rotation` and `actuator_rotation`, not both",
            ))
        }
        (None, None) => {
            return Err(Failure::input(
                "",
                "give exactly one of `rotation` and `actuator_rotation`; neither is given",
            ))
        }
    };
    let (rot, m2) = matrix(rot, key, n)?;
    if m2 != m {
        return Err(Failure::input(
            key,
            format!("has {m2} rows but `extension` has {m}"),
        ));
    }
    Ok(Batch {
        ext,
        rot,
        key,
        rows: m,
    })
}

/// The configurations of a batch, each checked against `robot`.
fn configurations(
    robot: &Robot,
    b: &Batch,
    options: &SolverOptions,
) -> Result<Vec<Configuration>, Failure> {
    let (n, ext, rot, key, m) = (robot.len(), &b.ext, &b.rot, b.key, b.rows);
    // Built and checked in parallel; the first bad row (in order) is reported.
    let rows: Vec<Result<Configuration, Failure>> = (0..m)
        .into_par_iter()
        .map(|i| {
            let e = ext[i * n..(i + 1) * n].to_vec();
            let r = rot[i * n..(i + 1) * n].to_vec();
            let c = Configuration {
                extension: e,
                rotation: if key == "rotation" {
                    Rotation::Base(r)
                } else {
                    Rotation::Actuator(r)
                },
            };
            c.validate(robot, "")
                .map_err(|e| Failure::from(&e))
                .and_then(|()| check_cost(robot, &c, options).map(|_| ()))
                .map_err(|e| e.within(&format!("row {i} (from 0): "), None))?;
            Ok(c)
        })
        .collect();
    rows.into_iter().collect()
}

#[pymethods]
impl PyRobot {
    /// Solves one configuration: ``extension`` e_i (m) and exactly one of ``rotation``
    /// ψ_i(0) and ``actuator_rotation`` α_i (rad), one value per tube (lists or arrays), or a
    /// Configuration as the first argument. Keyword options: ``tolerance`` (rad, default
    /// 1e-11), ``max_iterations`` (30), ``max_step`` (m, 0.02), ``max_step_angle`` (rad, 0.3),
    /// ``continuation`` (True), ``prefer_stable`` (True); see docs/solver.md. ``loads`` (a
    /// Loads, or None) solves under external loads with the loaded model (docs/loads.md), as
    /// ``cannula solve`` does for a file with ``[loads]``. ``friction`` (a Friction, or None)
    /// solves with friction between the tubes (docs/friction.md), as for a file with
    /// ``[friction]``: the ``initial`` state at this configuration, with its
    /// ``friction_band``; not together with loads (InputError naming ``friction``, the
    /// library's message). ``degrees=True``: the rotation values are in degrees (converted
    /// once to radians by x·π/180, as ``numpy.radians``); not with a Configuration, which
    /// holds radians.
    ///
    /// Raises InputError (a bad shape, NaN, an extension beyond a tube's length, a bad
    /// option, loads the robot cannot carry; checked before the solver runs) or SolveError
    /// (no convergence, with ``residual``). Releases the GIL while it solves.
    #[pyo3(signature = (extension, rotation=None, actuator_rotation=None, *, degrees=false, loads=None, friction=None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        py: Python<'_>,
        extension: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        actuator_rotation: Option<&Bound<'_, PyAny>>,
        degrees: bool,
        loads: Option<&PyLoads>,
        friction: Option<&PyFriction>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PySolution> {
        let o = crate::args::options(options)?;
        let model = model_of(loads, friction)?;
        let config = match extension.cast::<PyConfiguration>() {
            Ok(_) if degrees => return Err(degrees_with_configuration().into()),
            Ok(c) if rotation.is_none() && actuator_rotation.is_none() => c.get().inner.clone(),
            _ => configuration(extension, rotation, actuator_rotation, degrees)?,
        };
        solve_one(py, &self.inner, config, model, o)
    }

    /// Solves M configurations given as arrays of shape (M, N) (``extension`` and one of
    /// ``rotation`` and ``actuator_rotation``) and returns the tip positions, shape (M, 3).
    ///
    /// Runs without the GIL on ``threads`` threads (default: rayon's pool, one per core), in
    /// chunks of 256 consecutive rows, each row warm-started from the previous one of its
    /// chunk (``warm_start=True``: order the rows along a path to profit). The chunks are fixed,
    /// so the result does not depend on ``threads``; with ``warm_start=False`` every row is
    /// ``robot.solve(row).tip_position`` exactly. Every row is checked before any is solved;
    /// the first row that does not converge raises SolveError with ``row``.
    /// ``degrees=True``: the rotation array is in degrees (converted once to radians by
    /// x·π/180, as ``numpy.radians``). ``loads`` and ``friction`` as for ``solve``.
    ///
    /// ``warm_start`` defaults to True, and to False under friction: there a warm start would
    /// be a quasi-static step from the previous row, carrying friction's history from row to
    /// row within each chunk, so every row is ``robot.solve(row, friction=…).tip_position``
    /// (the ``initial`` state at that row) and ``warm_start=True`` is refused (InputError
    /// naming ``warm_start``; a path with history is ``ftl`` or ``hysteresis``).
    #[pyo3(signature = (extension, rotation=None, actuator_rotation=None, *, threads=None, warm_start=None, degrees=false, loads=None, friction=None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn solve_many<'py>(
        &self,
        py: Python<'py>,
        extension: &Bound<'py, PyAny>,
        rotation: Option<&Bound<'py, PyAny>>,
        actuator_rotation: Option<&Bound<'py, PyAny>>,
        threads: Option<i64>,
        warm_start: Option<bool>,
        degrees: bool,
        loads: Option<&PyLoads>,
        friction: Option<&PyFriction>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let o = crate::args::options(options)?;
        let model = model_of(loads, friction)?;
        model.validate(&self.inner).map_err(|e| Failure::from(&e))?;
        let warm_start =
            match (warm_start, model.friction()) {
                (Some(true), Some(_)) => return Err(Failure::input(
                    "warm_start",
                    "a warm start under friction would be a quasi-static step from the previous \
                     row (friction's history carried from row to row): under friction every row \
                     is solved from the `initial` state, give warm_start=False (or None); for a \
                     path with history use Robot.ftl or Robot.hysteresis",
                )
                .into()),
                (w, f) => w.unwrap_or(f.is_none()),
            };
        let pool = match threads {
            None => None,
            Some(t) if t > crate::args::MAX_THREADS => {
                return Err(Failure::input(
                    "threads",
                    format!("must be at most {}, got {t}", crate::args::MAX_THREADS),
                )
                .into())
            }
            Some(t) if t >= 1 => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t as usize)
                    .build()
                    .map_err(|e| Failure::Internal(format!("cannot start {t} threads: {e}")))?,
            ),
            Some(t) => {
                return Err(
                    Failure::input("threads", format!("must be at least 1, got {t}")).into(),
                )
            }
        };
        let mut b = arrays(&self.inner, extension, rotation, actuator_rotation)?;
        b.rot = crate::model::radians(std::mem::take(&mut b.rot), degrees);
        let robot = &self.inner;
        let run = || {
            tips(
                robot,
                &configurations(robot, &b, &o)?,
                &model,
                &o,
                warm_start,
            )
        };
        let flat = py.detach(|| {
            guard(|| match &pool {
                Some(pool) => pool.install(run),
                None => run(),
            })
        })?;
        Ok(array(py, &flat, &[b.rows, 3]))
    }
}

/// The refusal of `degrees=True` with a Configuration (whose angles are radians already).
fn degrees_with_configuration() -> Failure {
    Failure::input(
        "degrees",
        "applies to rotation values given as numbers; a Configuration holds radians already \
         (make it with Configuration(..., degrees=True) instead)",
    )
}

/// Solves the ``[configuration]`` of a loaded input file, with the solver options as
/// keywords (see ``Robot.solve``). InputError if the file has no configuration.
#[pyfunction(name = "solve")]
#[pyo3(signature = (loaded, **options))]
fn solve_file(
    py: Python<'_>,
    loaded: &PyInput,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PySolution> {
    let o = crate::args::options(options)?;
    let config = loaded
        .file
        .configuration
        .clone()
        .ok_or_else(|| Failure::Input {
            message: format!(
                "{}: configuration: missing table `[configuration]` (with `extension` and \
             `rotation` or `actuator_rotation`), which `cannula solve` needs",
                loaded.label
            ),
            key: "configuration".into(),
            file: Some(loaded.label.clone()),
        })?;
    let model = loaded.file.model.clone();
    solve_one(py, &loaded.robot, config, model, o).map_err(|e| labelled(py, e, &loaded.label))
}

/// `e` with the file's label before its message, as the CLI prints it (for the package's
/// errors only: a KeyboardInterrupt raised by a signal handler passes unchanged).
pub fn labelled(py: Python<'_>, e: PyErr, label: &str) -> PyErr {
    let ours = e.is_instance_of::<crate::errors::InputError>(py)
        || e.is_instance_of::<crate::errors::SolveError>(py)
        || e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py);
    if !ours {
        return e;
    }
    let v = e.value(py);
    let message = v.str().map(|s| s.to_string()).unwrap_or_default();
    if message.starts_with(&format!("{label}: ")) {
        return e;
    }
    let args = PyTuple::new(py, [format!("{label}: {message}")]);
    if let Ok(args) = args {
        let _ = v.setattr("args", args);
    }
    let _ = v.setattr("file", label);
    e
}

/// Registers the Solution class and the functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySolution>()?;
    m.add_function(wrap_pyfunction!(_solution_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(solve_file, m)?)?;
    Ok(())
}
