//! `cannula sweep FILE --param PATH --from A --to B --count N [--out DIR] [--json]`: varies one
//! input of a file over N evenly spaced values and writes E (for a deployment) or the tip
//! position (for a configuration) against it: `sweep.csv`, `sweep.svg` and `sweep.png` in DIR
//! (default `sweep/`), and a table (or JSON) on standard output.
//!
//! Paths, validation and the parallel run are the library's (`cannula::sweep`); this module
//! parses the arguments, draws and writes.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use plotters::prelude::SeriesLabelPosition;
use serde_json::json;

use cannula::study::sweep::{
    linspace, run_sweep, Measure, Outcome, ParamPath, Sweep, SweepError, SweepPoint,
};
use cannula::SolverOptions;

use super::load_input;
use crate::error::CliError;
use crate::outdir::publish;
use crate::output::{ensure_finite, exact, fixed};
use crate::plot::{render, Line, LineChart, Stacked, PALETTE};
use crate::progress::Progress;

/// Arguments of `cannula sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Input file (.toml or .json)
    pub file: PathBuf,
    /// The input varied, e.g. `configuration.rotation[2]`, `tubes[1].curvature`,
    /// `deployment.waypoints[2].rotation[2]` (indices from 1; leave one out for all)
    #[arg(long, value_name = "PATH")]
    pub param: String,
    /// First value (SI units; degrees with --degrees)
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value (SI units; degrees with --degrees)
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    pub to: f64,
    /// Number of evenly spaced values, ends included
    #[arg(long, value_name = "N")]
    pub count: usize,
    /// Output folder for sweep.csv, sweep.svg and sweep.png
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    pub out: PathBuf,
    /// Print the results as JSON instead of a table
    #[arg(long)]
    pub json: bool,
    /// --from and --to in degrees, for an angle path (rotation, actuator_rotation,
    /// key_angle): the table, sweep.csv and the plot show degrees; the JSON's `values` stay
    /// in radians
    #[arg(long)]
    pub degrees: bool,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
}

/// Every file `sweep` writes into its folder.
pub const FILES: [&str; 3] = ["sweep.csv", "sweep.svg", "sweep.png"];

/// CSV header for a sweep of E.
pub const FTL_HEADER: &str = "value,ftl_error";
/// CSV header for a sweep of the tip position.
pub const TIP_HEADER: &str = "value,tip_x,tip_y,tip_z";
/// The first column's name in sweep.csv under `--degrees` (instead of `value`).
pub const DEGREES_COLUMN: &str = "value_deg";

/// The values of a sweep as the user gave them: in the parameter's SI unit, or in degrees.
struct Shown {
    /// The values, one per point, as printed (degrees under `--degrees`).
    values: Vec<f64>,
    /// Whether they are degrees of an angle path.
    degrees: bool,
}

impl Shown {
    /// The values of `args` (`--from`, `--to`, `--count`) and the SI values the sweep
    /// applies: x.to_radians() of each under `--degrees`, which only an angle path takes.
    fn of(args: &SweepArgs, path: &ParamPath) -> Result<(Shown, Vec<f64>), CliError> {
        let values = linspace(args.from, args.to, args.count);
        if !args.degrees {
            return Ok((
                Shown {
                    values: values.clone(),
                    degrees: false,
                },
                values,
            ));
        }
        if path.unit() != "rad" {
            return Err(CliError::flag(
                "degrees",
                format!(
                    "`{path}` is not an angle (its unit is {}); --degrees is for rotation \
                     and actuator_rotation paths",
                    match path.unit() {
                        "" => "none",
                        u => u,
                    }
                ),
            ));
        }
        let si = values.iter().map(|x| x.to_radians()).collect();
        Ok((
            Shown {
                values,
                degrees: true,
            },
            si,
        ))
    }

    /// The unit after the path in a heading: ` (deg)`, or the path's own.
    fn unit(&self, path: &ParamPath) -> String {
        if self.degrees {
            " (deg)".into()
        } else {
            unit(path)
        }
    }
}

/// Runs `cannula sweep`.
pub fn run(args: &SweepArgs) -> Result<String, CliError> {
    if args.count == 0 {
        return Err(CliError::flag("count", "must be at least 1, got 0"));
    }
    let max = cannula::model::limits::MAX_SWEEP_COUNT;
    cannula::model::limits::check_count(args.count, max, 1024.0, "points")
        .map_err(|problem| CliError::flag("count", problem))?;
    for (name, v) in [("from", args.from), ("to", args.to)] {
        if !v.is_finite() {
            return Err(CliError::flag(
                name,
                format!("must be a finite number, got {v}"),
            ));
        }
    }
    let path: ParamPath = args
        .param
        .parse()
        .map_err(|e: SweepError| CliError::flag("param", e.to_string()))?;
    let label = args.file.display().to_string();
    let (shown, values) = Shown::of(args, &path)?;
    let file = load_input(&args.file)?;
    let sweep_error = |source| CliError::Sweep {
        file: label.clone(),
        source,
    };
    let sweep = Sweep::new(file, path, values).map_err(sweep_error)?;
    let bar = Progress::new("variants", args.quiet);
    let points = run_sweep(&sweep, &SolverOptions::default(), &|d, t| bar.update(d, t));
    bar.finish();
    let points = points.map_err(sweep_error)?;
    ensure_finite(
        &format!("{label}: a result"),
        points.iter().flat_map(numbers).collect::<Vec<_>>().iter(),
    )?;

    let csv = csv(sweep.measure, &points, &shown);
    let chart = chart(&label, &sweep, &points, &shown);
    let plot = match sweep.measure {
        Measure::FtlError => render(&chart),
        // x, y and z in panels of their own, each scaled to its values.
        Measure::TipPosition => render(&Stacked {
            chart,
            unit: "mm".into(),
        }),
    }
    .map_err(|e| CliError::new(format!("sweep: cannot draw the plot: {e}")))?;
    publish(
        &args.out,
        &FILES,
        &[
            ("sweep.csv".into(), csv.into_bytes()),
            ("sweep.svg".into(), plot.svg.into_bytes()),
            ("sweep.png".into(), plot.png),
        ],
    )?;
    Ok(if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&sweep, &points, args, &shown))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        table(&label, &sweep, &points, args, &shown)
    })
}

fn numbers(p: &SweepPoint) -> Vec<f64> {
    match &p.outcome {
        Outcome::Ftl(e) => vec![p.value, e.value],
        Outcome::Tip(t) => vec![p.value, t.x, t.y, t.z],
    }
}

fn csv(measure: Measure, points: &[SweepPoint], shown: &Shown) -> String {
    let header = match measure {
        Measure::FtlError => FTL_HEADER,
        Measure::TipPosition => TIP_HEADER,
    };
    let mut out = if shown.degrees {
        header.replacen("value", DEGREES_COLUMN, 1)
    } else {
        header.to_owned()
    };
    out.push('\n');
    for (p, &value) in points.iter().zip(&shown.values) {
        let mut fields: Vec<String> = numbers(p).into_iter().map(exact).collect();
        fields[0] = exact(value);
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

fn unit(path: &ParamPath) -> String {
    match path.unit() {
        "" => String::new(),
        u => format!(" ({u})"),
    }
}

fn chart(label: &str, sweep: &Sweep, points: &[SweepPoint], shown: &Shown) -> LineChart {
    let x_label = format!("{}{}", sweep.path, shown.unit(&sweep.path));
    let x = &shown.values;
    let lines = match sweep.measure {
        Measure::FtlError => vec![Line {
            name: "E".into(),
            points: points
                .iter()
                .zip(x)
                .map(|(p, &v)| (v, p.outcome.ftl_error().unwrap_or(0.0) * 1e3))
                .collect(),
            color: PALETTE[0],
        }],
        Measure::TipPosition => (0..3)
            .map(|i| Line {
                name: format!("tip {}", ["x", "y", "z"][i]),
                points: points
                    .iter()
                    .zip(x)
                    .map(|(p, &v)| (v, p.outcome.tip().map_or(0.0, |t| t[i]) * 1e3))
                    .collect(),
                color: PALETTE[i],
            })
            .collect(),
    };
    LineChart {
        title: match sweep.measure {
            Measure::FtlError => format!("Follow-the-leader error against {}", sweep.path),
            Measure::TipPosition => format!("Tip position against {}", sweep.path),
        },
        x_label,
        y_label: match sweep.measure {
            Measure::FtlError => "E (mm)".into(),
            Measure::TipPosition => "tip position (mm)".into(),
        },
        lines,
        subtitle: Some(label.to_owned()),
        legend_at: SeriesLabelPosition::UpperRight,
    }
}

fn table(
    label: &str,
    sweep: &Sweep,
    points: &[SweepPoint],
    args: &SweepArgs,
    shown: &Shown,
) -> String {
    let mut out = String::new();
    let what = match sweep.measure {
        Measure::FtlError => "E of the [deployment]",
        Measure::TipPosition => "tip position of the [configuration]",
    };
    let _ = writeln!(
        out,
        "{label}: {} from {} to {}{} ({} value{}), {what}",
        sweep.path,
        args.from,
        args.to,
        if shown.degrees { " deg" } else { "" },
        points.len(),
        if points.len() == 1 { "" } else { "s" }
    );
    let head = format!("{}{}", sweep.path, shown.unit(&sweep.path));
    let w = head.chars().count().max(12);
    match sweep.measure {
        Measure::FtlError => {
            let _ = writeln!(out, "  {head:>w$} {:>14}", "E (mm)");
            for (p, value) in points.iter().zip(&shown.values) {
                let e = p.outcome.ftl_error().unwrap_or(0.0);
                let _ = writeln!(
                    out,
                    "  {:>w$} {:>14}{}",
                    value,
                    fixed(e * 1e3, 6),
                    stability_note(p.stable, "  UNSTABLE steps")
                );
            }
        }
        Measure::TipPosition => {
            let _ = writeln!(
                out,
                "  {head:>w$} {:>12} {:>12} {:>12}",
                "x (mm)", "y (mm)", "z (mm)"
            );
            for (p, value) in points.iter().zip(&shown.values) {
                let t = p.outcome.tip().unwrap_or_default();
                let _ = writeln!(
                    out,
                    "  {:>w$} {:>12} {:>12} {:>12}{}",
                    value,
                    fixed(t.x * 1e3, 6),
                    fixed(t.y * 1e3, 6),
                    fixed(t.z * 1e3, 6),
                    stability_note(p.stable, "  UNSTABLE")
                );
            }
        }
    }
    let _ = writeln!(
        out,
        "Wrote {}/ (sweep.csv, sweep.svg, sweep.png).",
        args.out.display()
    );
    out
}

fn json_report(
    sweep: &Sweep,
    points: &[SweepPoint],
    args: &SweepArgs,
    shown: &Shown,
) -> serde_json::Value {
    let values: Vec<f64> = points.iter().map(|p| p.value).collect();
    let mut v = json!({
        "param": sweep.path.to_string(),
        "unit": sweep.path.unit(),
        "values": values,
        "out": args.out.display().to_string(),
        "stable": points.iter().map(|p| p.stable).collect::<Vec<_>>(),
    });
    if shown.degrees {
        v["values_degrees"] = json!(shown.values);
    }
    match sweep.measure {
        Measure::FtlError => {
            v["measure"] = json!("ftl_error");
            v["ftl_error"] = json!(points
                .iter()
                .map(|p| p.outcome.ftl_error().unwrap_or(0.0))
                .collect::<Vec<_>>());
        }
        Measure::TipPosition => {
            v["measure"] = json!("tip_position");
            v["tip_position"] = json!(points
                .iter()
                .map(|p| {
                    let t = p.outcome.tip().unwrap_or_default();
                    vec![t.x, t.y, t.z]
                })
                .collect::<Vec<_>>());
        }
    }
    v
}

/// The note after a sweep row: nothing when stable, `unstable` when not, and a note when the
/// shape has no stability test (a frictional state: docs/friction.md, "Limits").
fn stability_note(stable: Option<bool>, unstable: &'static str) -> &'static str {
    match stable {
        Some(true) => "",
        Some(false) => unstable,
        None => "  (stability not tested: no test for frictional states)",
    }
}
