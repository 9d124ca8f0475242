//! Stability studies of a robot at a configuration: `robot.branches(configuration, tube)`
//! (the S-curve of one tube's rotation input, `cannula branches --json`) and
//! `robot.snap_free(configuration)` (`cannula stability --json`), as dicts with the keys of
//! that JSON. Both walk the torsion model's equilibria by their tip angles, so under `loads=`
//! they refuse with the library's message (InputError naming `loads`), as the CLI does for a
//! file with `[loads]`.

use cannula::analysis::stability::{branches, snap_free, Branches, SnapFree};
use cannula::{Configuration, Model, SolverOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::{array1, array1_or_nan};
use crate::errors::Failure;
use crate::loads::{model_of, PyLoads};
use crate::model::{PyConfiguration, PyRobot};

/// Most points along the curve (each is one integration of the equilibrium): the CLI's
/// bound for `--points`.
pub const MAX_POINTS: i64 = 100_000;

/// The dict of `cannula branches --json`.
fn branches_report<'py>(py: Python<'py>, c: &Branches, key: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tube", c.tube + 1)?;
    d.set_item("input", key)?;
    let points = PyList::empty(py);
    for p in &c.points {
        let e = PyDict::new(py);
        e.set_item("rotation", p.rotation)?;
        e.set_item("tip_angles", array1_or_nan(py, &p.tip_angles))?;
        e.set_item("stable", p.stable)?;
        e.set_item("energy", p.energy)?;
        e.set_item("measure", p.measure)?;
        points.append(e)?;
    }
    d.set_item("points", points)?;
    let folds = PyList::empty(py);
    for f in &c.folds {
        let e = PyDict::new(py);
        e.set_item("rotation", f.rotation)?;
        e.set_item("tip_angles", array1_or_nan(py, &f.tip_angles))?;
        folds.append(e)?;
    }
    d.set_item("folds", folds)?;
    let snaps = PyList::empty(py);
    for s in &c.snaps {
        let e = PyDict::new(py);
        e.set_item("fold", s.fold)?;
        e.set_item("rotation", s.rotation)?;
        e.set_item("to_tip_angles", array1_or_nan(py, &s.to_tip_angles))?;
        e.set_item("tip_jump", s.tip_jump)?;
        snaps.append(e)?;
    }
    d.set_item("snaps", snaps)?;
    d.set_item("monotone", c.folds.is_empty())?;
    Ok(d)
}

/// The dict of `cannula stability --json`.
fn snap_free_report<'py>(py: Python<'py>, v: &SnapFree, key: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("snap_free", v.snap_free)?;
    let worst = PyDict::new(py);
    worst.set_item("rotation", array1(py, &v.worst.rotation))?;
    worst.set_item("measure", v.worst.measure)?;
    d.set_item("worst", worst)?;
    d.set_item(
        "critical_bifurcation_parameter",
        v.critical_bifurcation_parameter,
    )?;
    d.set_item("bifurcation_parameter", v.bifurcation_parameter)?;
    d.set_item("unstable_fraction", v.unstable_fraction)?;
    d.set_item("evaluations", v.evaluations)?;
    d.set_item("input", key)?;
    Ok(d)
}

/// The configuration argument, checked against `robot` (the library's messages) and for its
/// cost, when the analysis will solve it (under the torsion model; the library refuses the
/// others at once, as the CLI's message says).
fn checked(
    robot: &PyRobot,
    configuration: &PyConfiguration,
    model: &Model,
    options: &SolverOptions,
) -> Result<Configuration, Failure> {
    let c = configuration.inner.clone();
    if model.is_torsion() {
        c.validate(&robot.inner, "")
            .map_err(|e| Failure::from(&e))?;
        crate::solve::check_cost(&robot.inner, &c, options)?;
    }
    Ok(c)
}

#[pymethods]
impl PyRobot {
    /// Every equilibrium of ``configuration`` as tube ``tube``'s rotation input (1-based,
    /// innermost first, as ``--tube K``; of the kind the configuration uses) runs over a full
    /// turn, the other inputs fixed, traced over one period of the curve in ``points`` steps
    /// (2 to 100000), as ``cannula branches FILE --tube K --json``: a dict with ``tube``,
    /// ``input`` (the rotation key), ``points`` [{``rotation``, ``tip_angles`` (N,),
    /// ``stable``, ``energy`` (J), ``measure``}] in order along the curve, ``folds``
    /// [{``rotation``, ``tip_angles``}], ``snaps`` [{``fold``, ``rotation``, ``to_tip_angles``,
    /// ``tip_jump`` (m)}] and ``monotone``; tip angles NaN for a retracted tube (null in the
    /// JSON). Two present tubes only. Solver options as keywords (see ``solve``).
    ///
    /// The curve is the torsion model's: with ``loads`` that are not all zero it refuses
    /// (InputError naming ``loads``, the library's message) instead of answering for the
    /// unloaded robot. Releases the GIL; Ctrl-C interrupts.
    #[pyo3(signature = (configuration, tube, points=360, *, loads=None, **options))]
    fn branches<'py>(
        &self,
        py: Python<'py>,
        configuration: &PyConfiguration,
        tube: i64,
        points: i64,
        loads: Option<&PyLoads>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(2..=MAX_POINTS).contains(&points) {
            return Err(Failure::input(
                "points",
                format!("must be between 2 and {MAX_POINTS}, got {points}"),
            )
            .into());
        }
        let o = crate::args::options(options)?;
        let n = self.inner.len();
        if tube < 1 || tube > n as i64 {
            return Err(Failure::input(
                "tube",
                format!("must be a tube of the robot, 1 to {n}, got {tube}"),
            )
            .into());
        }
        let model = model_of(loads);
        let config = checked(self, configuration, &model, &o)?;
        let key = config.rotation.key();
        let robot = self.inner.clone();
        let curve = crate::interrupt::run(py, move |_| {
            branches(
                &robot,
                &config,
                tube as usize - 1,
                points as usize,
                &model,
                &o,
            )
            .map_err(|e| Failure::from(&e))
        })?;
        branches_report(py, &curve, key)
    }

    /// Whether this tube set, at ``configuration``'s extensions (and its kind of rotation
    /// input; the rotations themselves are not used), can snap however its tubes are turned,
    /// as ``cannula stability FILE --json``: a dict with ``snap_free`` (bool), ``worst``
    /// {``rotation`` (N,), NaN for a retracted tube; ``measure``}, ``critical_bifurcation_parameter``
    /// and ``bifurcation_parameter`` (two tubes, else None), ``unstable_fraction``,
    /// ``evaluations`` and ``input``. Solver options as keywords (see ``solve``).
    ///
    /// The test is the torsion model's: with ``loads`` that are not all zero it refuses
    /// (InputError naming ``loads``, the library's message). Releases the GIL; Ctrl-C
    /// interrupts.
    #[pyo3(signature = (configuration, *, loads=None, **options))]
    fn snap_free<'py>(
        &self,
        py: Python<'py>,
        configuration: &PyConfiguration,
        loads: Option<&PyLoads>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let o = crate::args::options(options)?;
        let model = model_of(loads);
        let config = checked(self, configuration, &model, &o)?;
        let key = config.rotation.key();
        let robot = self.inner.clone();
        let verdict = crate::interrupt::run(py, move |_| {
            snap_free(&robot, &config, &model, &o).map_err(|e| Failure::from(&e))
        })?;
        snap_free_report(py, &verdict, key)
    }
}
