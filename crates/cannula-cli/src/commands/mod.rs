//! The subcommands, one module each. A command's `run` returns the whole text for standard
//! output; `main` prints it only if the command succeeded.

pub mod branches;
pub mod design;
pub mod ftl;
pub mod optimize;
pub mod plan;
pub mod reproduce;
pub mod solve;
mod solve_loads;
pub mod stability;
pub mod sweep;
pub mod tube_from_shape;
pub mod view;

use std::path::Path;

use cannula::io::{self, InputFile};
use cannula::SolverOptions;
use clap::Args;

use crate::error::CliError;

/// Loads and validates an input file; errors name the file, the key and the problem.
pub fn load_input(path: &Path) -> Result<InputFile, CliError> {
    Ok(io::load(path)?)
}

/// How a file's tube `index` (0-based) is called in messages: `tube 2 (outer)`.
pub fn tube_label(file: &InputFile, index: usize) -> String {
    match &file.robot.tubes()[index].name {
        Some(name) => format!("tube {} ({name})", index + 1),
        None => format!("tube {}", index + 1),
    }
}

/// Solver flags shared by the commands that solve.
#[derive(Debug, Clone, Args)]
pub struct SolverArgs {
    /// Newton tolerance on the base-angle residuals (rad) [default: 1e-11]
    #[arg(long, value_name = "TOL", allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Newton iterations allowed per attempt [default: 30]
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
}

impl SolverArgs {
    /// The solver options with these flags applied; an error names a bad flag.
    pub fn options(&self) -> Result<SolverOptions, CliError> {
        let mut options = SolverOptions::default();
        if let Some(tol) = self.tolerance {
            options.tolerance = tol;
        }
        if let Some(n) = self.max_iterations {
            options.max_iterations = n;
        }
        options.validate().map_err(|e| match e {
            cannula::SolveError::Options { option, problem } => {
                CliError::flag(option.replace('_', "-"), problem)
            }
            other => CliError::new(other.to_string()),
        })?;
        Ok(options)
    }
}
