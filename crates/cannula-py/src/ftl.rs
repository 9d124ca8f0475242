//! Follow-the-leader analysis: `cannula.Deployment`, `robot.ftl(deployment)` and
//! `cannula.ftl(loaded)` → `FtlResult` (E of eq. 14, where it happens, the exact-FTL verdict
//! of Sec. IV–V, λ of eq. 13, the profile d(t_k)). The numbers are those of
//! `cannula ftl --json`, bit for bit: the same library call with the same options.

use std::sync::{Arc, OnceLock};

use cannula::ftl::{analyze, run_deployment, ExactCase, FtlReport};
use cannula::{
    Configuration, Deployment, Model, ModelShape, Robot, Rotation, SolverOptions, Tube, Waypoint,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyMapping, PyTuple};

use crate::args::{array, array1, count, vector};
use crate::errors::Failure;
use crate::friction::{model_of, model_of_parameters, parameters_of, PyFriction};
use crate::io::PyInput;
use crate::loads::PyLoads;
use crate::model::{PyConfiguration, PyRobot};

/// Bytes a solution keeps per Runge–Kutta step of its dense output (an upper estimate: the
/// DOP853 stages and interpolation coefficients of the state).
const BYTES_PER_RK_STEP: usize = 1024;

/// Bytes every step of a deployment run keeps at least (its time, configuration and a
/// solution of one interval): a lower estimate.
const BYTES_PER_STEP: usize = 512;

/// A deployment (docs/python.md): joint values move linearly between ``waypoints`` at times
/// t from 0 to 1, each a mapping with ``t``, ``extension`` and one of ``rotation`` and
/// ``actuator_rotation`` (the same one in every waypoint); the shapes are taken at
/// t_k = k/``steps``, each sampled at ``samples`` arc lengths. Checked here (InputError naming
/// ``waypoints[i].key``, waypoints numbered from 1 as in the files) and against the robot
/// when it is analysed.
#[pyclass(module = "cannula", name = "Deployment", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyDeployment {
    pub inner: Deployment,
}

const WAYPOINT_KEYS: [&str; 4] = ["t", "extension", "rotation", "actuator_rotation"];

/// One waypoint from a mapping; `key` is `waypoints[i]`.
fn waypoint(item: &Bound<'_, PyAny>, key: &str) -> Result<Waypoint, Failure> {
    let map = item.cast::<PyMapping>().map_err(|_| {
        Failure::input(
            key,
            "must be a mapping with `t`, `extension` and `rotation` or `actuator_rotation`",
        )
    })?;
    let get = |k: &str| -> Result<Option<Bound<'_, PyAny>>, Failure> {
        match map.contains(k) {
            Ok(true) => map
                .get_item(k)
                .map(Some)
                .map_err(|_| Failure::input(format!("{key}.{k}"), "cannot be read")),
            _ => Ok(None),
        }
    };
    if let Ok(keys) = map.keys() {
        for k in keys.iter() {
            let name: String = k.str().map(|s| s.to_string()).unwrap_or_default();
            if !WAYPOINT_KEYS.contains(&name.as_str()) {
                return Err(Failure::input(key, format!("unknown key `{name}`")));
            }
        }
    }
    let t = get("t")?.ok_or_else(|| Failure::input(key, "missing key `t`"))?;
    let t: f64 = t
        .extract()
        .map_err(|_| Failure::input(format!("{key}.t"), "must be a number"))?;
    let ext = get("extension")?.ok_or_else(|| Failure::input(key, "missing key `extension`"))?;
    let extension = vector(&ext, &format!("{key}.extension"))?;
    let rotation = match (get("rotation")?, get("actuator_rotation")?) {
        (Some(r), None) => Rotation::Base(vector(&r, &format!("{key}.rotation"))?),
        (None, Some(a)) => Rotation::Actuator(vector(&a, &format!("{key}.actuator_rotation"))?),
        (Some(_), Some(_)) => {
            return Err(Failure::input(
                key,
                "give exactly one of `rotation` and `actuator_rotation`, not both",
            ))
        }
        (None, None) => {
            return Err(Failure::input(
                key,
                "give exactly one of `rotation` and `actuator_rotation`; neither is given",
            ))
        }
    };
    Ok(Waypoint {
        t,
        configuration: Configuration {
            extension,
            rotation,
        },
    })
}

/// Checks what can be checked without a robot: the library's own checks against a robot of
/// as many tubes as the first waypoint has extensions, each long enough for any extension.
fn check_structure(d: &Deployment) -> Result<(), Failure> {
    let n = d
        .waypoints
        .first()
        .map_or(1, |w| w.configuration.extension.len());
    if n == 0 {
        return Err(Failure::input(
            "waypoints[1].extension",
            "must have one value per tube, got none",
        ));
    }
    for (i, w) in d.waypoints.iter().enumerate().skip(1) {
        let got = w.configuration.extension.len();
        if got != n {
            return Err(Failure::input(
                format!("waypoints[{}].extension", i + 1),
                format!("has {got} values but waypoints[1] has {n}"),
            ));
        }
    }
    let tubes = vec![Tube::new(f64::MAX, 0.0, 1.0, 1.0); n];
    let any = Robot::new(tubes).map_err(|e| Failure::from(&e))?;
    d.validate(&any, "").map_err(|e| Failure::from(&e))
}

#[pymethods]
impl PyDeployment {
    #[new]
    #[pyo3(signature = (waypoints, steps=200, samples=1000))]
    fn new(waypoints: &Bound<'_, PyAny>, steps: i64, samples: i64) -> PyResult<Self> {
        let steps = count("steps", steps, 1)?;
        let samples = count("samples", samples, 2)?;
        let mut list = Vec::new();
        for (i, item) in waypoints.try_iter()?.enumerate() {
            list.push(waypoint(&item?, &format!("waypoints[{}]", i + 1))?);
        }
        let d = Deployment {
            steps,
            samples,
            waypoints: list,
        };
        check_structure(&d)?;
        Ok(PyDeployment { inner: d })
    }

    /// Number of shapes taken, at t_k = k/steps, k = 1..steps.
    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps
    }
    /// Samples per shape, ends included.
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples
    }
    /// The waypoints, a new list of dicts with ``t``, ``extension`` and ``rotation`` or
    /// ``actuator_rotation`` (lists of floats).
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for w in &self.inner.waypoints {
            let d = PyDict::new(py);
            d.set_item("t", w.t)?;
            d.set_item("extension", w.configuration.extension.clone())?;
            d.set_item(
                w.configuration.rotation.key(),
                w.configuration.rotation.values().to_vec(),
            )?;
            list.append(d)?;
        }
        Ok(list)
    }
    /// The joint values at time ``t`` (linear between waypoints, t clamped to [0, 1]).
    fn configuration_at(&self, t: f64) -> PyResult<PyConfiguration> {
        if !t.is_finite() {
            return Err(Failure::input("t", format!("must be a finite number, got {t}")).into());
        }
        Ok(PyConfiguration {
            inner: self.inner.configuration_at(t),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Deployment(waypoints=<{} waypoints>, steps={}, samples={})",
            self.inner.waypoints.len(),
            self.inner.steps,
            self.inner.samples
        )
    }

    /// Pickles through the constructor (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.waypoints(py)?, me.inner.steps, me.inner.samples).into_pyobject(py)?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}

/// A snap found along a deployment: (step, t, jump in rad, determinant sign change).
type Snap = (usize, f64, f64, bool);

/// What an analysis was run on: enough to run it again (for the shapes of an unpickled
/// result).
#[derive(Debug)]
pub struct Source {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The deployment.
    pub deployment: Deployment,
    /// The model (the loads).
    pub model: Model,
    /// The solver options.
    pub options: SolverOptions,
}

/// The follow-the-leader analysis of a deployment: the keys of ``cannula ftl --json``, and
/// the solved shapes (``shapes()``). Pickles as its values and its inputs, not its shapes: an
/// unpickled result solves the deployment again when ``shapes()`` is first called (the solver
/// is deterministic: the same bits).
#[pyclass(module = "cannula", name = "FtlResult", frozen)]
#[derive(Debug, Clone)]
pub struct PyFtlResult {
    /// E of eq. 14 (m).
    #[pyo3(get)]
    ftl_error: f64,
    /// ``(t1, t2, s)``: the two shapes and the arc length where E is reached, or None.
    #[pyo3(get)]
    worst: Option<(f64, f64, f64)>,
    /// ``(k1, k2)``: the 1-based steps of the worst pair, or None.
    #[pyo3(get)]
    worst_steps: Option<(usize, usize)>,
    /// Whether this deployment meets the exact follow-the-leader conditions of Sec. IV–V
    /// (judged from the conditions, not from E).
    #[pyo3(get)]
    exact_possible: bool,
    /// Why, in words.
    #[pyo3(get)]
    exact_reason: String,
    /// The Sec. V.D case of the tube set (``"coplanar_circular_opposed"``, …), or None.
    #[pyo3(get)]
    exact_case: Option<String>,
    /// The eq. 10 residual (1/m per unit of t; 0 for exact follow-the-leader).
    #[pyo3(get)]
    eq10_residual: Option<f64>,
    /// λ of eq. 13 (two tubes), or None.
    #[pyo3(get)]
    bifurcation_parameter: Option<f64>,
    /// π²/4 − λ, or None.
    #[pyo3(get)]
    bifurcation_margin: Option<f64>,
    profile: Vec<f64>,
    times: Vec<f64>,
    /// Snaps: a list of ``(step, t, jump, determinant_sign_change)``.
    #[pyo3(get)]
    snaps: Vec<Snap>,
    /// Shapes taken.
    #[pyo3(get)]
    steps: usize,
    /// Samples per shape.
    #[pyo3(get)]
    samples: usize,
    /// Under loads, E of the same deployment without them (m, ``unloaded_ftl_error`` of
    /// ``cannula ftl --json``); None for another model.
    #[pyo3(get)]
    unloaded_ftl_error: Option<f64>,
    /// Under friction, E of the same deployment without it (m, ``frictionless_ftl_error`` of
    /// ``cannula ftl --json``); None for another model.
    #[pyo3(get)]
    frictionless_ftl_error: Option<f64>,
    /// Under friction, (t, d, d without friction) at the step where the two profiles d(t)
    /// differ most (``friction_effect`` of ``cannula ftl --json``).
    friction_effect: Option<Effect>,
    /// Steps with a large change of twist that the bisection found continuous (1-based).
    #[pyo3(get)]
    refined_steps: Vec<usize>,
    /// Stability along the deployment (``stability`` of ``cannula ftl --json``).
    run_stability: Option<RunStability>,
    /// The solved shape of every step (t_k = k/steps), once known.
    solutions: OnceLock<Arc<Vec<ModelShape>>>,
    /// The inputs of the analysis; `None` for a result unpickled from a state without them.
    source: Option<Arc<Source>>,
}

/// `stability` along a run: least measure, its step, the unstable steps.
type RunStability = (f64, usize, Vec<usize>);

/// `friction_effect`: t, d(t) with friction and d(t) without it, at one step.
type Effect = (f64, f64, f64);

/// The baseline analysis's numbers under `model`: E without loads (loaded model), E without
/// friction and the friction effect (friction model); all None for the torsion model.
struct Baseline {
    unloaded: Option<f64>,
    frictionless: Option<f64>,
    effect: Option<Effect>,
}

impl Baseline {
    fn of(report: &FtlReport, model: &Model) -> Self {
        let e = report.unloaded_error().map(|u| u.value);
        let (unloaded, frictionless, effect) = match model {
            Model::Loaded(_) => (e, None, None),
            Model::Friction(_) => (
                None,
                e,
                report
                    .largest_difference()
                    .map(|(k, d0)| (report.run.times[k], report.error.profile[k], d0)),
            ),
            _ => (None, None, None),
        };
        Baseline {
            unloaded,
            frictionless,
            effect,
        }
    }
}

/// `friction_effect` as the JSON has it: ``{"t", "d", "frictionless_d"}``.
fn effect_dict<'py>(py: Python<'py>, (t, d, d0): Effect) -> PyResult<Bound<'py, PyDict>> {
    let e = PyDict::new(py);
    e.set_item("t", t)?;
    e.set_item("d", d)?;
    e.set_item("frictionless_d", d0)?;
    Ok(e)
}

/// Adds the JSON entries of the baseline analysis to a study's dict, as the CLI's
/// `baseline_entries`: `unloaded_ftl_error` under loads; `frictionless_ftl_error` and
/// `friction_effect` (where the profiles differ most) under friction.
pub fn baseline_entries(d: &Bound<'_, PyDict>, report: &FtlReport, model: &Model) -> PyResult<()> {
    let b = Baseline::of(report, model);
    if let Some(u) = b.unloaded {
        d.set_item("unloaded_ftl_error", u)?;
    }
    if let Some(f) = b.frictionless {
        d.set_item("frictionless_ftl_error", f)?;
    }
    if let Some(effect) = b.effect {
        d.set_item("friction_effect", effect_dict(d.py(), effect)?)?;
    }
    Ok(())
}

fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

/// The stable name of a Sec. V.D case (as in the CLI's JSON).
fn case_name(case: Option<ExactCase>) -> Option<String> {
    case.map(|c| c.name().to_owned())
}

impl PyFtlResult {
    /// The result of `report`, which analysed `source` (and keeps the shapes of its run).
    pub fn new(report: FtlReport, source: Source) -> Self {
        let mut r = PyFtlResult::of(&report, &source.deployment, &source.model);
        let _ = r.solutions.set(Arc::new(report.run.solutions));
        r.source = Some(Arc::new(source));
        r
    }

    fn of(r: &FtlReport, d: &Deployment, model: &Model) -> Self {
        let ex = &r.exact;
        let baseline = Baseline::of(r, model);
        PyFtlResult {
            ftl_error: r.error.value,
            worst: r.error.worst.map(|w| (w.t1, w.t2, w.s)),
            worst_steps: r.error.worst.map(|w| (w.k1 + 1, w.k2 + 1)),
            exact_possible: ex.possible,
            exact_reason: ex.reason.clone(),
            exact_case: case_name(ex.case),
            eq10_residual: finite(Some(ex.eq10_residual)),
            bifurcation_parameter: finite(ex.bifurcation_parameter),
            bifurcation_margin: finite(ex.bifurcation_margin),
            profile: r.error.profile.clone(),
            times: r.run.times.clone(),
            snaps: r
                .run
                .snaps
                .iter()
                .map(|s| (s.step, s.t, s.jump, s.determinant_sign_change))
                .collect(),
            steps: d.steps,
            samples: d.samples,
            unloaded_ftl_error: baseline.unloaded,
            frictionless_ftl_error: baseline.frictionless,
            friction_effect: baseline.effect,
            refined_steps: r.run.refined_steps.clone(),
            run_stability: r.run.stability.as_ref().map(|st| {
                (
                    st.least_measure,
                    st.least_measure_step,
                    st.unstable_steps.clone(),
                )
            }),
            solutions: OnceLock::new(),
            source: None,
        }
    }

    /// The solved shapes: kept from the analysis, or (for an unpickled result) solved again
    /// from its inputs, interruptibly, and kept.
    fn solutions(&self, py: Python<'_>) -> PyResult<Arc<Vec<ModelShape>>> {
        if let Some(s) = self.solutions.get() {
            return Ok(Arc::clone(s));
        }
        let source = self.source.clone().ok_or_else(|| {
            Failure::input(
                "",
                "this FtlResult was unpickled without the inputs of its analysis, so its shapes \
                 cannot be solved again: run the analysis again",
            )
        })?;
        check_deployment(
            &source.robot,
            &source.deployment,
            &source.model,
            &source.options,
        )?;
        let run = crate::interrupt::run(py, move |_| {
            let s = &source;
            run_deployment(&s.robot, &s.deployment, &s.model, &s.options)
                .map_err(|e| Failure::from(&e))
        })?;
        let solved = Arc::new(run.solutions);
        Ok(Arc::clone(self.solutions.get_or_init(|| solved)))
    }
}

/// The pickled values, in two tuples (PyO3 converts tuples of up to 12 items).
type State = (
    (
        f64,
        Option<(f64, f64, f64)>,
        Option<(usize, usize)>,
        bool,
        String,
        Option<String>,
        Option<f64>,
    ),
    (
        Option<f64>,
        Option<f64>,
        Vec<f64>,
        Vec<f64>,
        Vec<Snap>,
        usize,
        usize,
    ),
    (
        Option<f64>,
        Vec<usize>,
        Option<RunStability>,
        Option<f64>,
        Option<Effect>,
    ),
);

#[pymethods]
impl PyFtlResult {
    /// d(t_k): the largest deviation of shape k from any earlier shape (m), shape (steps,).
    #[getter]
    fn profile<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.profile)
    }
    /// t_k = k/steps, shape (steps,).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.times)
    }
    /// Under friction, where the profile d(t) differs most from the frictionless one
    /// (``friction_effect`` of ``cannula ftl --json``): a dict with ``t``, ``d`` (m, with
    /// friction) and ``frictionless_d`` (m, without) at that step; None for another model.
    #[getter]
    fn friction_effect<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.friction_effect.map(|e| effect_dict(py, e)).transpose()
    }
    /// Stability along the deployment (docs/stability.md), as ``stability`` in
    /// ``cannula ftl --json``: a dict with ``least_measure``, ``least_measure_step`` and
    /// ``unstable_steps`` (1-based); None for a model without the test.
    #[getter]
    fn stability<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some((least, step, unstable)) = &self.run_stability else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("least_measure", *least)?;
        d.set_item("least_measure_step", *step)?;
        d.set_item("unstable_steps", unstable.clone())?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        format!(
            "FtlResult(ftl_error={}, exact_possible={}, bifurcation_parameter={})",
            self.ftl_error,
            if self.exact_possible { "True" } else { "False" },
            self.bifurcation_parameter
                .map_or("None".to_owned(), |l| l.to_string())
        )
    }

    /// Pickles as its values (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let r = slf.get().clone();
        let state: State = (
            (
                r.ftl_error,
                r.worst,
                r.worst_steps,
                r.exact_possible,
                r.exact_reason,
                r.exact_case,
                r.eq10_residual,
            ),
            (
                r.bifurcation_parameter,
                r.bifurcation_margin,
                r.profile,
                r.times,
                r.snaps,
                r.steps,
                r.samples,
            ),
            (
                r.unloaded_ftl_error,
                r.refined_steps,
                r.run_stability,
                r.frictionless_ftl_error,
                r.friction_effect,
            ),
        );
        let source = match &r.source {
            Some(src) => Some((
                PyRobot {
                    inner: Arc::clone(&src.robot),
                },
                PyDeployment {
                    inner: src.deployment.clone(),
                },
                crate::solve::options_dict(py, &src.options)?,
                parameters_of(py, &src.model)?,
            )),
            None => None,
        };
        let restore = py
            .import("cannula._cannula")?
            .getattr("_ftl_result_from_state")?;
        let args = (state, source).into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    /// The solved shape of every step of the deployment, in order (t_k = k/steps, as
    /// ``times``): a list of ``steps`` pairs ``(s, positions)`` of shapes (samples,) and
    /// (samples, 3), each shape sampled at the deployment's ``samples`` evenly spaced arc
    /// lengths from 0 to its length, ends included — the samples E is computed from, and the
    /// numbers of ``worst_shapes.csv`` of ``cannula ftl --csv`` for the worst pair. A shape of
    /// zero length has every sample at s = 0. A result unpickled in another process solves
    /// the deployment again on the first call (the same bits; releases the GIL, Ctrl-C
    /// interrupts it). MemoryError if the samples cannot fit in memory.
    fn shapes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let solutions = self.solutions(py)?;
        let n = self.samples;
        // s, x, y, z per sample, and the library's Vector3 samples.
        crate::args::ensure_memory("samples", solutions.len().saturating_mul(n), 7 * 8)?;
        let sampled: Vec<cannula::Backbone> =
            py.detach(|| solutions.iter().map(|sol| sol.sample(n)).collect());
        let list = PyList::empty(py);
        for b in &sampled {
            let flat: Vec<f64> = b.position.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            list.append((array1(py, &b.s), array(py, &flat, &[b.s.len(), 3])))?;
        }
        Ok(list)
    }
}

/// Unpickles an FtlResult: its values and, when pickled with them, the inputs of its
/// analysis (robot, deployment, solver options, the model's Loads or Friction or None), from
/// which ``shapes()`` solves again.
#[pyfunction]
#[pyo3(signature = (state, source=None))]
fn _ftl_result_from_state(
    state: State,
    source: Option<(PyRobot, PyDeployment, Bound<'_, PyDict>, Bound<'_, PyAny>)>,
) -> PyResult<PyFtlResult> {
    let (
        (ftl_error, worst, worst_steps, exact_possible, exact_reason, exact_case, eq10_residual),
        (bifurcation_parameter, bifurcation_margin, profile, times, snaps, steps, samples),
        (unloaded_ftl_error, refined_steps, run_stability, frictionless_ftl_error, friction_effect),
    ) = state;
    let source = match source {
        Some((robot, deployment, options, model)) => Some(Arc::new(Source {
            robot: robot.inner,
            deployment: deployment.inner,
            model: model_of_parameters(Some(&model), "model")?,
            options: crate::args::options(Some(&options))?,
        })),
        None => None,
    };
    Ok(PyFtlResult {
        ftl_error,
        worst,
        worst_steps,
        exact_possible,
        exact_reason,
        exact_case,
        eq10_residual,
        bifurcation_parameter,
        bifurcation_margin,
        profile,
        times,
        snaps,
        steps,
        samples,
        unloaded_ftl_error,
        frictionless_ftl_error,
        friction_effect,
        refined_steps,
        run_stability,
        solutions: OnceLock::new(),
        source,
    })
}

/// Refuses, before anything is solved, a deployment that does not fit `robot` or `model`,
/// whose steps would need more Runge–Kutta steps than the library's bound, or whose run (every
/// step's configuration and dense solution, at least [`BYTES_PER_STEP`] and
/// [`BYTES_PER_RK_STEP`] per Runge–Kutta step, and `samples` positions of each shape for the
/// metric) cannot fit in memory. Checked from the cheapest bound up, so that an impossible
/// `steps` is refused before the steps are even listed.
pub fn check_deployment(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<(), Failure> {
    deployment
        .validate(robot, "")
        .map_err(|e| Failure::from(&e))?;
    model.validate(robot).map_err(|e| Failure::from(&e))?;
    crate::args::ensure_memory("steps", deployment.steps, BYTES_PER_STEP)?;
    crate::args::ensure_memory(
        "samples",
        deployment.steps.saturating_mul(deployment.samples),
        3 * 8,
    )?;
    let mut rk_steps = 0usize;
    for (k, t) in deployment.times().into_iter().enumerate() {
        let config = deployment.configuration_at(t);
        let steps = crate::solve::check_cost(robot, &config, options).map_err(|e| {
            e.within(
                &format!(
                    "deployment step {} of {} (t = {t:.4}): ",
                    k + 1,
                    deployment.steps
                ),
                None,
            )
        })?;
        rk_steps = rk_steps.saturating_add(steps);
    }
    crate::args::ensure_memory("deployment", rk_steps, BYTES_PER_RK_STEP)
}

/// Analyses `deployment` of `robot` (checked first) under `model` on a worker thread, without
/// the GIL and interruptibly (Ctrl-C raises KeyboardInterrupt at once).
fn analyse(
    py: Python<'_>,
    robot: &Arc<Robot>,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> PyResult<PyFtlResult> {
    check_deployment(robot, deployment, model, options)?;
    let source = Source {
        robot: Arc::clone(robot),
        deployment: deployment.clone(),
        model: model.clone(),
        options: options.clone(),
    };
    crate::interrupt::run(py, move |_| {
        let s = &source;
        let report = analyze(&s.robot, &s.deployment, &s.model, &s.options)
            .map_err(|e| Failure::from(&e))?;
        Ok(PyFtlResult::new(report, source))
    })
}

#[pymethods]
impl PyRobot {
    /// Solves every step of ``deployment`` (each warm-started from the previous one) and
    /// returns its follow-the-leader analysis (FtlResult): E of eq. 14 and where it happens,
    /// the exact-FTL verdict, λ, the profile. Solver options as keywords (see
    /// ``Robot.solve``). ``loads`` (a Loads, or None) act at every step, as in ``cannula ftl``
    /// for a file with ``[loads]`` (docs/loads.md); ``unloaded_ftl_error`` then gives E without
    /// them. ``friction`` (a Friction, or None; not with loads) solves every step from the
    /// previous one with friction between the tubes, from the ``initial`` state at the first
    /// step, as ``cannula ftl`` for a file with ``[friction]`` (docs/friction.md);
    /// ``frictionless_ftl_error`` and ``friction_effect`` then compare with the frictionless
    /// deployment. Raises InputError for a deployment that does not fit the robot, SolveError (with
    /// ``step``, ``t`` and ``residual``) when a step does not converge, MemoryError when the
    /// run (every step's shape, ``samples`` points each) cannot fit in memory. Releases the GIL;
    /// Ctrl-C raises KeyboardInterrupt at once (the run finishes on its thread, unused). The
    /// result keeps the solved shapes (``shapes()``).
    #[pyo3(signature = (deployment, *, loads=None, friction=None, **options))]
    fn ftl(
        &self,
        py: Python<'_>,
        deployment: &PyDeployment,
        loads: Option<&PyLoads>,
        friction: Option<&PyFriction>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyFtlResult> {
        let o = crate::args::options(options)?;
        let model = model_of(loads, friction)?;
        analyse(py, &self.inner, &deployment.inner, &model, &o)
    }
}

/// The follow-the-leader analysis of the ``[deployment]`` of a loaded input file (see
/// ``Robot.ftl``); InputError, with the CLI's message, if the file has none.
#[pyfunction(name = "ftl")]
#[pyo3(signature = (loaded, **options))]
fn ftl_file(
    py: Python<'_>,
    loaded: &PyInput,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFtlResult> {
    let o = crate::args::options(options)?;
    let d = loaded
        .file
        .deployment
        .as_ref()
        .ok_or_else(|| Failure::Input {
            message: format!(
                "{}: deployment: missing table `[deployment]` (with `steps`, `samples` and \
             `[[deployment.waypoints]]`), which `cannula ftl` needs",
                loaded.label
            ),
            key: "deployment".into(),
            file: Some(loaded.label.clone()),
        })?;
    analyse(py, &loaded.robot, d, &loaded.file.model, &o)
        .map_err(|e| crate::solve::labelled(py, e, &loaded.label))
}

/// Registers the classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDeployment>()?;
    m.add_class::<PyFtlResult>()?;
    m.add_function(wrap_pyfunction!(ftl_file, m)?)?;
    m.add_function(wrap_pyfunction!(_ftl_result_from_state, m)?)?;
    Ok(())
}
