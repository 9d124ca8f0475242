//! `cannula hysteresis FILE --tube K --amplitude A [--cycles C] [--step S] [--degrees]
//! [--json] [--plot DIR]`: the loop of a rotation cycle of tube K under the file's
//! `[friction]` (docs/friction.md, docs/hysteresis.md): tube K's input runs r0 → r0 + A →
//! r0 − A → r0 + A, each step solved from the previous one; the tip angles, tip position
//! and dissipation per step, and the loop's width, dead band and energy per cycle.
//!
//! The loop is the library's (`cannula::mechanics::friction::hysteresis`); this module
//! parses the arguments, prints, draws and writes.

use std::fmt::Write as _;
use std::path::PathBuf;

use cannula::mechanics::friction::{
    hysteresis, relative_tip_angle, FrictionOptions, FrictionSolver, HysteresisLoop, HysteresisSpec,
};
use cannula::model::Friction;
use cannula::Model;
use clap::Args;
use plotters::prelude::SeriesLabelPosition;
use serde_json::json;

use super::{configuration, load_input, tube_label, CONFIGURATION_HOLDS};
use crate::error::CliError;
use crate::outdir::publish;
use crate::output::{ensure_finite, fixed};
use crate::plot::{render, Line, LineChart, PALETTE};

/// Arguments of `cannula hysteresis`.
#[derive(Debug, Args)]
pub struct HysteresisArgs {
    /// Input file (.toml or .json) with a [configuration] and, for a loop, a [friction]
    pub file: PathBuf,
    /// The tube whose rotation input is cycled (1 = innermost)
    #[arg(long, value_name = "K")]
    pub tube: usize,
    /// Amplitude A of the cycle (rad; degrees with --degrees)
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Cycles C
    #[arg(long, value_name = "C", default_value_t = 1)]
    pub cycles: usize,
    /// Largest input step S (rad; degrees with --degrees) [default: 0.01 rad]
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// --amplitude and --step in degrees; the summary and the plot show degrees (the JSON
    /// stays in radians)
    #[arg(long)]
    pub degrees: bool,
    /// Print the loop as JSON instead of a summary
    #[arg(long)]
    pub json: bool,
    /// Write hysteresis.svg and hysteresis.png (the loop: input against ψ_N − ψ_1 at the tip)
    /// into DIR
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// The files `--plot DIR` writes.
const PLOT_FILES: [&str; 2] = ["hysteresis.svg", "hysteresis.png"];

/// Runs `cannula hysteresis`; returns the text for standard output.
pub fn run(args: &HysteresisArgs) -> Result<String, CliError> {
    if args.json && args.degrees {
        return Err(CliError::flag(
            "degrees",
            "the JSON is in radians: give --degrees without --json",
        ));
    }
    let scale = if args.degrees { 1f64.to_radians() } else { 1.0 };
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let config = configuration(&file, &label, CONFIGURATION_HOLDS, "hysteresis")?;
    let friction = match &file.model {
        Model::Friction(f) => *f,
        Model::Torsion => Friction::default(),
        other => {
            return Err(CliError::new(format!(
                "{label}: `cannula hysteresis` runs the friction model, which has no external \
                 loads; the file gives {}",
                other.description()
            )))
        }
    };
    if args.tube == 0 {
        return Err(CliError::flag("tube", "tubes count from 1"));
    }
    let mut spec = HysteresisSpec::new(args.tube - 1, args.amplitude * scale);
    spec.cycles = args.cycles;
    if let Some(step) = args.step {
        spec.step = step * scale;
    }
    let options = FrictionOptions {
        frictionless: args.solver.options()?,
        ..FrictionOptions::default()
    };
    let mut solver = FrictionSolver::new(friction, options).map_err(|source| CliError::Solve {
        file: label.clone(),
        source,
    })?;
    let result = hysteresis(&mut solver, &file.robot, config, &spec).map_err(|e| match e {
        cannula::mechanics::friction::HysteresisError::Input { key, problem } => {
            CliError::flag(key, problem)
        }
        other => CliError::new(format!("{label}: {other}")),
    })?;
    check_finite(&label, &result)?;

    let plots = match &args.plot {
        Some(_) => Some(plot_files(&label, &result, &spec, args.degrees)?),
        None => None,
    };
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&result, &spec, &friction))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let tube = tube_label(&file, spec.tube);
        summary(&label, &tube, &result, &spec, &friction, args)
    };
    if let (Some(dir), Some(files)) = (&args.plot, plots) {
        publish(dir, &PLOT_FILES, &files)?;
    }
    Ok(text)
}

/// Refuses a loop with a number that is not finite.
fn check_finite(label: &str, l: &HysteresisLoop) -> Result<(), CliError> {
    ensure_finite(&format!("{label}: the hysteresis loop"), l.numbers())
}

/// The `--json` report (CONVENTIONS' keys, docs/hysteresis.md): `points`, `width`,
/// `dead_band`, `dissipated_energy`, plus `input_work` and the settings.
fn json_report(l: &HysteresisLoop, spec: &HysteresisSpec, f: &Friction) -> serde_json::Value {
    let points: Vec<_> = l
        .points
        .iter()
        .map(|p| {
            json!({
                "rotation": p.rotation,
                "tip_angles": p.tip_angles,
                "tip_position": p.tip_position,
                "dissipation": p.dissipation,
                "input_torque": p.input_torque,
            })
        })
        .collect();
    json!({
        "tube": spec.tube + 1,
        "amplitude": spec.amplitude,
        "cycles": spec.cycles,
        "step": spec.step,
        "torque_per_length": f.torque_per_length,
        "moment_jump_coefficient": f.moment_jump_coefficient,
        "points": points,
        "width": l.width,
        "dead_band": l.dead_band,
        "dissipated_energy": l.dissipated_energy,
        "input_work": l.input_work,
    })
}

/// The summary: the settings, the loop's measures and the range of its output.
fn summary(
    label: &str,
    tube: &str,
    l: &HysteresisLoop,
    spec: &HysteresisSpec,
    f: &Friction,
    args: &HysteresisArgs,
) -> String {
    let angle = |x: f64| match args.degrees {
        true => format!("{}°", fixed(x.to_degrees(), 4)),
        false => format!("{} rad ({}°)", fixed(x, 6), fixed(x.to_degrees(), 3)),
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{label}: {tube}'s rotation input cycled ±{} in {} steps, {} cycle{}",
        angle(spec.amplitude),
        l.points.len() - 1,
        spec.cycles,
        if spec.cycles == 1 { "" } else { "s" }
    );
    let _ = writeln!(
        out,
        "friction: τ = {} N·m/m, μ_c = {}, from the \"{}\" state{}",
        f.torque_per_length,
        f.moment_jump_coefficient,
        f.initial.key(),
        if f.is_zero() {
            " (none: the file has no [friction], so the loop is closed)"
        } else {
            ""
        }
    );
    let ys: Vec<f64> = l
        .points
        .iter()
        .map(|p| relative_tip_angle(&p.tip_angles))
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    let _ = writeln!(
        out,
        "tip output ψ_N − ψ_1 from {} to {}",
        angle(lo),
        angle(hi)
    );
    let _ = writeln!(
        out,
        "loop width (last cycle, input at equal output): {}",
        angle(l.width)
    );
    let _ = writeln!(
        out,
        "dead band after the last reversal: {} (to within one step)",
        angle(l.dead_band)
    );
    let _ = writeln!(
        out,
        "energy dissipated over the last cycle: {} J{}",
        sci(l.dissipated_energy),
        l.input_work
            .map_or(String::new(), |w| format!(" (actuator work {} J)", sci(w)))
    );
    if let Some(dir) = &args.plot {
        let _ = writeln!(
            out,
            "wrote {} and {}",
            crate::destination::shown(&dir.join(PLOT_FILES[0])),
            crate::destination::shown(&dir.join(PLOT_FILES[1]))
        );
    }
    out
}

fn sci(x: f64) -> String {
    format!("{x:.4e}")
}

/// `hysteresis.svg` and `hysteresis.png`: the input against ψ_N − ψ_1 at the tip, the
/// first leg, then each falling and rising leg in its own colour.
fn plot_files(
    label: &str,
    l: &HysteresisLoop,
    spec: &HysteresisSpec,
    degrees: bool,
) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let unit = |x: f64| if degrees { x.to_degrees() } else { x };
    let u = if degrees { "°" } else { "rad" };
    let points: Vec<(f64, f64)> = l
        .points
        .iter()
        .map(|p| (unit(p.rotation), unit(relative_tip_angle(&p.tip_angles))))
        .collect();
    let r0 = l.points[0].rotation;
    let mut lines = Vec::new();
    let (mut start, mut leg) = (0usize, 0usize);
    for k in 1..points.len() {
        let at_turn = (l.points[k].rotation - r0).abs() >= spec.amplitude * (1.0 - 1e-12);
        if at_turn || k == points.len() - 1 {
            let name = match leg {
                0 => "first leg".to_owned(),
                n if n % 2 == 1 => format!("falling, cycle {}", n.div_ceil(2)),
                n => format!("rising, cycle {}", n / 2),
            };
            lines.push(Line {
                name,
                points: points[start..=k].to_vec(),
                color: PALETTE[leg.min(1) + (leg > 0 && leg % 2 == 0) as usize],
            });
            start = k;
            leg += 1;
        }
    }
    let chart = LineChart {
        title: format!("Hysteresis loop of tube {}", spec.tube + 1),
        x_label: format!("tube {}'s rotation input ({u})", spec.tube + 1),
        y_label: format!("ψ_N − ψ_1 at the tip ({u})"),
        lines,
        subtitle: Some(label.to_owned()),
        legend_at: SeriesLabelPosition::UpperLeft,
    };
    let r = render(&chart)
        .map_err(|e| CliError::new(format!("hysteresis: cannot draw the plot: {e}")))?;
    Ok(vec![
        (PLOT_FILES[0].to_owned(), r.svg.into_bytes()),
        (PLOT_FILES[1].to_owned(), r.png),
    ])
}
