//! Why an input or task file could not be loaded: [`InputError`], naming the file, the key
//! and the problem.

use thiserror::Error;

use crate::io::format::Format;
use crate::model::ModelError;

/// Why an input file could not be loaded. The `Display` of every variant starts with the
/// file's label, then names the key (or the line and column) and the problem.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Read {
        /// The file's label.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML or JSON.
    #[error("{file}: {}{format} syntax error: {message}", position(*.line, *.column))]
    Syntax {
        /// The file's label.
        file: String,
        /// The syntax the file was read as.
        format: Format,
        /// 1-based line of the error, when known.
        line: Option<usize>,
        /// 1-based column (in characters) of the error, when known.
        column: Option<usize>,
        /// The parser's description of the problem.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type or has a bad value.
    #[error("{file}: {}{problem}", key_prefix(key))]
    Invalid {
        /// The file's label.
        file: String,
        /// Path of the key, e.g. `tubes[2].curvature` (tubes numbered from 1); empty for the
        /// top level of the file.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// The values are well-formed but the model rejects them (names its own key).
    #[error("{file}: {source}")]
    Model {
        /// The file's label.
        file: String,
        /// The model's error.
        #[source]
        source: ModelError,
    },
    /// A design task file (it has `[[catalog]]`) was given where a robot input file is
    /// expected; it is read by `load_task`.
    #[error("{file}: this is a design task ([[catalog]], [target]), not a robot input file")]
    DesignTask {
        /// The file's label.
        file: String,
    },
}

fn position(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: "),
        (Some(l), None) => format!("line {l}: "),
        _ => String::new(),
    }
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("{key}: ")
    }
}

impl InputError {
    /// The file's label.
    pub fn file(&self) -> &str {
        match self {
            InputError::Read { file, .. }
            | InputError::Syntax { file, .. }
            | InputError::Invalid { file, .. }
            | InputError::Model { file, .. }
            | InputError::DesignTask { file } => file,
        }
    }
}
