//! `cannula.sweep(loaded, param, start, stop, count)`: one input of a file varied over `count`
//! evenly spaced values from `start` to `stop` (the CLI's `--param --from --to --count`), E of
//! the `[deployment]` or the tip of the `[configuration]` for each, under the file's model, as
//! `cannula sweep FILE --json` gives them; a dict with the keys of that JSON (no `out`: nothing
//! is written). The same library calls (`linspace`, `Sweep::new`, `run_sweep`): the same
//! numbers, bit for bit.

use cannula::model::limits::{check_count, MAX_SWEEP_COUNT};
use cannula::study::sweep::{
    linspace, run_sweep, Measure, ParamPath, Sweep, SweepError, SweepPoint,
};
use cannula::SolverOptions;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{array, array1};
use crate::errors::Failure;
use crate::ftl::check_deployment;
use crate::io::PyInput;

/// Bytes per sweep point, for the count's bound (the CLI's figure).
const BYTES_PER_POINT: f64 = 1024.0;

/// The values from the arguments, checked as the CLI checks its flags.
fn values(start: f64, stop: f64, count: i64) -> Result<Vec<f64>, Failure> {
    if count < 1 {
        return Err(Failure::input(
            "count",
            format!("must be at least 1, got {count}"),
        ));
    }
    let count = usize::try_from(count).unwrap_or(usize::MAX);
    check_count(count, MAX_SWEEP_COUNT, BYTES_PER_POINT, "points")
        .map_err(|problem| Failure::input("count", problem))?;
    for (key, v) in [("start", start), ("stop", stop)] {
        if !v.is_finite() {
            return Err(Failure::input(
                key,
                format!("must be a finite number, got {v}"),
            ));
        }
    }
    Ok(linspace(start, stop, count))
}

/// Refuses, before anything is solved, a variant whose deployment or configuration is too
/// large or too costly to solve (as `Robot.ftl` and `Robot.solve` do).
fn check_variants(sweep: &Sweep, options: &SolverOptions) -> Result<(), Failure> {
    for (v, value) in sweep.variants().iter().zip(&sweep.values) {
        let within = |e: Failure| e.within(&format!("{} = {value}: ", sweep.path), None);
        match (sweep.measure, &v.deployment, &v.configuration) {
            (Measure::FtlError, Some(d), _) => {
                check_deployment(&v.robot, d, &v.model, options).map_err(within)?
            }
            (Measure::TipPosition, _, Some(c)) => {
                crate::solve::check_cost(&v.robot, c, options).map_err(within)?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// The dict of `cannula sweep --json`, without `out`.
fn report<'py>(
    py: Python<'py>,
    sweep: &Sweep,
    points: &[SweepPoint],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("param", sweep.path.to_string())?;
    d.set_item("unit", sweep.path.unit())?;
    let values: Vec<f64> = points.iter().map(|p| p.value).collect();
    d.set_item("values", array1(py, &values))?;
    let stable: Vec<Option<bool>> = points.iter().map(|p| p.stable).collect();
    d.set_item("stable", stable)?;
    match sweep.measure {
        Measure::FtlError => {
            d.set_item("measure", "ftl_error")?;
            let e: Vec<f64> = points
                .iter()
                .map(|p| p.outcome.ftl_error().unwrap_or(0.0))
                .collect();
            d.set_item("ftl_error", array1(py, &e))?;
        }
        Measure::TipPosition => {
            d.set_item("measure", "tip_position")?;
            let flat: Vec<f64> = points
                .iter()
                .flat_map(|p| {
                    let t = p.outcome.tip().unwrap_or_default();
                    [t.x, t.y, t.z]
                })
                .collect();
            d.set_item("tip_position", array(py, &flat, &[points.len(), 3]))?;
        }
    }
    Ok(d)
}

/// Varies one input of the file, ``param`` (a path as ``--param``:
/// ``configuration.rotation[2]``, ``tubes[1].curvature``, ``deployment.waypoints.rotation[2]``,
/// ``loads.tip_force[2]``, …; indices from 1, one left out for all), over ``count`` evenly
/// spaced values from ``start`` to ``stop`` (SI units; ends included, as ``--from --to
/// --count``), and computes for each, under the file's model, E of the ``[deployment]`` (or,
/// for a configuration path or a file without one, the tip position of the
/// ``[configuration]``), as ``cannula sweep FILE --json`` does; solver options as keywords.
///
/// Returns a dict with the keys of ``cannula sweep --json`` but ``out`` (nothing is written):
/// ``param``, ``unit``, ``values`` (count,), ``stable`` (a list of bool, None where the model
/// has no test), ``measure`` (``"ftl_error"`` or ``"tip_position"``) and ``ftl_error``
/// (count,) or ``tip_position`` (count, 3). InputError (the CLI's message) for a bad path,
/// count or value, SolveError for a variant that does not converge. The variants run in
/// parallel without the GIL; Ctrl-C interrupts (the running variants finish first).
#[pyfunction(name = "sweep")]
#[pyo3(signature = (loaded, param, start, stop, count, **options))]
fn sweep_file<'py>(
    py: Python<'py>,
    loaded: &PyInput,
    param: &str,
    start: f64,
    stop: f64,
    count: i64,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = crate::args::options(options)?;
    let values = values(start, stop, count)?;
    let path: ParamPath = param
        .parse()
        .map_err(|e: SweepError| Failure::input("param", e.to_string()))?;
    let label = loaded.label.clone();
    let file = loaded.file.clone();
    // The variants are built and checked on the worker too: for thousands of values that
    // takes a moment, which Ctrl-C can interrupt.
    let (sweep, points) = crate::interrupt::run(py, move |cancel| {
        let sweep = Sweep::new(file, path, values).map_err(|e| Failure::from(&e))?;
        check_variants(&sweep, &o)?;
        cancel.check();
        let progress = |_: usize, _: usize| cancel.check();
        let points = run_sweep(&sweep, &o, &progress).map_err(|e| Failure::from(&e))?;
        Ok((sweep, points))
    })
    .map_err(|e| crate::solve::labelled(py, e, &label))?;
    report(py, &sweep, &points)
}

/// Registers `sweep`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep_file, m)?)?;
    Ok(())
}
