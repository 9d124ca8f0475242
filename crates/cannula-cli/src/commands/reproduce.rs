//! `cannula reproduce [--out DIR] [--quiet] [--quick]`: regenerates the paper's Fig. 3–5 (the
//! study of `cannula::paper`) as SVG and PNG plots, CSV data, `report.md` and a ready-made
//! input file, and prints a summary.
//!
//! The computation is the library's ([`cannula::study::paper::run`], built from the same sweeps as
//! `cannula sweep`); this module only draws and writes. The output folder is published as
//! described in `outdir.rs`: built in a fresh temporary folder beside it, then swapped in (new
//! folder) or its own files replaced (existing folder), so no stale file of an earlier run is
//! left among the new ones and other files are kept.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use cannula::analysis::ftl::analyze;
use cannula::io::{to_toml_string, InputFile};
use cannula::study::paper::{self, Settings, Study};
use plotters::prelude::SeriesLabelPosition;

use super::view::deployment_html;
use crate::error::CliError;
use crate::outdir::publish;
use crate::output::ensure_finite;
use crate::plot::{render, Line, LineChart, ShapeFigure, ShapePanel, PALETTE};
use crate::progress::Progress;
use crate::report;
use crate::scurve::SCurve;

/// Arguments of `cannula reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder (created if needed; the files reproduce owns in it are replaced)
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    pub out: PathBuf,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    /// A quick, coarser study (Δ ∈ {0, 90, 160, 180}°, 40 steps × 200 samples)
    #[arg(long)]
    pub quick: bool,
}

/// Every file `reproduce` writes into its folder.
pub const FILES: [&str; 20] = [
    "report.md",
    "fig3.svg",
    "fig3.png",
    "fig3.csv",
    "fig4.svg",
    "fig4.png",
    "fig4.csv",
    "fig5.svg",
    "fig5.png",
    "fig5.csv",
    "scurve-below.svg",
    "scurve-below.png",
    "scurve-above.svg",
    "scurve-above.png",
    "pair.toml",
    "pair.html",
    "fig3-circular-aligned.html",
    "fig3-circular-opposed.html",
    "fig3-helical-aligned.html",
    "fig3-helical-opposed.html",
];

/// The interactive 3-D page (`cannula view`) of the Fig. 3 case `key`.
pub fn fig3_page(key: &str) -> String {
    format!("fig3-{key}.html")
}

/// Runs `cannula reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<String, CliError> {
    let settings = if args.quick {
        Settings::quick()
    } else {
        Settings::paper()
    };
    let bar = Progress::new("deployments", args.quiet);
    let start = Instant::now();
    let study = paper::run(&settings, &|done, total| bar.update(done, total));
    let seconds = start.elapsed().as_secs_f64();
    bar.finish();
    let study = study.map_err(CliError::Study)?;
    check_finite(&study)?;

    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut add_plot = |name: &str, r: crate::plot::Rendered| {
        files.push((format!("{name}.svg"), r.svg.into_bytes()));
        files.push((format!("{name}.png"), r.png));
    };
    let plot_err = |e: String| CliError::new(format!("reproduce: cannot draw a plot: {e}"));
    add_plot("fig3", render(&fig3_figure(&study)).map_err(plot_err)?);
    add_plot("fig4", render(&fig4_chart(&study)).map_err(plot_err)?);
    add_plot("fig5", render(&fig5_chart(&study)).map_err(plot_err)?);
    for (c, name) in study.scurves.iter().zip(report::SCURVE_FILES) {
        let title = format!(
            "κ = {} 1/m pair, {:.0} cm overlap, λ = {:.3} ({:.2} × π²/4)",
            paper::SCURVE_CURVATURE,
            c.overlap * 100.0,
            c.lambda,
            c.lambda / paper::QUARTER_PI_SQUARED
        );
        let fig = SCurve::new(&c.branches, "outer tube", "rotation").with_title(title);
        add_plot(name, render(&fig).map_err(plot_err)?);
    }
    files.push(("fig3.csv".into(), report::fig3_csv(&study).into_bytes()));
    files.push(("fig4.csv".into(), report::fig4_csv(&study).into_bytes()));
    files.push(("fig5.csv".into(), report::fig5_csv(&study).into_bytes()));
    let pair =
        paper::fig5_sweep(&settings, 12.0).map_err(|e| CliError::new(format!("reproduce: {e}")))?;
    let pair = pair.variants().last().expect("at least one length");
    let mut toml = String::from(
        "# The Fig. 4/5 pair of `cannula reproduce`: κ = 12 1/m, Δ = 160°, 10 cm insertion.\n\
         # Try: cannula sweep pair.toml --param 'deployment.waypoints.rotation[2]' --from 0 \
         --to 3.14159 --count 19\n",
    );
    toml.push_str(&to_toml_string(&pair.robot, None, pair.deployment.as_ref()));
    files.push(("pair.toml".into(), toml.into_bytes()));
    files.extend(pages(&study, pair)?);
    let run = report::Run {
        quick: args.quick,
        seconds,
    };
    let md = report::markdown(&study, run, &FILES);
    files.insert(0, ("report.md".into(), md.into_bytes()));
    publish(&args.out, &FILES, &files)?;

    Ok(report::summary(
        &study,
        run,
        &args.out.display().to_string(),
    ))
}

/// The interactive 3-D pages of `cannula view`: the κ = 12, 160° deployment (`pair.html`) and
/// each Fig. 3 case, from the study's analyses of the Fig. 3 deployments; the pair's is
/// analysed again here ([`analyze`], the computation of `cannula ftl`), since the sweeps keep
/// only E.
fn pages(study: &Study, pair: &InputFile) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let err = |e: cannula::ftl::DeploymentError| CliError::new(format!("reproduce: {e}"));
    let solver = &study.settings.solver;
    let mut out = Vec::new();
    if let Some(dep) = &pair.deployment {
        let report = analyze(&pair.robot, dep, &cannula::Model::Torsion, solver).map_err(err)?;
        let html = deployment_html(
            "pair.toml (κ = 12 1/m, Δ = 160°)",
            &pair.robot,
            dep,
            &report,
        )?;
        out.push(("pair.html".to_owned(), html.into_bytes()));
    }
    for r in &study.fig3 {
        let c = &r.case;
        let html = deployment_html(
            &format!("Fig. 3, {}", c.title),
            &c.robot,
            &c.deployment,
            &r.report,
        )?;
        out.push((fig3_page(c.key), html.into_bytes()));
    }
    Ok(out)
}

fn check_finite(study: &Study) -> Result<(), CliError> {
    let what = "reproduce: a result";
    for s in study.fig4.iter().chain(&study.fig5) {
        ensure_finite(what, s.points.iter().map(|p| &p.ftl_error))?;
        ensure_finite(what, [&s.lambda])?;
    }
    for c in &study.scurves {
        let p = &c.branches.points;
        ensure_finite(what, p.iter().flat_map(|p| [&p.rotation, &p.energy]))?;
    }
    for r in &study.fig3 {
        ensure_finite(what, [&r.ftl_error])?;
        ensure_finite(what, r.position.iter().flat_map(|p| p.iter()))?;
    }
    Ok(())
}

fn mm3(p: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [p.x * 1e3, p.y * 1e3, p.z * 1e3]
}

/// Fig. 3: the four final shapes in three projections, the overlapped part drawn thick.
pub fn fig3_figure(study: &Study) -> ShapeFigure {
    let panels = study
        .fig3
        .iter()
        .map(|r| {
            let split = r.s.iter().position(|&s| s > r.overlap).unwrap_or(r.s.len());
            let pts: Vec<[f64; 3]> = r.position.iter().map(mm3).collect();
            ShapePanel {
                title: format!("{} — E = {:.1e} m", r.case.title, r.ftl_error),
                overlapped: pts[..split.min(pts.len())].to_vec(),
                single: pts[split.saturating_sub(1)..].to_vec(),
                // About 30 dots, the last at the tip.
                tips: r
                    .tips
                    .iter()
                    .rev()
                    .step_by(r.tips.len().div_ceil(30).max(1))
                    .map(mm3)
                    .collect(),
            }
        })
        .collect();
    ShapeFigure {
        title: format!(
            "Fig. 3: exact follow-the-leader shapes, {} cm insertion of which {} cm overlapped",
            paper::FIG3_LENGTH * 100.0,
            paper::FIG3_OVERLAP * 100.0
        ),
        panels,
    }
}

fn curve_name(s: &paper::Series) -> String {
    format!("κ = {} 1/m, λ = {:.3}", s.curvature, s.lambda)
}

/// Fig. 4: E (mm) against Δ (degrees), one line per curvature, λ in the legend.
pub fn fig4_chart(study: &Study) -> LineChart {
    LineChart {
        title: "Fig. 4: follow-the-leader error against ψ₂(0) − ψ₁(0)".into(),
        x_label: "ψ₂(0) − ψ₁(0) (degrees)".into(),
        y_label: "E (mm)".into(),
        lines: study
            .fig4
            .iter()
            .enumerate()
            .map(|(i, s)| Line {
                name: curve_name(s),
                points: s.points.iter().map(|p| (p.x, p.ftl_error * 1e3)).collect(),
                color: PALETTE[i % PALETTE.len()],
            })
            .collect(),
        subtitle: Some(format!(
            "two tubes, EI = 1 N·m², ν = 0.3, inserted together to {} cm; {} steps × {} samples",
            paper::INSERTION * 100.0,
            study.settings.steps,
            study.settings.samples
        )),
        legend_at: SeriesLabelPosition::UpperLeft,
    }
}

/// Fig. 5: E (mm) against insertion length (cm) at Δ = 160°.
pub fn fig5_chart(study: &Study) -> LineChart {
    LineChart {
        title: "Fig. 5: follow-the-leader error against insertion length".into(),
        x_label: "insertion length (cm)".into(),
        y_label: "E (mm)".into(),
        lines: study
            .fig5
            .iter()
            .enumerate()
            .map(|(i, s)| Line {
                name: curve_name(s),
                points: s
                    .points
                    .iter()
                    .map(|p| (p.x * 100.0, p.ftl_error * 1e3))
                    .collect(),
                color: PALETTE[i % PALETTE.len()],
            })
            .collect(),
        subtitle: Some(format!(
            "ψ₂(0) − ψ₁(0) = {}°; each point its own deployment of {} steps × {} samples",
            paper::FIG5_ANGLE_DEG,
            study.settings.steps,
            study.settings.samples
        )),
        legend_at: SeriesLabelPosition::UpperLeft,
    }
}
