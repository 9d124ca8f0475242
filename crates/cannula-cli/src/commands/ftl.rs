//! `cannula ftl` (being written).

use clap::Args;

use crate::error::CliError;

/// Arguments of `cannula ftl`.
#[derive(Debug, Args)]
pub struct FtlArgs {}

/// Runs `cannula ftl`.
pub fn run(_args: &FtlArgs) -> Result<String, CliError> {
    Ok(String::new())
}
