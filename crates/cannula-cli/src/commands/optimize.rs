//! `cannula optimize FILE`: the deployment to the file's `[configuration]` (the target) with
//! the least follow-the-leader error E (eq. 14) the search finds, against the two baselines
//! (all tubes together at the target's angles, the paper's Fig. 4 deployment, and the
//! `cannula plan` deployment); `-o` writes it as an input file for `cannula ftl`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use cannula::io::{InputFile, Units};
use cannula::study::optimize::{optimize_with, OptimizeSettings, Optimized, Origin};
use cannula::{Configuration, Deployment};
use serde_json::{json, Value};

use super::ftl::snap_lines;
use super::TARGET_HOLDS;
use super::{configuration, deployment_file, read_input, units_comment, waypoint_numbers};
use crate::error::CliError;
use crate::output::{ensure_finite, reading_length, reading_lengths, write_file};
use crate::progress::Progress;

/// Arguments of `cannula optimize`.
#[derive(Debug, clap::Args)]
pub struct OptimizeArgs {
    /// Input file (.toml or .json) with the tubes, the target [configuration] and optional
    /// [optimize] settings (and [deployment], whose first waypoint is then the start)
    pub file: PathBuf,
    /// Write the optimised input file (tubes, target, [deployment]) here (`-`: to standard
    /// output, the summary then to standard error)
    #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
    pub output: Option<PathBuf>,
    /// Print the result as JSON instead of the summary
    #[arg(long)]
    pub json: bool,
    /// Interior waypoints K [default: the file's [optimize], else 3]
    #[arg(long, value_name = "K")]
    pub knots: Option<usize>,
    /// E evaluations the search may spend [default: the file's [optimize], else 3000]
    #[arg(long, value_name = "N")]
    pub budget: Option<usize>,
    /// Seed of the search [default: the file's [optimize], else 0]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Shapes of the optimised deployment [default: the file's [optimize], else 200]
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Samples per shape [default: the file's [optimize], else 1000]
    #[arg(long, value_name = "M")]
    pub samples: Option<usize>,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// A stable identifier of where the deployment comes from.
fn origin_id(o: Origin) -> &'static str {
    match o {
        Origin::Search => "search",
        Origin::Together => "together",
        Origin::Plan => "plan",
    }
}

/// The settings: defaults, then the file's `[optimize]`, then the flags; an error names a
/// bad flag.
fn settings(args: &OptimizeArgs, file: &InputFile) -> Result<OptimizeSettings, CliError> {
    let mut s = file.optimize.clone().unwrap_or_default();
    s.knots = args.knots.unwrap_or(s.knots);
    s.budget = args.budget.unwrap_or(s.budget);
    s.seed = args.seed.unwrap_or(s.seed);
    s.steps = args.steps.unwrap_or(s.steps);
    s.samples = args.samples.unwrap_or(s.samples);
    // The file's [optimize] was checked when it was read: what fails now comes from a flag.
    s.validate(&file.robot)
        .map_err(|e| CliError::flag(e.key.replace('_', "-"), e.problem))?;
    Ok(s)
}

/// The optimisation `cannula optimize` runs for `args` on the loaded `file` (also drawn by
/// `cannula view --optimize`): the result, its target and the time it took (s).
pub fn search<'a>(
    args: &OptimizeArgs,
    file: &'a InputFile,
    label: &str,
) -> Result<(Optimized, &'a Configuration, f64, OptimizeSettings), CliError> {
    let options = args.solver.options()?;
    let target = configuration(file, label, TARGET_HOLDS, "optimize")?;
    let settings = settings(args, file)?;
    let start = file
        .deployment
        .as_ref()
        .map(|d| d.waypoints[0].configuration.clone());

    let bar = Progress::new("E evaluations", args.quiet);
    let clock = Instant::now();
    let result = optimize_with(
        &file.robot,
        target,
        start.as_ref(),
        &settings,
        &file.model,
        &options,
        &|p| bar.update(p.evaluations.min(p.budget), p.budget),
    );
    bar.finish();
    let seconds = clock.elapsed().as_secs_f64();
    let result = result.map_err(|source| CliError::Optimize {
        file: label.to_owned(),
        source,
    })?;
    let d = &result.deployment;
    ensure_finite(
        &format!("{label}: the optimised deployment"),
        std::iter::once(&result.ftl_error).chain(waypoint_numbers(d)),
    )?;
    Ok((result, target, seconds, settings))
}

/// Runs `cannula optimize`; returns the text for standard output.
pub fn run(args: &OptimizeArgs) -> Result<String, CliError> {
    // A bad solver flag is reported before the file is read.
    args.solver.options()?;
    let label = args.file.display().to_string();
    let loaded = read_input(&args.file)?;
    let file = &loaded.value;
    let (result, target, seconds, settings) = search(args, file, &label)?;

    let toml = optimised_file(&label, file, &loaded.units, target, &result);
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&result, args, seconds, &settings))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        summary(&label, target, &result, seconds, args, &settings)
    };
    if let Some(path) = &args.output {
        write_file(path, toml.as_bytes())?;
    }
    Ok(text)
}

/// The optimised input file: a comment saying where it comes from, then the tubes, the
/// target as `[configuration]` and the optimised `[deployment]`.
fn optimised_file(
    label: &str,
    file: &InputFile,
    units: &Units,
    target: &Configuration,
    r: &Optimized,
) -> String {
    let from = match r.origin {
        Origin::Search => "search",
        Origin::Together => "all-together baseline",
        Origin::Plan => "plan baseline",
    };
    let mut comments = vec![
        format!("Optimised by `cannula optimize` from {label}"),
        format!(
            "E = {} (from the {from}); all together: {}; plan: {}",
            reading_length(r.ftl_error),
            optional_length(r.baseline.together),
            optional_length(r.baseline.plan)
        ),
    ];
    comments.extend(units_comment(units, label));
    deployment_file(&comments, file, target, &r.deployment)
}

fn optional_length(x: Option<f64>) -> String {
    x.map_or_else(|| "failed".to_owned(), reading_length)
}

/// The waypoints as in the input format.
fn waypoints_json(d: &Deployment) -> Value {
    let w: Vec<Value> = d
        .waypoints
        .iter()
        .map(|w| {
            let c = &w.configuration;
            let mut v = json!({ "t": w.t, "extension": c.extension });
            v[c.rotation.key()] = json!(c.rotation.values());
            v
        })
        .collect();
    json!({ "steps": d.steps, "samples": d.samples, "waypoints": w })
}

/// The `--json` report (docs/json-output.md).
pub fn json_report(
    r: &Optimized,
    args: &OptimizeArgs,
    seconds: f64,
    s: &OptimizeSettings,
) -> Value {
    json!({
        "ftl_error": r.ftl_error,
        "baseline": { "together": r.baseline.together, "plan": r.baseline.plan },
        "evaluations": r.evaluations,
        "seconds": seconds,
        "deployment": waypoints_json(&r.deployment),
        "origin": origin_id(r.origin),
        "coarse_evaluations": r.coarse_evaluations,
        "infeasible": r.infeasible,
        "knots": s.knots,
        "seed": s.seed,
        "output": args.output.as_ref().map(|p| p.display().to_string()),
    })
}

fn summary(
    label: &str,
    target: &Configuration,
    r: &Optimized,
    seconds: f64,
    args: &OptimizeArgs,
    s: &OptimizeSettings,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{label}: optimised the deployment to the target extension [{}], {} steps × {} \
         samples, K = {} interior waypoints",
        reading_lengths(&target.extension),
        s.steps,
        s.samples,
        s.knots
    );
    let from = match r.origin {
        Origin::Search => "found by the search".to_owned(),
        o => format!(
            "the search found nothing better than the {} baseline",
            origin_id(o)
        ),
    };
    let _ = writeln!(
        out,
        "follow-the-leader error E = {} (eq. 14), {from}",
        reading_length(r.ftl_error)
    );
    for (name, b) in [
        (
            "all together at the target's angles (Fig. 4)",
            r.baseline.together,
        ),
        ("`cannula plan`", r.baseline.plan),
    ] {
        let ratio = match b {
            Some(b) if b > 0.0 => format!("  (E / baseline = {:.3})", r.ftl_error / b),
            _ => String::new(),
        };
        let _ = writeln!(out, "  baseline {name}: E = {}{ratio}", optional_length(b));
    }
    let _ = writeln!(
        out,
        "{} E evaluations ({} at {} × {}, {} at full resolution), {} infeasible trials, \
         seed {}, {:.1} s",
        r.evaluations,
        r.coarse_evaluations,
        s.coarse_steps,
        s.coarse_samples,
        r.evaluations - r.coarse_evaluations,
        r.infeasible,
        s.seed,
        seconds
    );
    let knots = !r.knot_times.is_empty();
    let _ = writeln!(
        out,
        "{} (t: extension (mm); {} (rad)):",
        if knots {
            format!(
                "waypoints at the knots ({} waypoints in all, the others on the rotations' cubic)",
                r.deployment.waypoints.len()
            )
        } else {
            "waypoints".to_owned()
        },
        target.rotation.key()
    );
    let shown = r
        .deployment
        .waypoints
        .iter()
        .filter(|w| !knots || r.knot_times.contains(&w.t));
    for w in shown {
        let c = &w.configuration;
        let e: Vec<String> = c
            .extension
            .iter()
            .map(|x| format!("{:.3}", x * 1e3))
            .collect();
        let a: Vec<String> = c
            .rotation
            .values()
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect();
        let _ = writeln!(
            out,
            "  t = {:.4}: [{}]; [{}]",
            w.t,
            e.join(", "),
            a.join(", ")
        );
    }
    snap_lines(&mut out, &r.report, r.deployment.steps);
    if let Some(p) = &args.output {
        let _ = writeln!(out, "wrote {}", crate::destination::shown(p));
    }
    out
}
