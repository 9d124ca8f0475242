//! `cannula plan` (being written).

use clap::Args;

use crate::error::CliError;

/// Arguments of `cannula plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {}

/// Runs `cannula plan`.
pub fn run(_args: &PlanArgs) -> Result<String, CliError> {
    Ok(String::new())
}
