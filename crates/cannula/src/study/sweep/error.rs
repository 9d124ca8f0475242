//! Why a sweep could not be set up, or one of its variants evaluated.

use thiserror::Error;

use crate::analysis::ftl::DeploymentError;
use crate::mechanics::SolveError;

/// Why a sweep could not be set up or run. Every message starts with the path.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The path is not one of the accepted forms, or does not fit the file.
    #[error("{path}: {problem}")]
    Path {
        /// The path as given.
        path: String,
        /// What is wrong (for an unknown path, with the valid forms).
        problem: String,
    },
    /// The value makes the file invalid.
    #[error("{path} = {value}: {problem}")]
    Invalid {
        /// The path.
        path: String,
        /// The value.
        value: f64,
        /// The validation error (naming its own key).
        problem: String,
    },
    /// Solving the variant failed.
    #[error("{path} = {value}: {source}")]
    Evaluate {
        /// The path.
        path: String,
        /// The value.
        value: f64,
        /// The solver's or the deployment's error (boxed: it is large, and rare).
        #[source]
        source: Box<EvaluateError>,
    },
}

/// Why one variant could not be evaluated.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EvaluateError {
    /// The measure needs a table the file does not have (`"deployment"` or `"configuration"`).
    #[error("the file has no [{0}] table")]
    MissingTable(&'static str),
    /// The configuration could not be solved.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The deployment could not be solved.
    #[error(transparent)]
    Deployment(#[from] DeploymentError),
}

/// The problem of a path or measure that needs a table the file does not have (the words of
/// [`EvaluateError::MissingTable`]).
pub(super) fn missing_table(table: &str) -> String {
    format!("the file has no [{table}] table")
}
