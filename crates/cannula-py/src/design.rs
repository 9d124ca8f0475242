//! Design tasks: `cannula.load_task(path)` → `Task` (read and checked by the library's own
//! reader: the CLI's messages) and `cannula.design(task, top=5)`, the designs that
//! `cannula design TASK --json` returns, as a dict with the keys of that JSON; each candidate
//! also carries its `robot` and `deployment`, and the dict the best design's `analysis`. The
//! same library call with the same options: the same numbers, bit for bit.

use std::path::PathBuf;
use std::sync::Arc;

use cannula::io::{load_task as read_task, parse_task_str, Format};
use cannula::study::design::{design, BandCheck, Design, DesignReport, DesignTask};
use cannula::{Model, SolverOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::args::{array1, count};
use crate::errors::Failure;
use crate::friction::PyFriction;
use crate::ftl::{PyDeployment, PyFtlResult, Source};
use crate::model::{PyRobot, PyTube};

/// Designs returned when `top` is not given (the CLI's default).
pub const DEFAULT_TOP: i64 = 5;

/// A design task (docs/design.md): a ``[[catalog]]`` of named tubes, a ``[target]``, optional
/// ``[[obstacles]]``, ``[lumen]`` and ``[design]`` options; read by ``cannula.load_task``.
/// Pickles as its text.
#[pyclass(module = "cannula", name = "Task", frozen)]
pub struct PyTask {
    task: Arc<DesignTask>,
    label: String,
    text: String,
    format: Format,
}

impl PyTask {
    fn parse(text: String, format: Format, label: String) -> Result<Self, Failure> {
        let task = parse_task_str(&text, format, &label).map_err(|e| Failure::from(&e))?;
        Ok(PyTask {
            task: Arc::new(task),
            label,
            text,
            format,
        })
    }
}

/// A point as a (3,) array.
fn point<'py>(py: Python<'py>, p: &nalgebra::Vector3<f64>) -> Bound<'py, numpy::PyArray1<f64>> {
    array1(py, &[p.x, p.y, p.z])
}

#[pymethods]
impl PyTask {
    /// The task's label (its path as given), which starts every message about it.
    #[getter]
    fn label(&self) -> String {
        self.label.clone()
    }
    /// The catalog tubes, in file order (a new list of Tube).
    #[getter]
    fn catalog<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let tubes: Vec<PyTube> = self
            .task
            .catalog
            .iter()
            .map(|t| PyTube { inner: t.clone() })
            .collect();
        PyList::new(py, tubes)
    }
    /// The ``[target]``: a dict with ``point`` (3,) (m), ``tolerance`` (m), ``direction``
    /// ((3,), normalised, or None) and ``direction_tolerance`` (rad).
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.task.target;
        let d = PyDict::new(py);
        d.set_item("point", point(py, &t.point))?;
        d.set_item("tolerance", t.tolerance)?;
        d.set_item("direction", t.direction.as_ref().map(|v| point(py, v)))?;
        d.set_item("direction_tolerance", t.direction_tolerance)?;
        Ok(d)
    }
    /// The ``[design]`` options: a dict with ``clearance`` (m), ``max_tubes``,
    /// ``stability_margin``, ``steps`` and ``samples`` (of each design's deployment).
    #[getter]
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = &self.task.design;
        let d = PyDict::new(py);
        d.set_item("clearance", o.clearance)?;
        d.set_item("max_tubes", o.max_tubes)?;
        d.set_item("stability_margin", o.stability_margin)?;
        d.set_item("steps", o.steps)?;
        d.set_item("samples", o.samples)?;
        Ok(d)
    }

    /// The task's ``[friction]`` (a Friction), or None without the table or with all-zero
    /// friction: designs must then keep their clearance over the band of reachable shapes
    /// (docs/design.md, "Under friction").
    #[getter]
    fn friction(&self) -> Option<PyFriction> {
        let f = self.task.friction;
        (!f.is_zero()).then_some(PyFriction { inner: f })
    }

    fn __repr__(&self) -> String {
        format!(
            "Task(label={:?}, catalog=<{} tubes>, obstacles={}, lumen={})",
            self.label,
            self.task.catalog.len(),
            self.task.obstacles.len(),
            if self.task.lumen.is_some() {
                "yes"
            } else {
                "None"
            }
        )
    }

    /// Pickles as the task's text, format and label (read again on unpickling: exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let format = match me.format {
            Format::Json => "json",
            _ => "toml",
        };
        let restore = py.import("cannula._cannula")?.getattr("_task_from_text")?;
        let args = (me.text.clone(), format, me.label.clone()).into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }
}

/// Unpickles a Task from its text.
#[pyfunction]
fn _task_from_text(text: String, format: &str, label: String) -> PyResult<PyTask> {
    let format = if format == "json" {
        Format::Json
    } else {
        Format::Toml
    };
    Ok(PyTask::parse(text, format, label)?)
}

/// Reads and checks a design task file (TOML, or JSON with the same structure), as
/// ``cannula design`` does: InputError with the CLI's message (file, key, problem).
#[pyfunction]
fn load_task(path: PathBuf) -> PyResult<PyTask> {
    let label = path.display().to_string();
    // The library's reader gives the messages; the text is kept for pickling.
    read_task(&path).map_err(|e| Failure::from(&e))?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Failure::input("", format!("{label}: cannot read the file again: {e}")))?;
    let format = Format::from_path(&path).unwrap_or_else(|| Format::guess(&text));
    Ok(PyTask::parse(text, format, label)?)
}

/// One candidate of the JSON, with its `robot` and `deployment`.
fn candidate<'py>(py: Python<'py>, task: &DesignTask, d: &Design) -> PyResult<Bound<'py, PyDict>> {
    let c = PyDict::new(py);
    c.set_item("tubes", d.names.clone())?;
    c.set_item("tip_error", d.tip_error)?;
    c.set_item("direction_error", d.direction_error)?;
    c.set_item("clearance", d.clearance.map(|x| x.value))?;
    c.set_item("bifurcation_parameter", d.bifurcation_parameter)?;
    let config = PyDict::new(py);
    config.set_item("extension", array1(py, &d.extension))?;
    config.set_item("rotation", array1(py, &d.rotation))?;
    c.set_item("configuration", config)?;
    c.set_item("ftl_error", d.checked.as_ref().map(|x| x.0))?;
    c.set_item(
        "friction_band",
        d.band.as_ref().map(|b| band(py, b)).transpose()?,
    )?;
    let robot = d.robot(task).map_err(|e| Failure::from(&e))?;
    c.set_item("robot", PyRobot::of(robot))?;
    c.set_item(
        "deployment",
        PyDeployment {
            inner: d.deployment(task.design.steps, task.design.samples),
        },
    )?;
    Ok(c)
}

/// A design's `friction_band` under friction, as in `cannula design --json`.
fn band<'py>(py: Python<'py>, b: &BandCheck) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("clearance", b.clearance.map(|c| c.value))?;
    d.set_item("clearance_t", b.clearance_t)?;
    let tips = PyDict::new(py);
    tips.set_item("low", b.tip_error[0])?;
    tips.set_item("high", b.tip_error[1])?;
    d.set_item("tip_error", tips)?;
    d.set_item("steps", b.steps)?;
    Ok(d)
}

/// The dict of `cannula design --json`, plus the best design's `analysis`.
fn report<'py>(
    py: Python<'py>,
    task: &DesignTask,
    r: DesignReport,
    options: SolverOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let candidates = PyList::empty(py);
    for c in &r.designs {
        candidates.append(candidate(py, task, c)?)?;
    }
    d.set_item("candidates", candidates)?;
    d.set_item("tube_sets", r.sets)?;
    d.set_item("target", point(py, &task.target.point))?;
    let best = &r.designs[0];
    let source = Source {
        robot: Arc::new(best.robot(task).map_err(|e| Failure::from(&e))?),
        deployment: best.deployment(task.design.steps, task.design.samples),
        model: Model::Torsion,
        options,
    };
    d.set_item("analysis", PyFtlResult::new(r.best, source))?;
    Ok(d)
}

/// Chooses catalog tubes, stop lengths and a rotation that put the tip on the task's target
/// with a deployment that follows the leader exactly, as ``cannula design TASK --json`` does
/// (``top`` designs at most, each checked by the mechanics; solver options as keywords).
///
/// Returns a dict with the keys of ``cannula design --json``: ``candidates`` (best first)
/// [{``tubes`` (names, innermost first), ``tip_error`` (m), ``direction_error`` (rad or None),
/// ``clearance`` (m or None), ``bifurcation_parameter``, ``configuration`` {``extension``,
/// ``rotation``} (arrays), ``ftl_error``, and ``robot`` (a Robot) and ``deployment`` (a
/// Deployment): the input file ``-o`` writes, and ``friction_band`` (None, or under the
/// task's ``[friction]`` a dict: ``clearance`` (m or None), ``clearance_t``, ``tip_error``
/// {``low``, ``high``} (m), ``steps``)}], ``tube_sets``, ``target`` (3,), and
/// ``analysis`` (the best design's FtlResult). InputError when no design is feasible (the
/// nearest miss in the message, as the CLI's). Releases the GIL; Ctrl-C raises
/// KeyboardInterrupt at once (the search finishes on its thread and is dropped).
#[pyfunction(name = "design")]
#[pyo3(signature = (task, top=DEFAULT_TOP, **options))]
fn design_task<'py>(
    py: Python<'py>,
    task: &PyTask,
    top: i64,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = crate::args::options(options)?;
    let top = count("top", top, 1)?;
    let t = Arc::clone(&task.task);
    let label = task.label.clone();
    let opts = o.clone();
    let r = crate::interrupt::run(py, move |_| {
        design(&t, top, &opts).map_err(|e| Failure::Input {
            message: format!("{label}: {e}"),
            key: String::new(),
            file: Some(label),
        })
    })?;
    report(py, &task.task, r, o)
}

/// Registers the Task class and the functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTask>()?;
    m.add_function(wrap_pyfunction!(load_task, m)?)?;
    m.add_function(wrap_pyfunction!(design_task, m)?)?;
    m.add_function(wrap_pyfunction!(_task_from_text, m)?)?;
    Ok(())
}
