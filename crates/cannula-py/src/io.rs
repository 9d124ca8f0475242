//! Input files: `cannula.load(path)` and `cannula.loads(text)` → `Input` (robot,
//! configuration, deployment), read and checked by the library's own reader, so every
//! error is the CLI's message (file, key, problem). An `Input` pickles as the library's
//! TOML text of it, which reads back exactly.

use std::path::PathBuf;
use std::sync::Arc;

use cannula::io::{self as input, to_toml_string, Format, InputFile};
use cannula::Robot;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::Failure;
use crate::friction::{friction_of, PyFriction};
use crate::ftl::PyDeployment;
use crate::loads::{loads_of, PyLoads};
use crate::model::{PyConfiguration, PyRobot};

/// The contents of an input file (docs/python.md, "Input files"): ``robot``,
/// ``configuration`` (or None) and ``deployment`` (or None); ``label`` is the file's name as
/// given, which starts every error message about it.
#[pyclass(module = "cannula", name = "Input", frozen)]
pub struct PyInput {
    pub file: InputFile,
    pub robot: Arc<Robot>,
    pub label: String,
}

impl PyInput {
    fn of(file: InputFile, label: String) -> Self {
        PyInput {
            robot: Arc::new(file.robot.clone()),
            file,
            label,
        }
    }
}

#[pymethods]
impl PyInput {
    /// The tubes.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: Arc::clone(&self.robot),
        }
    }
    /// The ``[configuration]`` table, or None.
    #[getter]
    fn configuration(&self) -> Option<PyConfiguration> {
        self.file
            .configuration
            .clone()
            .map(|inner| PyConfiguration { inner })
    }
    /// The ``[deployment]`` table, or None.
    #[getter]
    fn deployment(&self) -> Option<PyDeployment> {
        self.file
            .deployment
            .clone()
            .map(|inner| PyDeployment { inner })
    }
    /// The file's ``[loads]`` (a Loads), or None: the model every call on this Input uses.
    #[getter]
    fn loads(&self) -> Option<PyLoads> {
        loads_of(&self.file.model)
    }
    /// The file's ``[friction]`` (a Friction), or None (no table, or both bounds zero): the
    /// model every call on this Input uses.
    #[getter]
    fn friction(&self) -> Option<PyFriction> {
        friction_of(&self.file.model)
    }
    /// The file's label (its path as given).
    #[getter]
    fn label(&self) -> String {
        self.label.clone()
    }

    /// The TOML input file of these contents (the library's writer; reads back exactly),
    /// its ``[loads]`` or ``[friction]`` included.
    fn to_toml(&self) -> String {
        let mut text = to_toml_string(
            &self.file.robot,
            self.file.configuration.as_ref(),
            self.file.deployment.as_ref(),
        );
        text.push_str(&input::model_to_toml_string(&self.file.model));
        text
    }

    fn __repr__(&self) -> String {
        format!(
            "Input(label={:?}, tubes={}, configuration={}, deployment={})",
            self.label,
            self.file.robot.len(),
            if self.file.configuration.is_some() {
                "yes"
            } else {
                "None"
            },
            if self.file.deployment.is_some() {
                "yes"
            } else {
                "None"
            },
        )
    }

    /// Pickles as the TOML text and the label.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let restore = py.import("cannula._cannula")?.getattr("loads")?;
        let args = (me.to_toml(), "toml", me.label.clone()).into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }
}

impl PyInput {
    /// The error for a table `key` that the file lacks and a call needs: `text` says what it
    /// holds and which command needs it, as the CLI's message does.
    pub fn missing(&self, key: &str, text: &str) -> Failure {
        Failure::Input {
            message: format!("{}: {key}: {text}", self.label),
            key: key.into(),
            file: Some(self.label.clone()),
        }
    }
}

/// Reads and checks an input file (TOML, or JSON with the same structure; the format follows
/// the extension ``.toml``/``.json``, else the content). Raises InputError with the CLI's
/// message (file, key, problem) for a missing file, a syntax error or a bad value.
#[pyfunction]
fn load(path: PathBuf) -> PyResult<PyInput> {
    let label = path.display().to_string();
    let file = input::load(&path).map_err(|e| Failure::from(&e))?;
    Ok(PyInput::of(file, label))
}

/// Parses the text of an input file. ``format`` is ``"toml"``, ``"json"`` or None (JSON if
/// the text starts with ``{``); ``label`` starts every error message.
#[pyfunction]
#[pyo3(signature = (text, format=None, label="<string>"))]
fn loads(text: &str, format: Option<&str>, label: &str) -> PyResult<PyInput> {
    let format = match format.map(str::to_ascii_lowercase).as_deref() {
        None => Format::guess(text),
        Some("toml") => Format::Toml,
        Some("json") => Format::Json,
        Some(other) => {
            return Err(Failure::input(
                "format",
                format!("must be \"toml\", \"json\" or None, got {other:?}"),
            )
            .into())
        }
    };
    let file = input::parse_str(text, format, label).map_err(|e| Failure::from(&e))?;
    Ok(PyInput::of(file, label.to_owned()))
}

/// Registers the Input class and the functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyInput>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    Ok(())
}
