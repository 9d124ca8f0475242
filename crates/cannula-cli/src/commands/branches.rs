//! `cannula branches FILE --tube K`: every equilibrium of the file's configuration as tube K's
//! rotation input runs over a full turn (the S-curve), labelled stable or not, with its folds
//! and where a rotation past a fold snaps to (docs/branches.md).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cannula::analysis::stability::{branches, Branches, StabilityError};
use serde_json::{json, Value};

use super::{configuration, load_input, tube_label, CONFIGURATION_HOLDS};
use crate::error::CliError;
use crate::outdir::publish;
use crate::output::{ensure_finite, fixed};
use crate::plot::render;
use crate::scurve::SCurve;

/// Arguments of `cannula branches`.
#[derive(Debug, clap::Args)]
pub struct BranchesArgs {
    /// Input file (.toml or .json) with the tubes and a [configuration]
    pub file: PathBuf,
    /// The tube whose rotation input runs over a full turn (1-based, innermost first)
    #[arg(long, value_name = "K")]
    pub tube: usize,
    /// Points along the curve (one period of tube K's relative tip angle)
    #[arg(long, value_name = "N", default_value_t = 360)]
    pub points: usize,
    /// Print the result as JSON (keys of docs/branches.md) instead of a summary
    #[arg(long)]
    pub json: bool,
    /// Give the summary's angles (rotation inputs at the folds, tip angles) in degrees
    /// only; the JSON is in radians
    #[arg(long, conflicts_with = "json")]
    pub degrees: bool,
    /// Also draw the S-curve (branches.svg, branches.png) into this folder, created if needed
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// Most points along the curve (each is one integration of the equilibrium).
pub const MAX_POINTS: usize = 100_000;

/// The files `--plot` writes.
const FILES: [&str; 2] = ["branches.svg", "branches.png"];

/// Runs `cannula branches`; returns the text for standard output.
pub fn run(args: &BranchesArgs) -> Result<String, CliError> {
    if !(2..=MAX_POINTS).contains(&args.points) {
        return Err(CliError::flag(
            "points",
            format!("must be between 2 and {MAX_POINTS}, got {}", args.points),
        ));
    }
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let n = file.robot.len();
    if args.tube == 0 || args.tube > n {
        return Err(CliError::flag(
            "tube",
            format!("must be a tube of the file, 1 to {n}, got {}", args.tube),
        ));
    }
    let config = configuration(&file, &label, CONFIGURATION_HOLDS, "branches")?;
    let start = Instant::now();
    let curve = branches(
        &file.robot,
        config,
        args.tube - 1,
        args.points,
        &file.model,
        &options,
    )
    .map_err(|e| stability_error(&label, e))?;
    let elapsed = start.elapsed();
    check_finite(&label, &curve)?;

    let key = config.rotation.key();
    let files = match &args.plot {
        Some(_) => {
            let fig = SCurve::new(&curve, &tube_label(&file, args.tube - 1), key);
            let r = render(&fig).map_err(|e| CliError::new(format!("branches: plot: {e}")))?;
            vec![
                (FILES[0].to_owned(), r.svg.into_bytes()),
                (FILES[1].to_owned(), r.png),
            ]
        }
        None => Vec::new(),
    };
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&curve, key))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let angles = if args.degrees {
            Angles::Degrees
        } else {
            Angles::Both
        };
        summary(
            &label,
            &file,
            &curve,
            key,
            angles,
            elapsed,
            args.plot.as_deref(),
        )
    };
    if let Some(dir) = &args.plot {
        publish(dir, &FILES, &files)?;
    }
    Ok(text)
}

/// The error of a stability analysis, naming the file.
pub fn stability_error(label: &str, e: StabilityError) -> CliError {
    match e {
        StabilityError::Solve(source) => CliError::Solve {
            file: label.to_owned(),
            source,
        },
        other => CliError::new(format!("{label}: {other}")),
    }
}

fn check_finite(label: &str, c: &Branches) -> Result<(), CliError> {
    let what = format!("{label}: the equilibrium curve");
    let tips = |t: &[Option<f64>]| t.iter().flatten().copied().collect::<Vec<_>>();
    let mut all = Vec::new();
    for p in &c.points {
        all.extend([p.rotation, p.energy, p.measure]);
        all.extend(tips(&p.tip_angles));
    }
    for f in &c.folds {
        all.push(f.rotation);
        all.extend(tips(&f.tip_angles));
    }
    for s in &c.snaps {
        all.extend([s.rotation, s.tip_jump]);
        all.extend(tips(&s.to_tip_angles));
    }
    ensure_finite(&what, all.iter())
}

/// The `--json` report (docs/branches.md, "Branches", and a few more keys).
fn json_report(c: &Branches, key: &str) -> Value {
    json!({
        "tube": c.tube + 1,
        "input": key,
        "points": c.points,
        "folds": c.folds,
        "snaps": c.snaps.iter().map(|s| json!({
            "fold": s.fold,
            "rotation": s.rotation,
            "to_tip_angles": s.to_tip_angles,
            "tip_jump": s.tip_jump,
        })).collect::<Vec<_>>(),
        "monotone": c.folds.is_empty(),
    })
}

/// How the summary writes an angle.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Angles {
    /// `2.7925 rad (160.0°)`.
    Both,
    /// `160.00°` (`--degrees`).
    Degrees,
}

impl Angles {
    /// Angle `x` (rad) as this style writes it.
    fn show(self, x: f64) -> String {
        match self {
            Angles::Both => format!("{} rad ({}°)", fixed(x, 4), fixed(x.to_degrees(), 1)),
            Angles::Degrees => format!("{}°", fixed(x.to_degrees(), 2)),
        }
    }
}

fn summary(
    label: &str,
    file: &cannula::io::InputFile,
    c: &Branches,
    key: &str,
    angles: Angles,
    elapsed: Duration,
    plot: Option<&std::path::Path>,
) -> String {
    let mut out = String::new();
    let k = tube_label(file, c.tube);
    let stable = c.points.iter().filter(|p| p.stable).count();
    let _ = writeln!(
        out,
        "{label}: equilibria as {k}'s `{key}` runs over a full turn, the other inputs fixed"
    );
    let _ = writeln!(
        out,
        "{} points along one period of the curve: {stable} stable, {} UNSTABLE",
        c.points.len(),
        c.points.len() - stable
    );
    if c.folds.is_empty() {
        let _ = writeln!(
            out,
            "folds: none: the curve is monotone, one stable equilibrium for every rotation of \
             {k}, no snap"
        );
    } else {
        let _ = writeln!(
            out,
            "folds: {} (stability changes there; a rotation past a fold SNAPS):",
            c.folds.len()
        );
        for (i, f) in c.folds.iter().enumerate() {
            let mut line = format!(
                "  fold {} at {k}'s input {}",
                i + 1,
                angles.show(f.rotation)
            );
            if let Some(s) = c.snaps.iter().find(|s| s.fold == i) {
                let _ = write!(
                    line,
                    ": snaps to the stable equilibrium with tip angle {} of {k}, the tip \
                     jumps {} mm",
                    s.to_tip_angles[c.tube]
                        .map(|a| angles.show(a))
                        .unwrap_or_else(|| "-".into()),
                    fixed(s.tip_jump * 1e3, 3)
                );
            }
            let _ = writeln!(out, "{line}");
        }
    }
    if let Some(dir) = plot {
        let _ = writeln!(
            out,
            "wrote {} and {}",
            dir.join(FILES[0]).display(),
            dir.join(FILES[1]).display()
        );
    }
    let _ = writeln!(out, "in {:.3} s", elapsed.as_secs_f64());
    out
}
