//! The two exceptions of the package and the conversion of every library error into one of
//! them. Messages are the library's own (the CLI prints the same text after `error: `).
//!
//! - `cannula.InputError` (a `ValueError`): bad input. `key` is the offending key (`""`
//!   when the problem is not one key's), `file` the file's label when it came from a file.
//! - `cannula.SolveError` (a `RuntimeError`): the solver did not converge. `residual` (rad),
//!   `iterations`, `bifurcation_parameter` (or None), and for deployments `step` and `t`, for
//!   `solve_many` `row`.
//!
//! A panic inside the library would be a bug; [`guard`] turns one into a `RuntimeError`
//! instead of letting it reach Python. Inputs are validated before any library call, so that
//! no known input reaches it.

use std::panic::{catch_unwind, AssertUnwindSafe};

use cannula::analysis::stability::StabilityError;
use cannula::ftl::DeploymentError;
use cannula::io::InputError as FileError;
use cannula::study::optimize::OptimizeError;
use cannula::study::sweep::{EvaluateError, SweepError};
use cannula::{ModelError, SolveError as LibSolveError};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    cannula,
    InputError,
    PyValueError,
    "Bad input: the message names the key (and the file, when it came from one) and the problem.\n\n\
     Attributes: ``key`` (str, ``\"\"`` when not one key's), ``file`` (str or None)."
);
pyo3::create_exception!(
    cannula,
    SolveError,
    PyRuntimeError,
    "The solver did not converge; the message gives the residual.\n\n\
     Attributes: ``residual`` (rad), ``iterations``, ``bifurcation_parameter`` (float or None), \
     and where they apply ``step`` and ``t`` (deployments) or ``row`` (``solve_many``)."
);

/// What went wrong, before it becomes a Python exception (built without the GIL).
#[derive(Debug, Clone)]
pub enum Failure {
    /// Bad input: message, key, file label.
    Input {
        /// The whole message.
        message: String,
        /// The offending key, `""` if none.
        key: String,
        /// The file's label, if the input came from a file.
        file: Option<String>,
    },
    /// No convergence.
    Solve {
        /// The whole message.
        message: String,
        /// Largest base-angle residual reached (rad).
        residual: f64,
        /// Newton iterations taken.
        iterations: usize,
        /// λ of eq. 13 for two tubes.
        lambda: Option<f64>,
        /// Extra attributes (`step`, `t`, `row`).
        extra: Vec<(&'static str, f64)>,
    },
    /// A result too large for this machine's memory (raised as `MemoryError`).
    Memory(String),
    /// A panic caught by [`guard`] (a bug).
    Internal(String),
}

impl Failure {
    /// Bad input naming `key`.
    pub fn input(key: impl Into<String>, problem: impl AsRef<str>) -> Self {
        let key = key.into();
        let message = if key.is_empty() {
            problem.as_ref().to_owned()
        } else {
            format!("{key}: {}", problem.as_ref())
        };
        Failure::Input {
            message,
            key,
            file: None,
        }
    }

    /// Bad input naming `key`, with a whole `message` (that names the key itself).
    pub fn input_message(key: impl Into<String>, message: impl Into<String>) -> Self {
        Failure::Input {
            message: message.into(),
            key: key.into(),
            file: None,
        }
    }

    /// The same failure with its message replaced by `message`.
    pub fn with_message(self, message: String) -> Self {
        match self {
            Failure::Input { key, file, .. } => Failure::Input { message, key, file },
            Failure::Solve {
                residual,
                iterations,
                lambda,
                extra,
                ..
            } => Failure::Solve {
                message,
                residual,
                iterations,
                lambda,
                extra,
            },
            Failure::Memory(_) => Failure::Memory(message),
            Failure::Internal(_) => Failure::Internal(message),
        }
    }

    /// Puts `prefix` (e.g. `row 17: `) before the message and adds an attribute.
    pub fn within(self, prefix: &str, attr: Option<(&'static str, f64)>) -> Self {
        match self {
            Failure::Input { message, key, file } => Failure::Input {
                message: format!("{prefix}{message}"),
                key,
                file,
            },
            Failure::Solve {
                message,
                residual,
                iterations,
                lambda,
                mut extra,
            } => {
                extra.extend(attr);
                Failure::Solve {
                    message: format!("{prefix}{message}"),
                    residual,
                    iterations,
                    lambda,
                    extra,
                }
            }
            Failure::Memory(m) => Failure::Memory(format!("{prefix}{m}")),
            Failure::Internal(m) => Failure::Internal(format!("{prefix}{m}")),
        }
    }

    /// The Python exception.
    pub fn into_pyerr(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::Input { message, key, file } => {
                let err = InputError::new_err(message);
                let v = err.value(py);
                let _ = v.setattr("key", key);
                let _ = v.setattr("file", file);
                err
            }
            Failure::Solve {
                message,
                residual,
                iterations,
                lambda,
                extra,
            } => {
                let err = SolveError::new_err(message);
                let v = err.value(py);
                let _ = v.setattr("residual", residual);
                let _ = v.setattr("iterations", iterations);
                let _ = v.setattr("bifurcation_parameter", lambda);
                for (name, value) in extra {
                    if name == "t" {
                        let _ = v.setattr(name, value);
                    } else {
                        let _ = v.setattr(name, value as usize);
                    }
                }
                err
            }
            Failure::Memory(m) => PyMemoryError::new_err(m),
            Failure::Internal(m) => PyRuntimeError::new_err(format!(
                "internal error in cannula (a bug, please report it): {m}"
            )),
        }
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        Python::attach(|py| f.into_pyerr(py))
    }
}

/// The key a model error names (its message starts with it).
fn model_key(e: &ModelError) -> String {
    match e {
        ModelError::NoTubes => "tubes".into(),
        ModelError::Tube { index, key, .. } => format!("tubes[{}].{key}", index + 1),
        ModelError::CannotNest { inner, .. } => format!("tubes[{}].outer_diameter", inner + 1),
        ModelError::JointCount { key, .. } | ModelError::Deployment { key, .. } => key.clone(),
        ModelError::JointValue { key, index, .. } => format!("{key}[{}]", index + 1),
        ModelError::Friction { key, .. } => key.clone(),
        ModelError::TooManyTubes { .. } => "tubes".into(),
        ModelError::LoadTooLarge { key, .. } => key.clone(),
        _ => String::new(),
    }
}

impl From<&ModelError> for Failure {
    fn from(e: &ModelError) -> Self {
        Failure::Input {
            message: e.to_string(),
            key: model_key(e),
            file: None,
        }
    }
}

impl From<&LibSolveError> for Failure {
    fn from(e: &LibSolveError) -> Self {
        match e {
            LibSolveError::Model(m) => m.into(),
            LibSolveError::Options { option, problem } => Failure::input(*option, problem),
            LibSolveError::NotConverged {
                iterations,
                residual,
                lambda,
            } => Failure::Solve {
                message: e.to_string(),
                residual: *residual,
                iterations: *iterations,
                lambda: *lambda,
                extra: Vec::new(),
            },
            // The message starts with the key (`tubes[i].key: ...`).
            LibSolveError::TooMuchWork { .. } => Failure::input("", e.to_string()),
            // Refused before any work, as TooMuchWork: the key is the load's.
            LibSolveError::LoadTooMuchWork { key, .. } => {
                Failure::input_message(key.as_str(), e.to_string())
            }
            LibSolveError::LoadNotConverged {
                iterations,
                residual,
                ..
            }
            | LibSolveError::LoadRampStopped {
                iterations,
                residual,
                ..
            } => Failure::Solve {
                message: e.to_string(),
                residual: *residual,
                iterations: *iterations,
                lambda: None,
                extra: Vec::new(),
            },
            _ => other_solve_failure(e),
        }
    }
}

/// A failure of the solver that has no fields of its own to report (a variant added later,
/// e.g. the loaded model's): its message, without residual or iteration count.
fn other_solve_failure(e: &dyn std::fmt::Display) -> Failure {
    Failure::Solve {
        message: e.to_string(),
        residual: f64::NAN,
        iterations: 0,
        lambda: None,
        extra: Vec::new(),
    }
}

impl From<&DeploymentError> for Failure {
    fn from(e: &DeploymentError) -> Self {
        match e {
            DeploymentError::Model(m) => m.into(),
            DeploymentError::Step {
                step, t, source, ..
            } => match Failure::from(source) {
                Failure::Solve {
                    residual,
                    iterations,
                    lambda,
                    ..
                } => Failure::Solve {
                    message: e.to_string(),
                    residual,
                    iterations,
                    lambda,
                    extra: vec![("step", *step as f64), ("t", *t)],
                },
                // Bad input at a step (a bound of its configuration): the CLI's message, with
                // the step, and the key of the source.
                other => other.with_message(e.to_string()),
            },
            _ => other_solve_failure(e),
        }
    }
}

impl From<&FileError> for Failure {
    fn from(e: &FileError) -> Self {
        let key = match e {
            FileError::Invalid { key, .. } => key.clone(),
            FileError::Model { source, .. } => model_key(source),
            FileError::Read { .. } | FileError::Syntax { .. } => String::new(),
            _ => String::new(),
        };
        Failure::Input {
            message: e.to_string(),
            key,
            file: Some(e.file().to_owned()),
        }
    }
}

impl From<&StabilityError> for Failure {
    /// A point that does not converge is a SolveError; a request the analysis cannot answer
    /// (tubes retracted, another model than the torsion model: the loads) is bad input, named
    /// `loads` for the model.
    fn from(e: &StabilityError) -> Self {
        match e {
            StabilityError::Solve(source) => source.into(),
            StabilityError::Model { .. } => Failure::input_message("loads", e.to_string()),
            _ => Failure::input("", e.to_string()),
        }
    }
}

impl From<&OptimizeError> for Failure {
    /// A bad setting names its keyword (`knots`, `budget`, …); no feasible deployment is a
    /// SolveError.
    fn from(e: &OptimizeError) -> Self {
        match e {
            OptimizeError::Setting(s) => Failure::input(s.key.as_str(), &s.problem),
            OptimizeError::Model(m) => m.into(),
            _ => other_solve_failure(e),
        }
    }
}

impl From<&SweepError> for Failure {
    /// A path that does not fit the file or a value that makes it invalid is bad input
    /// (named by the path); a variant that cannot be solved is a SolveError with the solver's
    /// numbers. The message is the library's, starting with the path.
    fn from(e: &SweepError) -> Self {
        match e {
            SweepError::Path { path, .. } | SweepError::Invalid { path, .. } => {
                Failure::input_message(path, e.to_string())
            }
            SweepError::Evaluate { source, .. } => {
                let inner = match source.as_ref() {
                    EvaluateError::Solve(s) => Failure::from(s),
                    EvaluateError::Deployment(d) => Failure::from(d),
                    other => Failure::input("", other.to_string()),
                };
                inner.with_message(e.to_string())
            }
            _ => other_solve_failure(e),
        }
    }
}

/// Runs `f`, turning a panic (a bug: inputs are validated first) into [`Failure::Internal`].
pub fn guard<T>(f: impl FnOnce() -> Result<T, Failure>) -> Result<T, Failure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let m = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".to_owned());
            Err(Failure::Internal(m))
        }
    }
}

/// Registers the exceptions in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    Ok(())
}
