//! `cannula plan FILE`: a deployment that reaches the file's `[configuration]` (the target)
//! following the leader — the Sec. V.E sequence when it meets the exact-FTL conditions,
//! otherwise the strategy with the smaller E — written as an input file for `cannula ftl`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cannula::io::{InputFile, Units};
use cannula::study::{plan, Plan, Strategy};
use cannula::Configuration;
use serde_json::{json, Value};

use super::ftl::snap_lines;
use super::TARGET_HOLDS;
use super::{configuration, deployment_file, read_input, units_comment, waypoint_numbers};
use crate::error::CliError;
use crate::output::{ensure_finite, reading_length, reading_lengths, write_file};

/// Shapes of a plan when neither `--steps` nor the file's `[deployment]` gives them.
pub const DEFAULT_STEPS: usize = 200;
/// Samples per shape when neither `--samples` nor the file's `[deployment]` gives them.
pub const DEFAULT_SAMPLES: usize = 1000;

/// Arguments of `cannula plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Input file (.toml or .json) with the tubes and the target [configuration]
    pub file: PathBuf,
    /// Write the planned input file (tubes, target, [deployment]) here and print a summary;
    /// without it (or with `-`) the TOML goes to standard output and the summary to
    /// standard error
    #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
    pub output: Option<PathBuf>,
    /// Number of shapes of the deployment [default: the file's [deployment], else 200]
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Samples per shape [default: the file's [deployment], else 1000]
    #[arg(long, value_name = "M")]
    pub samples: Option<usize>,
    /// Print the result as JSON instead of the summary (with `toml`, the planned file, when
    /// there is no -o)
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// A stable identifier of a strategy, for scripts.
fn strategy_id(s: Strategy) -> &'static str {
    match s {
        Strategy::Sequential => "sequential",
        Strategy::Together => "together",
    }
}

/// Runs `cannula plan`; returns the text for standard output.
pub fn run(args: &PlanArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let loaded = read_input(&args.file)?;
    let (file, units) = (&loaded.value, &loaded.units);
    let target = configuration(file, &label, TARGET_HOLDS, "plan")?;
    let steps = args
        .steps
        .or(file.deployment.as_ref().map(|d| d.steps))
        .unwrap_or(DEFAULT_STEPS);
    let samples = args
        .samples
        .or(file.deployment.as_ref().map(|d| d.samples))
        .unwrap_or(DEFAULT_SAMPLES);
    if steps < 1 {
        return Err(CliError::flag(
            "steps",
            format!("must be at least 1, got {steps}"),
        ));
    }
    if samples < 2 {
        return Err(CliError::flag(
            "samples",
            format!("must be at least 2, got {samples}"),
        ));
    }

    let start = Instant::now();
    let fail = |source| CliError::Deployment {
        file: label.clone(),
        source,
    };
    let planned = plan(&file.robot, target, steps, samples, &file.model, &options).map_err(fail)?;
    finish(args, &label, file, units, target, &planned, start)
}

/// Output of `cannula plan`.
fn finish(
    args: &PlanArgs,
    label: &str,
    file: &InputFile,
    units: &Units,
    target: &Configuration,
    planned: &Plan,
    start: Instant,
) -> Result<String, CliError> {
    let elapsed = start.elapsed();
    let what = format!("{label}: the planned deployment");
    ensure_finite(
        &what,
        planned
            .candidates
            .iter()
            .map(|(_, e)| e)
            .chain(waypoint_numbers(&planned.deployment)),
    )?;

    let toml = planned_file(label, file, units, target, planned);
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(planned, args, &toml, &file.model))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let sum = summary(label, target, planned, elapsed, args, file);
        match &args.output {
            Some(_) => sum,
            None => {
                eprint!("{sum}");
                toml.clone()
            }
        }
    };
    if let Some(path) = &args.output {
        write_file(path, toml.as_bytes())?;
    }
    Ok(text)
}

/// The planned input file: a comment saying where it comes from, then the tubes, the target
/// as `[configuration]` and the planned `[deployment]`.
fn planned_file(
    label: &str,
    file: &InputFile,
    units: &Units,
    target: &Configuration,
    planned: &Plan,
) -> String {
    let mut comments = planned.comments(label);
    comments.extend(units_comment(units, label));
    deployment_file(&comments, file, target, &planned.deployment)
}

fn json_report(planned: &Plan, args: &PlanArgs, toml: &str, model: &cannula::Model) -> Value {
    let ex = &planned.report.exact;
    let candidates: Vec<Value> = planned
        .candidates
        .iter()
        .map(|&(s, e)| {
            json!({
                "strategy": s.name(),
                "strategy_id": strategy_id(s),
                "ftl_error": e,
            })
        })
        .collect();
    let mut v = json!({
        "strategy": planned.strategy.name(),
        "strategy_id": strategy_id(planned.strategy),
        "exact": {
            "possible": ex.possible,
            "reason": ex.reason,
        },
        "ftl_error": planned.report.error.value,
        "candidates": candidates,
        "output": args.output.as_ref().map(|p| p.display().to_string()),
        "steps": planned.deployment.steps,
        "samples": planned.deployment.samples,
        "snaps": planned.report.run.snaps.len(),
    });
    super::ftl::baseline_entries(&mut v, &planned.report, model);
    if args.output.is_none() {
        v["toml"] = json!(toml);
    }
    v
}

fn summary(
    label: &str,
    target: &Configuration,
    planned: &Plan,
    elapsed: Duration,
    args: &PlanArgs,
    file: &InputFile,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{label}: planned a deployment to the target extension [{}], {} steps × {} samples, \
         {} waypoints",
        reading_lengths(&target.extension),
        planned.deployment.steps,
        planned.deployment.samples,
        planned.deployment.waypoints.len()
    );
    let _ = writeln!(out, "strategy: {}", planned.strategy.name());
    if let Some(loads) = file.model.loads() {
        super::ftl::loaded_lines(&mut out, &planned.report, loads);
        let _ = writeln!(
            out,
            "  (under loads the strategy with the smaller loaded E is chosen)"
        );
    }
    super::ftl::verdict_lines(&mut out, &planned.report.exact);
    let _ = writeln!(
        out,
        "follow-the-leader error E = {} (eq. 14)",
        reading_length(planned.report.error.value)
    );
    let _ = writeln!(out, "candidates:");
    let width = planned
        .candidates
        .iter()
        .map(|(s, _)| s.name().chars().count())
        .max()
        .unwrap_or(0);
    for &(s, e) in &planned.candidates {
        let chosen = if s == planned.strategy {
            "  (chosen)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {:<width$}  E = {}{chosen}",
            s.name(),
            reading_length(e)
        );
    }
    for s in [Strategy::Sequential, Strategy::Together] {
        if !planned.candidates.iter().any(|&(c, _)| c == s) {
            let _ = writeln!(
                out,
                "  {:<width$}  not tried: the chosen plan follows the leader exactly",
                s.name()
            );
        }
    }
    snap_lines(&mut out, &planned.report, planned.deployment.steps);
    super::ftl::stability_line(&mut out, &planned.report, planned.deployment.steps);
    match &args.output {
        Some(p) => {
            let _ = writeln!(out, "wrote {}", crate::destination::shown(p));
        }
        None => {
            let _ = writeln!(out, "planned file written to standard output");
        }
    }
    let _ = writeln!(out, "planned in {:.3} s", elapsed.as_secs_f64());
    out
}
