//! `cannula design TASK`: choose catalog tubes, stop lengths and a rotation that put the tip
//! on the task's target with a deployment that follows the leader exactly (Sec. V.F); a
//! ranked table, the best design as an input file for `cannula ftl` (`-o`), JSON (`--json`)
//! and a 3-D plot (`--plot DIR`).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use cannula::io::{friction_to_toml_string, to_toml_string, InputError, Units};
use cannula::study::design::{
    design, BandCheck, Design, DesignReport, DesignTask, Limit, CLEARANCE_STEP,
};
use cannula::SolverOptions;
use serde_json::{json, Value};

use super::read_task;
use crate::error::CliError;
use crate::outdir::publish;
use crate::output::{commented, ensure_finite, fixed, reading_length, write_file};
use crate::plot::render;
use crate::plot3d::DesignFigure;

/// Designs shown when `--top` is not given.
pub const DEFAULT_TOP: usize = 5;
/// The files `--plot DIR` writes.
pub const PLOT_FILES: [&str; 2] = ["design.svg", "design.png"];

/// Arguments of `cannula design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// Design task (.toml or .json): [[catalog]], [target], [[obstacles]], [lumen], [design]
    pub task: PathBuf,
    /// Write the best design as an input file ([[tubes]], [configuration], [deployment]);
    /// `-`: to standard output, the table then to standard error
    #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
    pub output: Option<PathBuf>,
    /// Print the designs as JSON (keys of docs/design.md) instead of the table
    #[arg(long)]
    pub json: bool,
    /// Number of designs to return, each checked by the mechanics [default: 5]
    #[arg(long, value_name = "K")]
    pub top: Option<usize>,
    /// Write a 3-D plot of the best design (design.svg, design.png) into this folder
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// Runs `cannula design`; returns the text for standard output.
pub fn run(args: &DesignArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let label = args.task.display().to_string();
    let top = args.top.unwrap_or(DEFAULT_TOP);
    if top < 1 {
        return Err(CliError::flag("top", "must be at least 1, got 0"));
    }
    let loaded = read_task(&args.task)?;
    let task = &loaded.value;
    let start = Instant::now();
    let report = design(task, top, &options).map_err(|source| CliError::Design {
        file: label.clone(),
        source: Box::new(source),
    })?;
    let elapsed = start.elapsed().as_secs_f64();
    let numbers: Vec<f64> = report.designs.iter().flat_map(design_numbers).collect();
    ensure_finite(&format!("{label}: the designs"), &numbers)?;

    // Everything is computed before anything is written.
    let best = &report.designs[0];
    let file_text = match &args.output {
        Some(_) => Some(input_file(&label, task, &loaded.units, best)?),
        None => None,
    };
    let plot = match &args.plot {
        Some(_) => Some(plot_files(&label, task, best, &options)?),
        None => None,
    };
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(task, &report))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        table(&label, task, &report, elapsed, args)
    };
    // Both outputs are checked before either is written.
    if let Some(path) = &args.output {
        crate::destination::classify(path)?;
    }
    if let Some(dir) = &args.plot {
        crate::outdir::check(dir, "create the folder")?;
    }
    if let (Some(path), Some(text)) = (&args.output, &file_text) {
        write_file(path, text.as_bytes())?;
    }
    if let (Some(dir), Some(files)) = (&args.plot, plot) {
        publish(dir, &PLOT_FILES, &files)?;
    }
    Ok(text)
}

fn design_numbers(d: &Design) -> Vec<f64> {
    let mut v = vec![d.tip_error, d.set_rotation];
    v.extend(&d.extension);
    v.extend(&d.rotation);
    v.extend(d.direction_error);
    v.extend(d.clearance.map(|c| c.value));
    v.extend(d.bifurcation_parameter);
    v.extend(d.checked.as_ref().map(|c| c.0));
    if let Some(band) = &d.band {
        v.extend(band.clearance.map(|c| c.value));
        v.extend(band.tip_error);
    }
    v
}

/// The best design as an input file: its tubes (catalog names kept, innermost first), the
/// final `[configuration]` and its exact `[deployment]` from every tube retracted.
fn input_file(
    label: &str,
    task: &DesignTask,
    units: &Units,
    d: &Design,
) -> Result<String, CliError> {
    let robot = d.robot(task).map_err(|source| InputError::Model {
        file: label.to_owned(),
        source,
    })?;
    let mut comments = vec![
        format!("Designed by `cannula design` from {label}"),
        format!(
            "tubes {}; tip {} from the target; E = {}",
            d.names.join(", "),
            reading_length(d.tip_error),
            d.checked
                .as_ref()
                .map_or("?".into(), |c| reading_length(c.0))
        ),
    ];
    comments.extend(super::units_comment(units, label));
    let mut body = to_toml_string(
        &robot,
        Some(&d.configuration()),
        Some(&d.deployment(task.design.steps, task.design.samples)),
    );
    if !task.friction.is_zero() {
        body.push_str(&friction_to_toml_string(&task.friction));
    }
    Ok(commented(&comments, &body))
}

fn plot_files(
    label: &str,
    task: &DesignTask,
    d: &Design,
    options: &SolverOptions,
) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let fig = DesignFigure::new(task, d, label, options)?;
    let r = render(&fig).map_err(|e| CliError::new(format!("the design plot: {e}")))?;
    Ok(vec![
        (PLOT_FILES[0].to_owned(), r.svg.into_bytes()),
        (PLOT_FILES[1].to_owned(), r.png),
    ])
}

/// The `--json` report (docs/design.md).
pub fn json_report(task: &DesignTask, report: &DesignReport) -> Value {
    let candidates: Vec<Value> = report
        .designs
        .iter()
        .map(|d| {
            json!({
                "tubes": d.names,
                "tip_error": d.tip_error,
                "direction_error": d.direction_error,
                "clearance": d.clearance.map(|c| c.value),
                "bifurcation_parameter": d.bifurcation_parameter,
                "configuration": {
                    "extension": d.extension,
                    "rotation": d.rotation,
                },
                "ftl_error": d.checked.as_ref().map(|c| c.0),
                "friction_band": d.band.as_ref().map(band_json),
            })
        })
        .collect();
    json!({
        "candidates": candidates,
        "tube_sets": report.sets,
        "target": [task.target.point.x, task.target.point.y, task.target.point.z],
    })
}

/// Under friction: how each design's band of reachable shapes keeps the clearance, and where
/// its tips end.
fn friction_lines(out: &mut String, task: &DesignTask, report: &DesignReport) {
    if task.friction.is_zero() {
        return;
    }
    let f = &task.friction;
    let _ = writeln!(
        out,
        "under friction (torque_per_length {} N·m/m, moment_jump_coefficient {}): each design \
         keeps its clearance over the band of reachable shapes at every step (its sides, \
         halfway and the frictionless shape; docs/design.md)",
        f.torque_per_length, f.moment_jump_coefficient
    );
    for (i, d) in report.designs.iter().enumerate() {
        let Some(band) = &d.band else { continue };
        let clearance = match (band.clearance, band.clearance_t) {
            (Some(c), Some(t)) => format!(
                "band clearance {} ({}, t = {t:.4})",
                reading_length(c.value),
                limit_name(c.limit)
            ),
            _ => "no obstacle or lumen".to_owned(),
        };
        let _ = writeln!(
            out,
            "  {}: {clearance}; tip {} (low side) and {} (high side) from the target",
            i + 1,
            reading_length(band.tip_error[0]),
            reading_length(band.tip_error[1])
        );
    }
}

/// A design's band under friction (docs/design.md, "Under friction").
fn band_json(band: &BandCheck) -> Value {
    json!({
        "clearance": band.clearance.map(|c| c.value),
        "clearance_t": band.clearance_t,
        "tip_error": {"low": band.tip_error[0], "high": band.tip_error[1]},
        "steps": band.steps,
    })
}

fn limit_name(l: Limit) -> String {
    match l {
        Limit::Obstacle(i) => format!("obstacle {}", i + 1),
        Limit::Lumen => "lumen".into(),
    }
}

fn table(
    label: &str,
    task: &DesignTask,
    report: &DesignReport,
    elapsed: f64,
    args: &DesignArgs,
) -> String {
    let mut out = String::new();
    let p = &task.target.point;
    let _ = writeln!(
        out,
        "{label}: {} feasible design{} for the target [{}, {}, {}] mm (tolerance {}), from {} tube sets of {} catalog tubes",
        report.designs.len(),
        if report.designs.len() == 1 { "" } else { "s" },
        fixed(p.x * 1e3, 2),
        fixed(p.y * 1e3, 2),
        fixed(p.z * 1e3, 2),
        reading_length(task.target.tolerance),
        report.sets,
        task.catalog.len()
    );
    let _ = writeln!(
        out,
        "ranked by clearance (in steps of {}), then fewer tubes, then less total curvature; numbers from the solved mechanics",
        reading_length(CLEARANCE_STEP)
    );
    let rows: Vec<[String; 9]> = report
        .designs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let ext: Vec<String> = d.extension.iter().map(|e| fixed(e * 1e3, 2)).collect();
            let rot: Vec<String> = d
                .rotation
                .iter()
                .map(|r| fixed(r.to_degrees(), 1))
                .collect();
            [
                format!("{}", i + 1),
                d.names.join(" + "),
                ext.join(", "),
                rot.join(", "),
                reading_length(d.tip_error),
                d.direction_error
                    .map_or("-".into(), |e| format!("{}°", fixed(e.to_degrees(), 2))),
                d.clearance.map_or("-".into(), |c| {
                    format!("{} ({})", reading_length(c.value), limit_name(c.limit))
                }),
                d.bifurcation_parameter.map_or("-".into(), |l| fixed(l, 3)),
                d.checked
                    .as_ref()
                    .map_or("-".into(), |c| reading_length(c.0)),
            ]
        })
        .collect();
    let header = [
        "#",
        "tubes (inner first)",
        "stop at (mm)",
        "rotation (°)",
        "tip error",
        "direction",
        "clearance",
        "λ",
        "E",
    ];
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in &rows {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c}{}", " ".repeat(w - c.chars().count())))
            .collect();
        padded.join("  ").trim_end().to_owned()
    };
    let _ = writeln!(out, "{}", line(header.to_vec()));
    for r in &rows {
        let _ = writeln!(out, "{}", line(r.iter().map(String::as_str).collect()));
    }
    friction_lines(&mut out, task, report);
    if let Some(p) = &args.output {
        let _ = writeln!(out, "wrote {} (design 1)", crate::destination::shown(p));
    }
    if let Some(p) = &args.plot {
        let _ = writeln!(
            out,
            "wrote {} and {} in {}",
            PLOT_FILES[0],
            PLOT_FILES[1],
            p.display()
        );
    }
    let _ = writeln!(out, "designed in {elapsed:.3} s");
    out
}
