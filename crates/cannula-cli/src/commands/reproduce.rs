//! `cannula reproduce` (being written).

use clap::Args;

use crate::error::CliError;

/// Arguments of `cannula reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {}

/// Runs `cannula reproduce`.
pub fn run(_args: &ReproduceArgs) -> Result<String, CliError> {
    Ok(String::new())
}
