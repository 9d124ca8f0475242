//! The hysteresis loop of a rotation cycle under friction (docs/friction.md, docs/hysteresis.md):
//! `robot.hysteresis(configuration, tube, amplitude, …)` and `cannula.hysteresis(loaded, tube,
//! amplitude, …)`, as `cannula hysteresis FILE --tube K --amplitude A --json` gives it: a dict
//! with the keys of that JSON. The same library call (`mechanics::friction::hysteresis`) with
//! the same solver: the same numbers, bit for bit.

use std::sync::Arc;

use cannula::mechanics::friction::{
    hysteresis, FrictionOptions, FrictionSolver, HysteresisError, HysteresisLoop, HysteresisSpec,
};
use cannula::model::Friction;
use cannula::{Configuration, Model, Robot, SolverOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::{array1, array1_or_nan, count};
use crate::errors::Failure;
use crate::friction::PyFriction;
use crate::io::PyInput;
use crate::model::{PyConfiguration, PyRobot};

/// The lower estimate of the bytes a point of the loop keeps for `robot` (the library keeps
/// the points and only the previous state: its rotation, tip position, dissipation, input
/// torque and one optional angle per tube), for the check that the loop fits in memory.
fn bytes_per_point(robot: &Robot, _config: &Configuration) -> usize {
    72usize.saturating_add(robot.len().saturating_mul(16))
}

/// The settings as given in Python, before they are checked.
struct Settings {
    tube: i64,
    amplitude: f64,
    cycles: i64,
    step: Option<f64>,
    degrees: bool,
}

impl Settings {
    /// The library's spec: tube K from 1-based, the angles in radians (degrees converted once
    /// by x·π/180, the package's rule; a step not given is the CLI's 0.01 rad).
    fn spec(&self) -> Result<HysteresisSpec, Failure> {
        if self.tube < 1 {
            return Err(Failure::input(
                "tube",
                format!("tubes count from 1, got {}", self.tube),
            ));
        }
        let cycles = count("cycles", self.cycles, 1)?;
        let angle = |x: f64| if self.degrees { x.to_radians() } else { x };
        let tube = usize::try_from(self.tube - 1).unwrap_or(usize::MAX);
        let mut spec = HysteresisSpec::new(tube, angle(self.amplitude));
        spec.cycles = cycles;
        if let Some(step) = self.step {
            spec.step = angle(step);
        }
        Ok(spec)
    }
}

/// Most steps the library allows in one leg (its check of `step`: ⌈2A/S⌉ ≤ 10⁶). Used only to
/// leave a step the library refuses to its own message, not to refuse anything here.
const LIBRARY_STEPS_PER_LEG: f64 = 1e6;

/// The number of points of the loop of `spec` (the start, the first leg, then two legs per
/// cycle), saturating; `None` when a leg has more steps than the library allows (it refuses
/// the step itself, naming `step`) or the numbers are not valid yet (the library says so).
fn points(spec: &HysteresisSpec) -> Option<usize> {
    let leg = (2.0 * spec.amplitude / spec.step).ceil();
    if !(leg.is_finite() && (1.0..=LIBRARY_STEPS_PER_LEG).contains(&leg)) {
        return None;
    }
    let first = (spec.amplitude / spec.step).ceil().max(1.0) as usize;
    let cycle = 2 * leg as usize;
    Some(
        first
            .saturating_add(cycle.saturating_mul(spec.cycles))
            .saturating_add(1),
    )
}

/// The library's error as a Python one: a bad setting names its keyword, a failed step is a
/// SolveError with the solver's numbers and ``step`` (the point, from 0).
fn failure(e: &HysteresisError) -> Failure {
    match e {
        HysteresisError::Input { key, problem } => Failure::input(*key, problem),
        HysteresisError::Solve { point, source, .. } => Failure::from(source)
            .with_message(e.to_string())
            .within("", Some(("step", *point as f64))),
        other => Failure::input("", other.to_string()),
    }
}

/// Refuses a loop with a number that is not finite, as the CLI does.
fn check_finite(l: &HysteresisLoop) -> Result<(), Failure> {
    let finite = l.numbers().all(|x| x.is_finite());
    match finite {
        true => Ok(()),
        false => Err(Failure::Solve {
            message: "the hysteresis loop is not finite (NaN or infinity)".into(),
            residual: f64::NAN,
            iterations: 0,
            lambda: None,
            extra: Vec::new(),
        }),
    }
}

/// Runs the loop of `settings` for `robot` at `config` (checked here, with the GIL) under
/// `friction`, on a worker thread, interruptibly.
fn run(
    py: Python<'_>,
    robot: &Arc<Robot>,
    config: &Configuration,
    friction: Friction,
    settings: &Settings,
    options: SolverOptions,
) -> PyResult<(HysteresisLoop, HysteresisSpec)> {
    let spec = settings.spec()?;
    config.validate(robot, "").map_err(|e| Failure::from(&e))?;
    friction.validate().map_err(|e| Failure::from(&e))?;
    crate::solve::check_cost(robot, config, &options)?;
    if let Some(points) = points(&spec) {
        // The library bounds the steps per leg, not the cycles: their points must fit.
        crate::args::ensure_memory("cycles", points, bytes_per_point(robot, config))?;
    }
    let options = FrictionOptions {
        frictionless: options,
        ..FrictionOptions::default()
    };
    let (robot, config) = (Arc::clone(robot), config.clone());
    let result = crate::interrupt::run(py, move |_| {
        let mut solver = FrictionSolver::new(friction, options).map_err(|e| Failure::from(&e))?;
        let l = hysteresis(&mut solver, &robot, &config, &spec).map_err(|e| failure(&e))?;
        check_finite(&l)?;
        Ok(l)
    })?;
    Ok((result, spec))
}

/// The dict of `cannula hysteresis --json`.
fn report<'py>(
    py: Python<'py>,
    l: &HysteresisLoop,
    spec: &HysteresisSpec,
    f: &Friction,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tube", spec.tube + 1)?;
    d.set_item("amplitude", spec.amplitude)?;
    d.set_item("cycles", spec.cycles)?;
    d.set_item("step", spec.step)?;
    d.set_item("torque_per_length", f.torque_per_length)?;
    d.set_item("moment_jump_coefficient", f.moment_jump_coefficient)?;
    let points = PyList::empty(py);
    for p in &l.points {
        let e = PyDict::new(py);
        e.set_item("rotation", p.rotation)?;
        e.set_item("tip_angles", array1_or_nan(py, &p.tip_angles))?;
        e.set_item("tip_position", array1(py, &p.tip_position))?;
        e.set_item("dissipation", p.dissipation)?;
        e.set_item("input_torque", p.input_torque)?;
        points.append(e)?;
    }
    d.set_item("points", points)?;
    d.set_item("width", l.width)?;
    d.set_item("dead_band", l.dead_band)?;
    d.set_item("dissipated_energy", l.dissipated_energy)?;
    d.set_item("input_work", l.input_work)?;
    Ok(d)
}

#[pymethods]
impl PyRobot {
    /// The hysteresis loop of a rotation cycle (docs/friction.md), as ``cannula hysteresis
    /// FILE --tube K --amplitude A --cycles C --step S --json``: tube ``tube``'s rotation input
    /// (1-based, innermost first; of the kind ``configuration`` uses) runs r0 → r0 + A →
    /// r0 − A → r0 + A (later cycles repeat the last two legs), each leg in ⌈|Δ|/S⌉ equal
    /// steps, each step the equilibrium reached from the previous one under ``friction`` (a
    /// Friction; None is no friction, a closed loop), from its ``initial`` state at r0 (the
    /// configuration's value). ``amplitude`` A and ``step`` S are in radians (None: 0.01 rad),
    /// in degrees with ``degrees=True`` (converted once by x·π/180). Solver options as
    /// keywords (those of the frictionless solves, see ``solve``).
    ///
    /// Returns a dict with the keys of that JSON: ``tube``, ``amplitude`` and ``step`` (rad),
    /// ``cycles``, ``torque_per_length``, ``moment_jump_coefficient``, ``points``
    /// [{``rotation`` (tube K's input), ``tip_angles`` (N,), NaN for a retracted tube,
    /// ``tip_position`` (3,), ``dissipation`` (J, in that step), ``input_torque`` (N·m, None
    /// without friction)}] from the start on, ``width`` (rad), ``dead_band`` (rad),
    /// ``dissipated_energy`` (J, last cycle) and ``input_work`` (J, None without friction).
    /// InputError naming the keyword for a bad setting, SolveError (with ``step``, the point
    /// from 0) when a step does not converge. Releases the GIL; Ctrl-C raises
    /// KeyboardInterrupt at once (the loop finishes on its thread, unused).
    #[pyo3(signature = (configuration, tube, amplitude, cycles=1, step=None, *, friction=None, degrees=false, **options))]
    #[allow(clippy::too_many_arguments)]
    fn hysteresis<'py>(
        &self,
        py: Python<'py>,
        configuration: &PyConfiguration,
        tube: i64,
        amplitude: f64,
        cycles: i64,
        step: Option<f64>,
        friction: Option<&PyFriction>,
        degrees: bool,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let o = crate::args::options(options)?;
        let settings = Settings {
            tube,
            amplitude,
            cycles,
            step,
            degrees,
        };
        let f = friction.map(|f| f.inner).unwrap_or_default();
        let (l, spec) = run(py, &self.inner, &configuration.inner, f, &settings, o)?;
        report(py, &l, &spec, &f)
    }
}

/// The friction of a file for `cannula hysteresis`: its `[friction]`, none without one; a
/// file with `[loads]` is refused with the CLI's message.
fn file_friction(loaded: &PyInput) -> Result<Friction, Failure> {
    match &loaded.file.model {
        Model::Friction(f) => Ok(*f),
        Model::Torsion => Ok(Friction::default()),
        other => Err(Failure::Input {
            message: format!(
                "{}: `cannula hysteresis` runs the friction model, which has no external loads; \
                 the file gives {}",
                loaded.label,
                other.description()
            ),
            key: "loads".into(),
            file: Some(loaded.label.clone()),
        }),
    }
}

/// The hysteresis loop of the ``[configuration]`` of a loaded input file under its
/// ``[friction]`` (none without one: a closed loop), as ``cannula hysteresis FILE --tube K
/// --amplitude A --json`` (see ``Robot.hysteresis`` for the arguments and the dict).
/// InputError, with the CLI's message, for a file without a configuration or with
/// ``[loads]``.
#[pyfunction(name = "hysteresis")]
#[pyo3(signature = (loaded, tube, amplitude, cycles=1, step=None, *, degrees=false, **options))]
#[allow(clippy::too_many_arguments)]
fn hysteresis_file<'py>(
    py: Python<'py>,
    loaded: &PyInput,
    tube: i64,
    amplitude: f64,
    cycles: i64,
    step: Option<f64>,
    degrees: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = crate::args::options(options)?;
    let config = loaded.file.configuration.clone().ok_or_else(|| {
        loaded.missing(
            "configuration",
            "missing table `[configuration]` (with `extension` and `rotation` or \
             `actuator_rotation`), which `cannula hysteresis` needs",
        )
    })?;
    let f = file_friction(loaded)?;
    let settings = Settings {
        tube,
        amplitude,
        cycles,
        step,
        degrees,
    };
    let (l, spec) = run(py, &loaded.robot, &config, f, &settings, o)
        .map_err(|e| crate::solve::labelled(py, e, &loaded.label))?;
    report(py, &l, &spec, &f)
}

/// Registers `hysteresis`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(hysteresis_file, m)?)?;
    Ok(())
}
