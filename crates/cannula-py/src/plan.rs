//! `cannula.plan(loaded, steps=None, samples=None)`: the deployment to the file's
//! `[configuration]` that `cannula plan FILE --json` plans (the Sec. V.E sequence when it is
//! exact, otherwise the strategy with the smaller E, under the file's model), as a dict with
//! the keys of that JSON, plus the planned `deployment` (a Deployment) and its `analysis` (an
//! FtlResult). The same library call with the same options: the same numbers, bit for bit.

use cannula::io::{deployment_file, InputFile};
use cannula::study::plan::{build, plan, Plan, Strategy};
use cannula::Configuration;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::count;
use crate::errors::Failure;
use crate::ftl::{check_deployment, PyDeployment, PyFtlResult, Source};
use crate::io::PyInput;

/// Shapes of a plan when neither `steps=` nor the file's `[deployment]` gives them (the
/// CLI's default).
pub const DEFAULT_STEPS: usize = 200;
/// Samples per shape when neither `samples=` nor the file's `[deployment]` gives them.
pub const DEFAULT_SAMPLES: usize = 1000;

/// The stable identifier of a strategy (`strategy_id` of the JSON).
pub fn strategy_id(s: Strategy) -> &'static str {
    match s {
        Strategy::Sequential => "sequential",
        Strategy::Together => "together",
    }
}

/// The target of a study: the file's `[configuration]`, or the CLI's error for `command`.
pub fn target(loaded: &PyInput, command: &str) -> Result<Configuration, Failure> {
    loaded.file.configuration.clone().ok_or_else(|| {
        loaded.missing(
            "configuration",
            &format!(
                "missing table `[configuration]` (the target: `extension` and `rotation` or \
                 `actuator_rotation`), which `cannula {command}` needs"
            ),
        )
    })
}

/// The planned input file (the JSON's `toml`): the CLI's comment lines, then the tubes, the
/// target as `[configuration]`, the planned `[deployment]` and the file's `[loads]` or
/// `[friction]`.
fn planned_file(label: &str, file: &InputFile, target: &Configuration, planned: &Plan) -> String {
    deployment_file(
        &planned.comments(label),
        &file.robot,
        &file.model,
        target,
        &planned.deployment,
    )
}

/// The dict of `cannula plan --json` (without `-o`: `output` None, `toml` the planned file),
/// plus `deployment` and `analysis`.
fn report<'py>(
    py: Python<'py>,
    loaded: &PyInput,
    target: &Configuration,
    planned: Plan,
    source: Source,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("strategy", planned.strategy.name())?;
    d.set_item("strategy_id", strategy_id(planned.strategy))?;
    let exact = PyDict::new(py);
    exact.set_item("possible", planned.report.exact.possible)?;
    exact.set_item("reason", planned.report.exact.reason.clone())?;
    d.set_item("exact", exact)?;
    d.set_item("ftl_error", planned.report.error.value)?;
    let candidates = PyList::empty(py);
    for &(s, e) in &planned.candidates {
        let c = PyDict::new(py);
        c.set_item("strategy", s.name())?;
        c.set_item("strategy_id", strategy_id(s))?;
        c.set_item("ftl_error", e)?;
        candidates.append(c)?;
    }
    d.set_item("candidates", candidates)?;
    d.set_item("output", py.None())?;
    d.set_item("steps", planned.deployment.steps)?;
    d.set_item("samples", planned.deployment.samples)?;
    d.set_item("snaps", planned.report.run.snaps.len())?;
    crate::ftl::baseline_entries(&d, &planned.report, &source.model)?;
    d.set_item(
        "toml",
        planned_file(&loaded.label, &loaded.file, target, &planned),
    )?;
    d.set_item(
        "deployment",
        PyDeployment {
            inner: planned.deployment.clone(),
        },
    )?;
    d.set_item("analysis", PyFtlResult::new(planned.report, source))?;
    Ok(d)
}

/// Plans a deployment that reaches the file's ``[configuration]`` (the target) following the
/// leader, as ``cannula plan FILE --json`` does, under the file's model (its ``[loads]`` or
/// ``[friction]``):
/// the Sec. V.E sequence when it meets the exact-FTL conditions, otherwise the strategy with
/// the smaller E. ``steps`` and ``samples`` default to the file's ``[deployment]``, else 200
/// and 1000; solver options as keywords (see ``Robot.solve``).
///
/// Returns a dict with the keys of ``cannula plan --json``: ``strategy``, ``strategy_id``,
/// ``exact`` {``possible``, ``reason``}, ``ftl_error`` (m), ``candidates`` [{``strategy``,
/// ``strategy_id``, ``ftl_error``}], ``output`` (None), ``steps``, ``samples``, ``snaps``
/// (how many), ``unloaded_ftl_error`` (under loads), ``frictionless_ftl_error`` and
/// ``friction_effect`` (under friction), ``toml`` (the planned input file), and
/// ``deployment`` (a Deployment) and ``analysis`` (its FtlResult, as ``cannula ftl`` gives it
/// for the planned file). InputError (the CLI's message) without a ``[configuration]`` or for
/// bad counts, SolveError when a step does not converge. Releases the GIL; Ctrl-C interrupts.
#[pyfunction(name = "plan")]
#[pyo3(signature = (loaded, steps=None, samples=None, **options))]
fn plan_file<'py>(
    py: Python<'py>,
    loaded: &PyInput,
    steps: Option<i64>,
    samples: Option<i64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = crate::args::options(options)?;
    let target = target(loaded, "plan")?;
    let file_deployment = loaded.file.deployment.as_ref();
    let steps = match steps {
        Some(x) => count("steps", x, 1)?,
        None => file_deployment.map_or(DEFAULT_STEPS, |d| d.steps),
    };
    let samples = match samples {
        Some(x) => count("samples", x, 2)?,
        None => file_deployment.map_or(DEFAULT_SAMPLES, |d| d.samples),
    };
    let (robot, model) = (loaded.robot.clone(), loaded.file.model.clone());
    // Both strategies' deployments are checked (size, cost) before either is solved.
    for strategy in [Strategy::Sequential, Strategy::Together] {
        let d = build(&robot, &target, strategy, steps, samples);
        check_deployment(&robot, &d, &model, &o)?;
    }
    let goal = target.clone();
    let planned = crate::interrupt::run(py, move |_| {
        let p = plan(&robot, &goal, steps, samples, &model, &o).map_err(|e| Failure::from(&e))?;
        let source = Source {
            robot,
            deployment: p.deployment.clone(),
            model,
            options: o,
        };
        Ok((p, source))
    })
    .map_err(|e| crate::solve::labelled(py, e, &loaded.label))?;
    let (planned, source) = planned;
    report(py, loaded, &target, planned, source)
}

/// Registers `plan`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_file, m)?)?;
    Ok(())
}
