//! `cannula.optimize(loaded, knots=None, budget=None, seed=None, steps=None, samples=None)`:
//! the least-E deployment to the file's `[configuration]` that `cannula optimize FILE --json`
//! finds, under the file's model, with the settings of its `[optimize]` table overridden by the
//! keywords as by the flags; a dict with the keys of that JSON (without `seconds`), its
//! `deployment` a Deployment, plus the deployment's `analysis` (an FtlResult). The same library
//! call (`optimize_with`) with the same settings and options: the same numbers, bit for bit.

use cannula::study::optimize::{optimize_with, OptimizeSettings, Optimized, Origin};
use cannula::study::plan::{build, Strategy};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Failure;
use crate::ftl::{check_deployment, PyDeployment, PyFtlResult, Source};
use crate::io::PyInput;
use crate::plan::target;

/// The stable identifier of where the deployment comes from (`origin` of the JSON).
fn origin_id(o: Origin) -> &'static str {
    match o {
        Origin::Search => "search",
        Origin::Together => "together",
        Origin::Plan => "plan",
    }
}

/// A count keyword that must not be negative (the library checks its range).
fn non_negative(key: &str, x: Option<i64>) -> Result<Option<usize>, Failure> {
    match x {
        None => Ok(None),
        Some(v) => usize::try_from(v)
            .map(Some)
            .map_err(|_| Failure::input(key, format!("must be a non-negative integer, got {v}"))),
    }
}

/// The seed: a non-negative integer of at most 64 bits.
fn seed(x: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    let Some(x) = x else { return Ok(None) };
    match x.extract::<u64>() {
        Ok(v) => Ok(Some(v)),
        Err(e) => match x.extract::<i64>() {
            Ok(v) if v < 0 => Err(Failure::input(
                "seed",
                format!("must be a non-negative integer, got {v}"),
            )
            .into()),
            _ => Err(e),
        },
    }
}

/// The settings: the defaults, then the file's `[optimize]`, then the keywords; an error names
/// a bad keyword.
fn settings(
    loaded: &PyInput,
    counts: [(&str, Option<i64>); 4],
    seed: Option<u64>,
) -> Result<OptimizeSettings, Failure> {
    let mut s = loaded.file.optimize.clone().unwrap_or_default();
    let [knots, budget, steps, samples] = counts.map(|(key, x)| non_negative(key, x));
    s.knots = knots?.unwrap_or(s.knots);
    s.budget = budget?.unwrap_or(s.budget);
    s.seed = seed.unwrap_or(s.seed);
    s.steps = steps?.unwrap_or(s.steps);
    s.samples = samples?.unwrap_or(s.samples);
    // The file's [optimize] was checked when it was read: what fails now is a keyword's.
    s.validate(&loaded.file.robot)
        .map_err(|e| Failure::input(e.key.as_str(), &e.problem))?;
    Ok(s)
}

/// The dict of `cannula optimize --json` (without `seconds`; `output` None), with
/// `deployment` a Deployment and the deployment's `analysis`.
fn report<'py>(
    py: Python<'py>,
    r: Optimized,
    s: &OptimizeSettings,
    source: Source,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ftl_error", r.ftl_error)?;
    let baseline = PyDict::new(py);
    baseline.set_item("together", r.baseline.together)?;
    baseline.set_item("plan", r.baseline.plan)?;
    baseline.set_item("together_excluded", r.baseline.together_excluded.as_deref())?;
    baseline.set_item("plan_excluded", r.baseline.plan_excluded.as_deref())?;
    d.set_item("baseline", baseline)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item(
        "deployment",
        PyDeployment {
            inner: r.deployment.clone(),
        },
    )?;
    d.set_item("origin", origin_id(r.origin))?;
    d.set_item("coarse_evaluations", r.coarse_evaluations)?;
    d.set_item("infeasible", r.infeasible)?;
    d.set_item("knots", s.knots)?;
    d.set_item("seed", s.seed)?;
    d.set_item("output", py.None())?;
    d.set_item("analysis", PyFtlResult::new(r.report, source))?;
    Ok(d)
}

/// The deployment to the file's ``[configuration]`` (the target) with the least
/// follow-the-leader error E that the search finds, never worse than the two baselines (all
/// tubes together, and ``cannula.plan``), under the file's model (its ``[loads]`` or
/// ``[friction]``), as
/// ``cannula optimize FILE --json`` gives it. The file's ``[deployment]``, if any, gives the
/// start (its first waypoint). ``knots`` (interior waypoints K), ``budget`` (E evaluations),
/// ``seed``, ``steps`` and ``samples`` override the file's ``[optimize]`` (defaults 3, 3000, 0,
/// 200, 1000) as the flags do; solver options as keywords (see ``Robot.solve``).
///
/// Returns a dict with the keys of ``cannula optimize --json`` but ``seconds``:
/// ``ftl_error`` (m), ``baseline`` {``together``, ``plan``} (m, None where one failed;
/// ``together_excluded``, ``plan_excluded``: None, or why that baseline is no candidate),
/// ``evaluations``, ``deployment`` (a Deployment), ``origin`` (``"search"``, ``"together"``
/// or ``"plan"``), ``coarse_evaluations``, ``infeasible``, ``knots``, ``seed``, ``output``
/// (None), and ``analysis`` (the deployment's FtlResult). Deterministic for a seed (and a
/// number of cores). InputError for a bad keyword or no ``[configuration]``, SolveError when
/// nothing feasible is found. Releases the GIL; Ctrl-C interrupts it (the search stops after
/// its current generation).
#[pyfunction(name = "optimize")]
#[pyo3(signature = (loaded, knots=None, budget=None, seed=None, steps=None, samples=None, **options))]
#[allow(clippy::too_many_arguments)]
fn optimize_file<'py>(
    py: Python<'py>,
    loaded: &PyInput,
    knots: Option<i64>,
    budget: Option<i64>,
    seed: Option<&Bound<'py, PyAny>>,
    steps: Option<i64>,
    samples: Option<i64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = crate::args::options(options)?;
    let target = target(loaded, "optimize")?;
    let seed = self::seed(seed)?;
    let counts = [
        ("knots", knots),
        ("budget", budget),
        ("steps", steps),
        ("samples", samples),
    ];
    let s = settings(loaded, counts, seed)?;
    // The search's CMA-ES keeps a few n × n matrices of its n ≤ 2N(K + 1) variables: a
    // `knots` no memory holds is refused here, not by an allocation failure (an abort).
    let vars = (2 * loaded.robot.len()).saturating_mul(s.knots.saturating_add(1));
    crate::args::ensure_memory("knots", vars.saturating_mul(vars), 4 * 8)?;
    let (robot, model) = (loaded.robot.clone(), loaded.file.model.clone());
    // The full-resolution runs (the baselines, the search's result) are checked for size and
    // cost before the search starts.
    let together = build(&robot, &target, Strategy::Together, s.steps, s.samples);
    check_deployment(&robot, &together, &model, &o)?;
    let start = loaded
        .file
        .deployment
        .as_ref()
        .map(|d| d.waypoints[0].configuration.clone());
    let settings = s.clone();
    let result = crate::interrupt::run(py, move |cancel| {
        let progress = |_: &cannula::study::optimize::Progress| cancel.check();
        let r = optimize_with(
            &robot,
            &target,
            start.as_ref(),
            &settings,
            &model,
            &o,
            &progress,
        )
        .map_err(|e| Failure::from(&e))?;
        let source = Source {
            robot,
            deployment: r.deployment.clone(),
            model,
            options: o,
        };
        Ok((r, source))
    })
    .map_err(|e| crate::solve::labelled(py, e, &loaded.label))?;
    let (r, source) = result;
    report(py, r, &s, source)
}

/// Registers `optimize`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(optimize_file, m)?)?;
    Ok(())
}
