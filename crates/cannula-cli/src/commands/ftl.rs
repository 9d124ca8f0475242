//! `cannula ftl FILE`: the follow-the-leader analysis of the file's `[deployment]`: the error
//! E of eq. 14 and where it is reached, the exact-FTL verdict of Sec. IV–V, λ of eq. 13, the
//! eq. 10 residual and the snaps found along the deployment.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cannula::ftl::{analyze, ExactCase, FtlReport};
use cannula::geometry::{sample_arc_length, DenseCurve};
use cannula::io::InputFile;
use cannula::model::{Friction, Loads};
use cannula::{Backbone, Deployment, Equilibrium, Model};
use serde_json::{json, Value};

use super::{load_input, missing_table};
use crate::error::CliError;
use crate::output::{ensure_finite, exact, fixed, reading_length, tube_count, write_file};
use crate::shapes::{ShapeTable, ShapesFormat};

/// Arguments of `cannula ftl`.
#[derive(Debug, clap::Args)]
pub struct FtlArgs {
    /// Input file (.toml or .json) with the tubes and a [deployment]
    pub file: PathBuf,
    /// Print the result as JSON (stable keys: docs/json-output.md) instead of a summary
    #[arg(long)]
    pub json: bool,
    /// Also write profile.csv (t,d) and worst_shapes.csv (the worst pair's two shapes) to
    /// this directory, created if needed
    #[arg(long, value_name = "DIR")]
    pub csv: Option<PathBuf>,
    /// Also write every shape of the deployment, one row per sample (step,t,s,x,y,z; each
    /// shape's last row is its tip), to OUT: CSV, JSON or NumPy .npz by the extension, `-`
    /// for CSV on standard output
    #[arg(long, value_name = "OUT")]
    pub shapes: Option<PathBuf>,
    /// With --shapes: add each sample's frame R(s), columns r11..r33 (row i, column j)
    #[arg(long, requires = "shapes")]
    pub frames: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// Header of `profile.csv`: time t_k and d(t_k) (m).
pub const PROFILE_HEADER: &str = "t,d";
/// Header of `worst_shapes.csv`: shape 1 (at t1) or 2 (at t2), its time, arc length and
/// position (m).
pub const SHAPES_HEADER: &str = "shape,t,s,x,y,z";

/// Runs `cannula ftl`; returns the text for standard output.
pub fn run(args: &FtlArgs) -> Result<String, CliError> {
    let options = args.solver.options()?;
    let shapes_format = args
        .shapes
        .as_deref()
        .map(ShapesFormat::for_path)
        .transpose()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let holds = "with `steps`, `samples` and `[[deployment.waypoints]]`";
    let deployment = file
        .deployment
        .as_ref()
        .ok_or_else(|| missing_table(&label, "deployment", holds, "ftl"))?;

    let start = Instant::now();
    let fail = |source| CliError::Deployment {
        file: label.clone(),
        source,
    };
    let report = analyze(&file.robot, deployment, &file.model, &options).map_err(fail)?;
    let elapsed = start.elapsed();
    let shapes = match (&args.shapes, shapes_format) {
        (Some(path), Some(format)) => {
            let table = ShapeTable::new(
                &report.run.times,
                &report.run.solutions,
                deployment.samples,
                args.frames,
            );
            ensure_finite(
                &format!("{label}: a shape of the deployment"),
                table.numbers(),
            )?;
            Some((path.clone(), table.rows(), table.encode(format)?))
        }
        _ => None,
    };
    finish(args, &label, &file, deployment, &report, shapes, elapsed)
}

/// The `--shapes` output: its path, its rows and its bytes.
type ShapesOut = Option<(PathBuf, usize, Vec<u8>)>;

/// Output of `cannula ftl` for an analysis with the shapes of either model.
fn finish<S: Equilibrium>(
    args: &FtlArgs,
    label: &str,
    file: &InputFile,
    deployment: &Deployment,
    report: &FtlReport<S>,
    shapes: ShapesOut,
    elapsed: Duration,
) -> Result<String, CliError> {
    let what = format!("{label}: the follow-the-leader error");
    ensure_finite(
        &what,
        std::iter::once(&report.error.value)
            .chain(&report.error.profile)
            .chain(&report.run.times)
            .chain(report.unloaded_error().map(|u| &u.value)),
    )?;

    // Everything is computed before anything is written.
    let files = match &args.csv {
        Some(dir) => csv_files(dir, report, deployment.samples, label)?,
        None => Vec::new(),
    };
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(report, deployment, &file.model))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let written: Vec<(&Path, usize)> = files
            .iter()
            .map(|(p, text)| (p.as_path(), text.lines().count().saturating_sub(1)))
            .chain(shapes.iter().map(|(p, rows, _)| (p.as_path(), *rows)))
            .collect();
        summary(label, file, deployment, report, elapsed, &written)
    };
    if let Some(dir) = &args.csv {
        crate::outdir::write_in(dir, &files)?;
    }
    if let Some((path, _, bytes)) = &shapes {
        write_file(path, bytes)?;
    }
    Ok(text)
}

/// Contents of `profile.csv` and, when there is a worst pair, `worst_shapes.csv`.
fn csv_files<S: Equilibrium>(
    dir: &Path,
    report: &FtlReport<S>,
    samples: usize,
    label: &str,
) -> Result<Vec<(PathBuf, String)>, CliError> {
    let mut profile = String::with_capacity(48 * report.run.times.len());
    profile.push_str(PROFILE_HEADER);
    profile.push('\n');
    for (t, d) in report.run.times.iter().zip(&report.error.profile) {
        let _ = writeln!(profile, "{},{}", exact(*t), exact(*d));
    }
    let mut files = vec![(dir.join("profile.csv"), profile)];
    if let Some(w) = report.error.worst {
        let mut shapes = String::with_capacity(2 * 96 * samples);
        shapes.push_str(SHAPES_HEADER);
        shapes.push('\n');
        for (shape, k, t) in [(1, w.k1, w.t1), (2, w.k2, w.t2)] {
            let b = sample(&report.run.solutions[k], samples);
            ensure_finite(
                &format!("{label}: the shape at t = {t}"),
                b.s.iter().chain(b.position.iter().flat_map(|p| p.iter())),
            )?;
            for (s, p) in b.s.iter().zip(&b.position) {
                let _ = writeln!(
                    shapes,
                    "{shape},{},{},{},{},{}",
                    exact(t),
                    exact(*s),
                    exact(p.x),
                    exact(p.y),
                    exact(p.z)
                );
            }
        }
        files.push((dir.join("worst_shapes.csv"), shapes));
    }
    Ok(files)
}

/// `count` evenly spaced samples of a shape of either model, ends included.
pub fn sample<C: DenseCurve>(curve: &C, count: usize) -> Backbone {
    let l = curve.length();
    let s: Vec<f64> = (0..count).map(|m| sample_arc_length(l, m, count)).collect();
    let mut position = Vec::with_capacity(count);
    curve.sample_positions(count, &mut position);
    Backbone { s, position }
}

/// A stable name for the Sec. V.D case of the tube set.
pub fn case_name(case: Option<ExactCase>) -> Option<&'static str> {
    case.map(ExactCase::name)
}

/// The `--json` report: the stable keys of docs/json-output.md and a few more.
fn json_report<S>(report: &FtlReport<S>, deployment: &Deployment, model: &Model) -> Value {
    let ex = &report.exact;
    let mut v = json!({
        "ftl_error": report.error.value,
        "worst": report.error.worst,
        "exact": {
            "possible": ex.possible,
            "reason": ex.reason,
            "case": case_name(ex.case),
            "eq10_residual": ex.eq10_residual,
        },
        "bifurcation_parameter": ex.bifurcation_parameter,
        "bifurcation_margin": ex.bifurcation_margin,
        "snaps": report.run.snaps,
        "refined_steps": report.run.refined_steps,
        "stability": report.run.stability,
        "profile": {
            "t": report.run.times,
            "d": report.error.profile,
        },
        "steps": deployment.steps,
        "samples": deployment.samples,
    });
    baseline_entries(&mut v, report, model);
    // Only where there are some, so that the reports of resolved runs stay as they were.
    if !report.run.unresolved_steps.is_empty() {
        v["unresolved_steps"] = json!(report.run.unresolved_steps);
    }
    v
}

/// The JSON entries of the baseline analysis without the model's extra effect:
/// `unloaded_ftl_error` under loads, `frictionless_ftl_error` under friction (E of the same
/// deployment in the torsion model); under friction also `friction_effect`, where the two
/// profiles d(t) differ most (docs/friction.md).
pub fn baseline_entries<S>(v: &mut Value, report: &FtlReport<S>, model: &Model) {
    let (Some(name), Some(u)) = (model.baseline_name(), report.unloaded_error()) else {
        return;
    };
    v[format!("{name}_ftl_error")] = json!(u.value);
    if let (Model::Friction(_), Some((k, d0))) = (model, report.largest_difference()) {
        v["friction_effect"] = json!({
            "t": report.run.times[k],
            "d": report.error.profile[k],
            "frictionless_d": d0,
        });
    }
}

/// A number for reading: three significant digits, with an exponent when very small or
/// large.
pub fn reading_number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        fixed(x, decimals)
    } else {
        format!("{x:.2e}")
    }
}

/// `t` for reading, 4 decimals.
fn time(t: f64) -> String {
    fixed(t, 4)
}

/// The lines about λ of eq. 13.
pub fn lambda_line(lambda: Option<f64>, margin: Option<f64>) -> String {
    let quarter = PI * PI / 4.0;
    match (lambda, margin) {
        (Some(l), Some(m)) if m > 0.0 => format!(
            "bifurcation parameter λ = {} (eq. 13), {} below π²/4 = {}: no bifurcation",
            fixed(l, 4),
            fixed(m, 4),
            fixed(quarter, 4)
        ),
        (Some(l), Some(m)) => format!(
            "bifurcation parameter λ = {} (eq. 13), {} above π²/4 = {}: the opposed \
             configuration can bifurcate and snap",
            fixed(l, 4),
            fixed(-m, 4),
            fixed(quarter, 4)
        ),
        (Some(l), None) => format!("bifurcation parameter λ = {} (eq. 13)", fixed(l, 4)),
        _ => "bifurcation parameter λ: does not apply (eq. 13 is for two tubes)".to_owned(),
    }
}

/// The lines about snaps: never hidden. A snap is a jump of the solution that bisecting the
/// step does not remove (docs/stability.md, "Snaps along a deployment").
pub fn snap_lines<S>(out: &mut String, report: &FtlReport<S>, steps: usize) {
    let run = &report.run;
    let snaps = &run.snaps;
    let refined = run.refined_steps.len();
    let refined_note = if refined > 0 {
        format!(
            "; {refined} step{} with a large change of twist, bisected and found continuous",
            if refined == 1 { "" } else { "s" }
        )
    } else {
        String::new()
    };
    let unresolved = unresolved_note(&run.unresolved_steps, steps);
    if snaps.is_empty() && unresolved.is_empty() {
        let _ = writeln!(
            out,
            "snaps: none (the solution moved continuously from step to step{refined_note})"
        );
        return;
    }
    if snaps.is_empty() {
        let _ = writeln!(
            out,
            "snaps: none found, but the steps are TOO COARSE TO RULE SNAPS OUT{unresolved}"
        );
        return;
    }
    let _ = writeln!(
        out,
        "snaps: {} — the solution JUMPED to another equilibrium (E includes the jump{}{refined_note}):",
        snaps.len(),
        if snaps.len() == 1 { "" } else { "s" }
    );
    for s in snaps {
        let prev = s.step.saturating_sub(1) as f64 / steps as f64;
        let mut line = format!(
            "  at step {} of {steps} (t = {} → {}): a tube's twist changed by {} rad ({}°)",
            s.step,
            time(prev),
            time(s.t),
            fixed(s.jump, 3),
            fixed(s.jump.to_degrees(), 1)
        );
        if s.resolved {
            let _ = write!(
                line,
                "; located between t = {} and {} (jump {} rad)",
                fixed(s.between[0], 7),
                fixed(s.between[1], 7),
                fixed(s.located_jump, 3)
            );
        } else {
            line.push_str(
                "; the steps are TOO COARSE TO TELL whether this is a snap (the bisection of \
                 the step ran out of its budget or a refined solve failed): use more steps",
            );
        }
        if s.determinant_sign_change {
            line.push_str("; the shooting Jacobian's determinant changed sign");
        }
        let _ = writeln!(out, "{line}");
    }
    if !unresolved.is_empty() {
        let _ = writeln!(
            out,
            "  the steps are too coarse to rule out other snaps{unresolved}"
        );
    }
}

/// Where the steps are too coarse to rule snaps out (`DeploymentRun::unresolved_steps`):
/// empty when nowhere, else the steps and what to do.
fn unresolved_note(unresolved: &[usize], steps: usize) -> String {
    if unresolved.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = unresolved.iter().take(10).map(usize::to_string).collect();
    let more = match unresolved.len() {
        n if n > 10 => format!(", and {} more", n - 10),
        _ => String::new(),
    };
    format!(
        " at {} of {steps} steps ({}{more}): each moves an input by more than {} rad (a \
         rotation, or an extension times the largest precurvature) or could not be bisected \
         to the end, so a jump can hide in it; use more steps (docs/stability.md, \"Snaps \
         along a deployment\")",
        unresolved.len(),
        shown.join(", "),
        cannula::ftl::RESOLVED_MOTION
    )
}

/// The line about stability along the deployment (docs/stability.md).
pub fn stability_line<S>(out: &mut String, report: &FtlReport<S>, steps: usize) {
    let Some(st) = &report.run.stability else {
        let _ = writeln!(out, "stability: not tested (docs/stability.md)");
        return;
    };
    let t = st.least_measure_step as f64 / steps as f64;
    if st.unstable_steps.is_empty() {
        let _ = writeln!(
            out,
            "stability: every step stable (Jacobi test); smallest stability measure {} at step \
             {} (t = {})",
            fixed(st.least_measure, 4),
            st.least_measure_step,
            time(t)
        );
    } else {
        let shown: Vec<String> = st
            .unstable_steps
            .iter()
            .take(10)
            .map(|k| k.to_string())
            .collect();
        let more = st.unstable_steps.len().saturating_sub(10);
        let _ = writeln!(
            out,
            "stability: UNSTABLE at {} step{} ({}{}): the deployment passes onto an unstable \
             branch from step {}; smallest stability measure {} at step {} (t = {})",
            st.unstable_steps.len(),
            if st.unstable_steps.len() == 1 {
                ""
            } else {
                "s"
            },
            shown.join(", "),
            if more > 0 {
                format!(", and {more} more")
            } else {
                String::new()
            },
            st.unstable_steps[0],
            fixed(st.least_measure, 4),
            st.least_measure_step,
            time(t)
        );
    }
}

fn summary<S: Equilibrium>(
    label: &str,
    file: &InputFile,
    deployment: &Deployment,
    report: &FtlReport<S>,
    elapsed: Duration,
    written: &[(&Path, usize)],
) -> String {
    let mut out = String::new();
    let tubes = tube_count(file.robot.len());
    let final_length = report
        .run
        .solutions
        .last()
        .map(|s| s.length())
        .unwrap_or(0.0);
    let _ = writeln!(
        out,
        "{label}: {tubes}, deployment through {} waypoints to a robot length of {}",
        deployment.waypoints.len(),
        reading_length(final_length)
    );
    let e = &report.error;
    let _ = writeln!(
        out,
        "follow-the-leader error E = {} (eq. 14)",
        reading_length(e.value)
    );
    match e.worst {
        Some(w) => {
            let _ = writeln!(
                out,
                "  reached between the shapes at t1 = {} and t2 = {} (steps {} and {}), at arc \
                 length s = {} mm",
                time(w.t1),
                time(w.t2),
                w.k1 + 1,
                w.k2 + 1,
                fixed(w.s * 1e3, 2)
            );
        }
        None => {
            let _ = writeln!(out, "  no two shapes of non-zero length to compare");
        }
    }
    match &file.model {
        Model::Loaded(loads) => loaded_lines(&mut out, report, loads),
        Model::Friction(friction) => friction_lines(&mut out, report, friction),
        _ => {}
    }
    let ex = &report.exact;
    verdict_lines(&mut out, ex);
    let _ = writeln!(
        out,
        "{}",
        lambda_line(ex.bifurcation_parameter, ex.bifurcation_margin)
    );
    let _ = writeln!(
        out,
        "eq. 10 residual: {} 1/m per unit of t (0 for exact follow-the-leader)",
        reading_number(ex.eq10_residual)
    );
    snap_lines(&mut out, report, deployment.steps);
    stability_line(&mut out, report, deployment.steps);
    for (path, rows) in written {
        let _ = writeln!(
            out,
            "wrote {} ({rows} rows)",
            crate::destination::shown(path)
        );
    }
    let _ = writeln!(
        out,
        "{} steps × {} samples in {:.3} s",
        deployment.steps,
        deployment.samples,
        elapsed.as_secs_f64()
    );
    out
}

/// What the loads are and what they do to E.
pub fn loaded_lines<S>(out: &mut String, report: &FtlReport<S>, loads: &Loads) {
    let _ = writeln!(
        out,
        "under loads ({}), acting at every step (the tip force and moment follow the tip)",
        loads_summary(loads)
    );
    if let Some(u) = report.unloaded_error() {
        let _ = writeln!(
            out,
            "  without them E = {}; the loads add {}",
            reading_length(u.value),
            reading_length(report.error.value - u.value)
        );
    }
    let _ = writeln!(
        out,
        "  the exact-FTL verdict below is that of the unloaded model"
    );
}

/// What the friction is and what it does to E.
pub fn friction_lines<S>(out: &mut String, report: &FtlReport<S>, friction: &Friction) {
    let _ = writeln!(
        out,
        "under friction (τ = {} N·m/m, μ_c = {}), every step reached from the previous one \
         from the \"{}\" state",
        reading_number(friction.torque_per_length),
        reading_number(friction.moment_jump_coefficient),
        friction.initial.key()
    );
    if let Some(u) = report.unloaded_error() {
        let _ = writeln!(
            out,
            "  without it E = {}; friction changes E by {}",
            reading_length(u.value),
            reading_length(report.error.value - u.value)
        );
    }
    if let Some((k, d0)) = report.largest_difference() {
        let _ = writeln!(
            out,
            "  d(t) differs most at t = {} (step {}): {} with friction, {} without",
            time(report.run.times[k]),
            k + 1,
            reading_length(report.error.profile[k]),
            reading_length(d0)
        );
    }
    let _ = writeln!(
        out,
        "  the exact-FTL verdict below is that of the frictionless model"
    );
}

/// The vectors of the `[loads]` table, each with its name for reading and its unit.
pub fn load_vectors(loads: &Loads) -> [(&'static str, &nalgebra::Vector3<f64>, &'static str); 4] {
    [
        ("tip force", &loads.tip_force, "N"),
        ("tip moment", &loads.tip_moment, "N·m"),
        ("distributed force", &loads.distributed_force, "N/m"),
        ("gravity", &loads.gravity, "m/s²"),
    ]
}

/// The non-zero loads in one line.
pub fn loads_summary(loads: &Loads) -> String {
    let v = |x: &nalgebra::Vector3<f64>| {
        format!(
            "[{}, {}, {}]",
            reading_number(x.x),
            reading_number(x.y),
            reading_number(x.z)
        )
    };
    let mut parts = Vec::new();
    for (name, x, unit) in load_vectors(loads) {
        if *x != nalgebra::Vector3::zeros() {
            parts.push(format!("{name} {} {unit}", v(x)));
        }
    }
    for p in &loads.point_forces {
        parts.push(format!(
            "point force {} N at s = {}",
            v(&p.force),
            reading_length(p.s)
        ));
    }
    parts.join(", ")
}

/// The exact-FTL verdict as two lines of the human summary.
pub fn verdict_lines(out: &mut String, ex: &cannula::ftl::ExactVerdict) {
    let _ = writeln!(
        out,
        "exact follow-the-leader (Sec. IV–V): {}",
        if ex.possible { "yes" } else { "no" }
    );
    let _ = writeln!(out, "  {}", ex.reason);
}
