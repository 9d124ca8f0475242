//! `cannula stability FILE`: can this tube set, at the file's extensions, snap however its
//! tubes are turned? (docs/stability-command.md)

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cannula::analysis::stability::{snap_free, SnapFree};
use serde_json::{json, Value};

use super::branches::stability_error;
use super::{configuration, load_input, tube_label};
use crate::error::CliError;
use crate::output::{ensure_finite, fixed};

/// Arguments of `cannula stability`.
#[derive(Debug, clap::Args)]
pub struct StabilityArgs {
    /// Input file (.toml or .json) with the tubes and a [configuration] (its extensions and
    /// the kind of rotation input are used; the rotations themselves are not)
    pub file: PathBuf,
    /// Print the result as JSON (keys of docs/stability-command.md) instead of a summary
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// Runs `cannula stability`; returns the text for standard output.
pub fn run(args: &StabilityArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let holds = "its `extension` and the kind of rotation input";
    let config = configuration(&file, &label, holds, "stability")?;
    let start = Instant::now();
    let verdict = snap_free(&file.robot, config, &file.model, &options)
        .map_err(|e| stability_error(&label, e))?;
    let elapsed = start.elapsed();
    let present: Vec<f64> = verdict
        .worst
        .rotation
        .iter()
        .copied()
        .filter(|v| !v.is_nan())
        .collect();
    ensure_finite(
        &format!("{label}: the snap-free test"),
        present
            .iter()
            .chain([verdict.worst.measure, verdict.unstable_fraction].iter())
            .chain(verdict.critical_bifurcation_parameter.iter())
            .chain(verdict.bifurcation_parameter.iter()),
    )?;
    let key = config.rotation.key();
    Ok(if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&verdict, key))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        summary(&label, &file, &verdict, key, elapsed)
    })
}

fn nan_to_null(v: &[f64]) -> Vec<Value> {
    v.iter()
        .map(|&x| if x.is_nan() { Value::Null } else { json!(x) })
        .collect()
}

/// The `--json` report (docs/stability-command.md, "Snap-free test", and a few more keys).
fn json_report(v: &SnapFree, key: &str) -> Value {
    json!({
        "snap_free": v.snap_free,
        "worst": {
            "rotation": nan_to_null(&v.worst.rotation),
            "measure": v.worst.measure,
        },
        "critical_bifurcation_parameter": v.critical_bifurcation_parameter,
        "bifurcation_parameter": v.bifurcation_parameter,
        "unstable_fraction": v.unstable_fraction,
        "evaluations": v.evaluations,
        "input": key,
    })
}

fn summary(
    label: &str,
    file: &cannula::io::InputFile,
    v: &SnapFree,
    key: &str,
    elapsed: Duration,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{label}: can the tubes snap at these extensions, however they are turned (`{key}`)?"
    );
    if v.snap_free {
        let _ = writeln!(
            out,
            "snap-free: yes: every combination of rotations has exactly one equilibrium, and it \
             is stable"
        );
    } else {
        let _ = writeln!(
            out,
            "snap-free: NO: {}% of the equilibria are unstable; some rotations have several \
             equilibria and turning the tubes through them SNAPS",
            fixed(100.0 * v.unstable_fraction, 1)
        );
    }
    if let (Some(l), Some(c)) = (v.bifurcation_parameter, v.critical_bifurcation_parameter) {
        let _ = writeln!(
            out,
            "bifurcation parameter λ = {} (eq. 13), critical λ = {}{}: margin {} ({}%)",
            fixed(l, 4),
            fixed(c, 4),
            if key == "actuator_rotation" {
                " with the straight transmissions"
            } else {
                ""
            },
            fixed(c - l, 4),
            fixed(100.0 * (c - l) / c, 1)
        );
        if key == "rotation" {
            let _ = writeln!(
                out,
                "  (without transmissions the critical λ is π²/4 = {})",
                fixed(PI * PI / 4.0, 4)
            );
        }
    }
    let mut line = format!(
        "{}: stability measure {} at rotations",
        if v.snap_free {
            "least stable"
        } else {
            "most dangerous"
        },
        fixed(v.worst.measure, 4)
    );
    for (i, r) in v.worst.rotation.iter().enumerate() {
        if !r.is_nan() {
            let _ = write!(line, " {} = {} rad", tube_label(file, i), fixed(*r, 4));
        }
    }
    let _ = writeln!(out, "{line}");
    let _ = writeln!(
        out,
        "{} equilibria evaluated in {:.3} s",
        v.evaluations,
        elapsed.as_secs_f64()
    );
    out
}
