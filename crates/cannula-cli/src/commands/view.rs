//! `cannula view FILE [-o OUT.html]`: one self-contained interactive 3-D page of the file —
//! its `[deployment]` animated (with the follow-the-leader analysis of `cannula ftl`), its
//! `[configuration]` solved (as `cannula solve` does), either under its `[loads]`; a design
//! task's best design (as `cannula design` finds it); or, with `--optimize`, the deployment
//! `cannula optimize` finds. See `docs/view.md`.

use std::path::{Path, PathBuf};

use cannula::ftl::analyze;
use cannula::io::{is_task, load_task, InputFile};
use cannula::study::design::design;
use cannula::{Model, SolverOptions};

use super::optimize::OptimizeArgs;
use super::{load_input, missing_table, CONFIGURATION_HOLDS};
use crate::error::CliError;
use crate::output::{reading_length, write_file};
use crate::view;

/// Arguments of `cannula view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// Input file (.toml or .json) with the tubes and a [deployment] or a [configuration]
    /// (and optional [loads]), or a design task ([[catalog]], [target], ...)
    pub file: PathBuf,
    /// Write the page here (`-`: standard output) [default: FILE's name with .html, in the
    /// current folder]
    #[arg(short = 'o', long = "output", value_name = "OUT.html")]
    pub output: Option<PathBuf>,
    /// Draw the file's [configuration] even when it also has a [deployment]
    #[arg(long, conflicts_with = "optimize")]
    pub configuration: bool,
    /// Run `cannula optimize` on FILE (its [configuration] is the target) and draw the
    /// deployment it finds, with the baselines' E
    #[arg(long)]
    pub optimize: bool,
    /// With --optimize: interior waypoints K (as `cannula optimize --knots`)
    #[arg(long, value_name = "K", requires = "optimize")]
    pub knots: Option<usize>,
    /// With --optimize: E evaluations the search may spend
    #[arg(long, value_name = "N", requires = "optimize")]
    pub budget: Option<usize>,
    /// With --optimize: seed of the search
    #[arg(long, value_name = "S", requires = "optimize")]
    pub seed: Option<u64>,
    /// With --optimize: shapes of the optimised deployment
    #[arg(long, value_name = "N", requires = "optimize")]
    pub steps: Option<usize>,
    /// With --optimize: samples per shape
    #[arg(long, value_name = "M", requires = "optimize")]
    pub samples: Option<usize>,
    /// With --optimize: no progress bar
    #[arg(long)]
    pub quiet: bool,
    /// With a design task: designs to rank (as `cannula design --top`); the page draws the
    /// best [default: 5]
    #[arg(long, value_name = "K")]
    pub top: Option<usize>,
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
    robot: &cannula::Robot,
    deployment: &cannula::Deployment,
    report: &cannula::ftl::FtlReport,
) -> Result<String, CliError> {
    Ok(view::html(&view::deployment::page(
        label,
        robot,
        deployment,
        report,
        Default::default(),
    )?))
}

fn verdict(possible: bool) -> &'static str {
    if possible {
        "yes"
    } else {
        "no"
    }
}

/// The page of a deployment under the file's model: (HTML, what it shows). Under loads the
/// page adds the loads' arrows and the torsion model's shapes of the same deployment (the
/// analysis's baseline), faint.
fn deployment_page(
    label: &str,
    file: &InputFile,
    deployment: &cannula::Deployment,
    options: &SolverOptions,
) -> Result<(String, String), CliError> {
    let fail = |source| CliError::Deployment {
        file: label.to_owned(),
        source,
    };
    let report = analyze(&file.robot, deployment, &file.model, options).map_err(fail)?;
    let mut extras = match (file.model.loads(), &report.baseline) {
        (Some(loads), Some(unloaded)) => {
            let points = view::deployment::frame_points(deployment.samples);
            view::loads::deployment_extras(loads, &report, unloaded, points)
        }
        _ => view::deployment::Extras::default(),
    };
    if let Some(f) = file.model.friction() {
        extras.title.push(format!(
            "friction τ = {} N·m/m, μ_c = {}; without it E = {}",
            f.torque_per_length,
            f.moment_jump_coefficient,
            report
                .unloaded_error()
                .map_or("?".into(), |u| reading_length(u.value))
        ));
    }
    let mut baseline = serde_json::json!({});
    super::ftl::baseline_entries(&mut baseline, &report, &file.model);
    if let serde_json::Value::Object(entries) = baseline {
        extras.data.extend(entries);
    }
    let page = view::deployment::page(label, &file.robot, deployment, &report, extras)?;
    let what = format!(
        "the {}deployment, {} frames; E = {} (eq. 14), exact follow-the-leader: {}",
        match &file.model {
            cannula::Model::Loaded(_) => "loaded ",
            cannula::Model::Friction(_) => "frictional ",
            _ => "",
        },
        report.run.times.len(),
        reading_length(report.error.value),
        verdict(report.exact.possible)
    );
    Ok((view::html(&page), what))
}

/// The page of a configuration under the file's model; under loads with the loads' arrows
/// and the torsion model's shape, faint.
fn configuration_page(
    label: &str,
    file: &InputFile,
    config: &cannula::Configuration,
    options: &SolverOptions,
) -> Result<(String, String), CliError> {
    let fail = |source| CliError::Solve {
        file: label.to_owned(),
        source,
    };
    let extensions: Vec<f64> = config.extension.iter().map(|&e| e.max(0.0)).collect();
    let solution = file
        .model
        .solve(&file.robot, config, options)
        .map_err(fail)?;
    let extras = match file.model.loads() {
        Some(loads) => {
            let unloaded = Model::Torsion
                .solve(&file.robot, config, options)
                .map_err(fail)?;
            view::loads::configuration_extras(loads, &solution, &unloaded)
        }
        None => Default::default(),
    };
    let page = view::configuration::page(label, &file.robot, &extensions, &solution, extras)?;
    let what = format!(
        "the solved [configuration]{}, robot length {}",
        if file.model.loads().is_some() {
            " under [loads]"
        } else {
            ""
        },
        reading_length(solution.length())
    );
    Ok((view::html(&page), what))
}

/// The page of a design task's best design.
fn design_page(
    args: &ViewArgs,
    label: &str,
    options: &SolverOptions,
) -> Result<(String, String), CliError> {
    let top = args.top.unwrap_or(super::design::DEFAULT_TOP);
    if top < 1 {
        return Err(CliError::flag("top", "must be at least 1, got 0"));
    }
    let task = load_task(&args.file)?;
    let report = design(&task, top, options).map_err(|source| CliError::Design {
        file: label.to_owned(),
        source: Box::new(source),
    })?;
    let json = super::design::json_report(&task, &report);
    let page = view::design::page(label, &task, &report, json)?;
    let best = &report.designs[0];
    let what = format!(
        "the best of {} designs ({}), its deployment in {} frames; tip error {}, E = {}",
        report.designs.len(),
        best.names.join(" + "),
        report.best.run.times.len(),
        reading_length(best.tip_error),
        reading_length(report.best.error.value)
    );
    Ok((view::html(&page), what))
}

/// The page of `cannula optimize`'s result for FILE.
fn optimize_page(args: &ViewArgs, label: &str) -> Result<(String, String), CliError> {
    let oargs = OptimizeArgs {
        file: args.file.clone(),
        output: None,
        json: true,
        knots: args.knots,
        budget: args.budget,
        seed: args.seed,
        steps: args.steps,
        samples: args.samples,
        quiet: args.quiet,
        solver: args.solver.clone(),
    };
    let file = load_input(&args.file)?;
    let (result, _, seconds, settings) = super::optimize::search(&oargs, &file, label)?;
    let json = super::optimize::json_report(&result, &oargs, seconds, &settings);
    let page = view::optimize::page(label, &file.robot, &result, json)?;
    let what = format!(
        "the optimised deployment, {} frames; E = {} (eq. 14; all together: {})",
        result.report.run.times.len(),
        reading_length(result.ftl_error),
        result
            .baseline
            .together
            .map_or_else(|| "failed".to_owned(), reading_length)
    );
    Ok((view::html(&page), what))
}

/// Runs `cannula view`; returns the text for standard output.
pub fn run(args: &ViewArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let out = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.file));
    let (html, what) = if args.optimize {
        optimize_page(args, &label)?
    } else if is_task(&args.file) {
        design_page(args, &label, &options)?
    } else {
        let file = load_input(&args.file)?;
        let deployment = file.deployment.as_ref().filter(|_| !args.configuration);
        match (deployment, &file.configuration) {
            (Some(deployment), _) => deployment_page(&label, &file, deployment, &options)?,
            (None, Some(config)) => configuration_page(&label, &file, config, &options)?,
            (None, None) if args.configuration => {
                let command = "view --configuration";
                return Err(missing_table(
                    &label,
                    "configuration",
                    CONFIGURATION_HOLDS,
                    command,
                ));
            }
            (None, None) => {
                return Err(CliError::new(format!(
                    "{label}: deployment: missing table `[deployment]` (or `[configuration]`), \
                     one of which `cannula view` needs"
                )))
            }
        }
    };
    write_file(&out, html.as_bytes())?;
    Ok(format!(
        "{}: wrote {} ({:.1} MB): {what}\n",
        label,
        crate::destination::shown(&out),
        html.len() as f64 / 1e6
    ))
}
