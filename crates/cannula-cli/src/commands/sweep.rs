//! `cannula sweep` (being written).

use clap::Args;

use crate::error::CliError;

/// Arguments of `cannula sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {}

/// Runs `cannula sweep`.
pub fn run(_args: &SweepArgs) -> Result<String, CliError> {
    Ok(String::new())
}
