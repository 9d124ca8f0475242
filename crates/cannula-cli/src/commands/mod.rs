//! The subcommands, one module each. A command's `run` returns the whole text for standard
//! output; `main` prints it only if the command succeeded.

pub mod branches;
pub mod design;
pub mod ftl;
pub mod hysteresis;
pub mod optimize;
pub mod plan;
pub mod reproduce;
pub mod solve;
mod solve_friction;
mod solve_loads;
pub mod stability;
pub mod sweep;
pub mod tube_from_shape;
pub mod view;

use std::path::Path;

use cannula::io::{self, AngleUnit, InputError, InputFile, InputWarning, Loaded, Units};
use cannula::study::design::DesignTask;
use cannula::{Configuration, Deployment, SolverOptions};
use clap::Args;

use crate::error::CliError;

/// Loads and validates an input file; errors name the file, the key and the problem. The
/// file's warnings (angles in radians above a turn) go to standard error, once.
pub fn load_input(path: &Path) -> Result<InputFile, CliError> {
    read_input(path).map(|file| file.value)
}

/// [`load_input`], with the file's `[units]` (for the commands that write a file back).
pub fn read_input(path: &Path) -> Result<Loaded<InputFile>, CliError> {
    let file = io::read(path).map_err(|e| match e {
        InputError::DesignTask { file } => CliError::new(format!(
            "{file}: this is a design task ([[catalog]], [target]): use `cannula design {file}`"
        )),
        other => CliError::Input(other),
    })?;
    warn(&file.warnings);
    Ok(file)
}

/// Loads and validates a design task file; its warnings go to standard error, once.
pub fn read_task(path: &Path) -> Result<Loaded<DesignTask>, CliError> {
    let task = io::read_task(path)?;
    warn(&task.warnings);
    Ok(task)
}

/// Most warnings of one file printed one by one; the rest are counted in one line.
pub const MAX_WARNINGS: usize = 5;

/// Prints a file's warnings on standard error, `warning: ` first: the first
/// [`MAX_WARNINGS`], then how many more there are.
fn warn(warnings: &[InputWarning]) {
    for w in warnings.iter().take(MAX_WARNINGS) {
        eprintln!("warning: {w}");
    }
    if warnings.len() > MAX_WARNINGS {
        eprintln!(
            "warning: … and {} more like these",
            warnings.len() - MAX_WARNINGS
        );
    }
}

/// The comment a command writes at the head of a file it writes back (`plan -o`,
/// `optimize -o`, `design -o`) when the file it read gave its angles in another unit:
/// written files hold radians (docs/file-format.md "Units"). None for a file in radians,
/// so those outputs are unchanged.
pub fn units_comment(units: &Units, label: &str) -> Option<String> {
    match units.angle {
        AngleUnit::Radian => None,
        other => Some(format!(
            "angles in radians (from {label}'s [units] angle = \"{}\", converted once)",
            other.name()
        )),
    }
}

/// What a `[configuration]` holds, in the message of a command that needs one.
pub const CONFIGURATION_HOLDS: &str = "with `extension` and `rotation` or `actuator_rotation`";
/// What a `[configuration]` holds, in the message of a command that needs it as its target.
pub const TARGET_HOLDS: &str = "the target: `extension` and `rotation` or `actuator_rotation`";

/// The error for a table the file lacks and `cannula COMMAND` needs, naming the file, the
/// table and what it holds: `FILE: TABLE: missing table `[TABLE]` (HOLDS), which `cannula
/// COMMAND` needs`.
pub fn missing_table(label: &str, table: &str, holds: &str, command: &str) -> CliError {
    CliError::new(format!(
        "{label}: {table}: missing table `[{table}]` ({holds}), which `cannula {command}` needs"
    ))
}

/// The file's `[configuration]`, or the [`missing_table`] error of `command`.
pub fn configuration<'f>(
    file: &'f InputFile,
    label: &str,
    holds: &str,
    command: &str,
) -> Result<&'f Configuration, CliError> {
    file.configuration
        .as_ref()
        .ok_or_else(|| missing_table(label, "configuration", holds, command))
}

/// The input file a command writes for a deployment it found (`plan`, `optimize`), for
/// `cannula ftl` ([`cannula::io::deployment_file`] with the file's robot and model).
pub fn deployment_file(
    comments: &[String],
    file: &InputFile,
    target: &Configuration,
    deployment: &Deployment,
) -> String {
    cannula::io::deployment_file(comments, &file.robot, &file.model, target, deployment)
}

/// Every number of a deployment's waypoints: extensions and rotations (for `ensure_finite`).
pub fn waypoint_numbers(d: &Deployment) -> impl Iterator<Item = &f64> {
    d.waypoints.iter().flat_map(|w| {
        w.configuration
            .extension
            .iter()
            .chain(w.configuration.rotation.values())
    })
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
