//! `cannula view FILE [-o OUT.html]`: one self-contained interactive 3-D page of the file —
//! its `[deployment]` animated (with the follow-the-leader analysis of `cannula ftl`), or its
//! `[configuration]` solved (as `cannula solve` does). See `docs/view.md`.

use std::path::{Path, PathBuf};

use cannula::ftl::analyze;
use cannula::solve;

use super::load_input;
use crate::error::CliError;
use crate::output::{reading_length, write_file};
use crate::view;

/// Arguments of `cannula view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// Input file (.toml or .json) with the tubes and a [deployment] or a [configuration]
    pub file: PathBuf,
    /// Write the page here [default: FILE's name with .html, in the current folder]
    #[arg(short = 'o', long = "output", value_name = "OUT.html")]
    pub output: Option<PathBuf>,
    /// Draw the file's [configuration] even when it also has a [deployment]
    #[arg(long)]
    pub configuration: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// Where the page goes without `-o`: the input's file name with `.html`, in the current
/// folder.
pub fn default_output(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "cannula".to_owned());
    PathBuf::from(format!("{stem}.html"))
}

/// The page of a deployment as HTML (also used by `cannula reproduce`).
pub fn deployment_html(
    label: &str,
    deployment: &cannula::Deployment,
    report: &cannula::ftl::FtlReport,
) -> Result<String, CliError> {
    Ok(view::html(&view::deployment::page(
        label, deployment, report,
    )?))
}

/// Runs `cannula view`; returns the text for standard output.
pub fn run(args: &ViewArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let out = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.file));
    let deployment = file.deployment.as_ref().filter(|_| !args.configuration);
    let (html, what) = match (deployment, &file.configuration) {
        (Some(deployment), _) => {
            let report = analyze(&file.robot, deployment, &options).map_err(|source| {
                CliError::Deployment {
                    file: label.clone(),
                    source,
                }
            })?;
            let html = deployment_html(&label, deployment, &report)?;
            let what = format!(
                "the deployment, {} frames; E = {} (eq. 14), exact follow-the-leader: {}",
                report.run.times.len(),
                reading_length(report.error.value),
                if report.exact.possible { "yes" } else { "no" }
            );
            (html, what)
        }
        (None, Some(config)) => {
            let solution =
                solve(&file.robot, config, &options).map_err(|source| CliError::Solve {
                    file: label.clone(),
                    source,
                })?;
            let html = view::html(&view::configuration::page(&label, &file, &solution)?);
            let what = format!(
                "the solved [configuration], robot length {}",
                reading_length(solution.length())
            );
            (html, what)
        }
        (None, None) if args.configuration => {
            return Err(CliError::new(format!(
                "{label}: configuration: missing table `[configuration]` (with `extension` and \
                 `rotation` or `actuator_rotation`), which `cannula view --configuration` needs"
            )))
        }
        (None, None) => {
            return Err(CliError::new(format!(
                "{label}: deployment: missing table `[deployment]` (or `[configuration]`), one of \
                 which `cannula view` needs"
            )))
        }
    };
    write_file(&out, html.as_bytes())?;
    Ok(format!(
        "{}: wrote {} ({:.1} MB): {what}\n",
        label,
        out.display(),
        html.len() as f64 / 1e6
    ))
}
