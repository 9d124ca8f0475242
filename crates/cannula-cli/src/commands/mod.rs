//! The subcommands, one module each. A command's `run` returns the whole text for standard
//! output; `main` prints it only if the command succeeded.

pub mod ftl;
pub mod plan;
pub mod reproduce;
pub mod solve;
pub mod sweep;

use std::path::Path;

use cannula::input::{self, InputFile};

use crate::error::CliError;

/// Loads and validates an input file; errors name the file, the key and the problem.
pub fn load_input(path: &Path) -> Result<InputFile, CliError> {
    Ok(input::load(path)?)
}

/// How a file's tube `index` (0-based) is called in messages: `tube 2 (outer)`.
pub fn tube_label(file: &InputFile, index: usize) -> String {
    match &file.robot.tubes()[index].name {
        Some(name) => format!("tube {} ({name})", index + 1),
        None => format!("tube {}", index + 1),
    }
}
