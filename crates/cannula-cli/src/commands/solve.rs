//! `cannula solve FILE`: the equilibrium shape of the file's `[configuration]`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cannula::mechanics::loaded::sensitivity::Sensitivity;
use cannula::{Backbone, Equilibrium, Mechanics, Model, ModelShape, ModelSolver};
use nalgebra::{DMatrix, Matrix3};
use serde_json::{json, Value};

use super::solve_loads::matrix_rows;
use super::{configuration, load_input, tube_label, CONFIGURATION_HOLDS};
use crate::error::CliError;
use crate::output::{ensure_finite, exact, fixed, tube_count, write_file};

/// Arguments of `cannula solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Input file (.toml or .json) with the tubes and a [configuration]
    pub file: PathBuf,
    /// Print the result as JSON (stable keys: docs/json-output.md) instead of a summary
    #[arg(long)]
    pub json: bool,
    /// Number of evenly spaced backbone points, ends included (JSON and CSV)
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub points: usize,
    /// Also write the sampled backbone (s, position, frame) to this CSV file (`-`: to
    /// standard output, the summary then to standard error)
    #[arg(long, value_name = "OUT.csv")]
    pub csv: Option<PathBuf>,
    /// Add `tip_compliance` (6×6) to the JSON (and the summary)
    #[arg(long)]
    pub compliance: bool,
    /// Add `actuation_jacobian` (6×2N) to the JSON (and the summary)
    #[arg(long)]
    pub jacobian: bool,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// The CSV header: arc length, position and the frame R(s) row by row.
pub const CSV_HEADER: &str = "s,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33";

/// Runs `cannula solve`; returns the text for standard output.
pub fn run(args: &SolveArgs) -> Result<String, CliError> {
    if args.points < 2 {
        return Err(CliError::flag(
            "points",
            format!("must be at least 2, got {}", args.points),
        ));
    }
    let max = cannula::model::limits::MAX_POINTS;
    cannula::model::limits::check_count(args.points, max, 13.0 * 8.0, "points")
        .map_err(|problem| CliError::flag("points", problem))?;
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let config = configuration(&file, &label, CONFIGURATION_HOLDS, "solve")?;

    let fail = |source| CliError::Solve {
        file: label.clone(),
        source,
    };
    let start = Instant::now();
    let mut solver = file.model.solver(&options).map_err(fail)?;
    let solution = solver.solve(&file.robot, config).map_err(fail)?;
    let sensitivity = match args.compliance || args.jacobian {
        true => Some(
            solver
                .sensitivity(&file.robot, config, &solution)
                .map_err(fail)?,
        ),
        false => None,
    };
    let band = match &mut solver {
        ModelSolver::Friction(s) => Some(s.band(&file.robot, config).map_err(fail)?),
        _ => None,
    };
    let elapsed = start.elapsed();

    let backbone = solution.sample(args.points);
    let frames: Vec<Matrix3<f64>> = match args.csv {
        Some(_) => backbone.s.iter().map(|&s| solution.frame(s)).collect(),
        None => Vec::new(),
    };
    check_finite(&label, &solution, &backbone, &frames, sensitivity.as_ref())?;
    if let Some(band) = &band {
        let what = format!("{label}: the friction band");
        ensure_finite(&what, super::solve_friction::band_numbers(band).iter())?;
    }
    // The torsion model has a stability test; a model without one says nothing here.
    if let Some(stability) = solution.stability().filter(|st| !st.stable) {
        let warning = unstable_warning(&label, &file.model, stability);
        match file.model.is_torsion() {
            true => eprintln!("{warning} {}", search_note(solution.stats().restarts)),
            false => eprintln!("{warning}"),
        }
    }

    let text = if args.json {
        let report = json_report(
            &file.model,
            &solution,
            &backbone,
            sensitivity.as_ref(),
            args,
        );
        let mut report = report;
        if let Some(band) = &band {
            report["friction_band"] = super::solve_friction::band_json(band);
        }
        let mut s = serde_json::to_string_pretty(&report).expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let mut s = summary(&label, &file, &solution, elapsed);
        if let Some(loads) = file.model.loads() {
            let unloaded = Model::Torsion
                .solve(&file.robot, config, &options)
                .map_err(fail)?;
            super::solve_loads::load_lines(&mut s, loads, &solution, &unloaded);
        }
        if let (Some(friction), Some(band)) = (file.model.friction(), &band) {
            super::solve_friction::friction_lines(&mut s, friction, &solution, band);
        }
        solver_line(&mut s, &file.model, solution.stats(), elapsed);
        if let Some(sens) = &sensitivity {
            super::solve_loads::sensitivity_lines(&mut s, sens, args);
        }
        s
    };
    if let Some(path) = &args.csv {
        write_file(path, csv(&backbone, &frames).as_bytes())?;
    }
    Ok(text)
}

/// Refuses to print a solution with a number that is not finite.
fn check_finite(
    label: &str,
    solution: &ModelShape,
    backbone: &Backbone,
    frames: &[Matrix3<f64>],
    sensitivity: Option<&Sensitivity>,
) -> Result<(), CliError> {
    let what = format!("{label}: the solution");
    let (tip, rot) = (solution.tip_position(), solution.tip_rotation());
    let (nb, mb) = (solution.base_force(), solution.base_moment());
    let twist = solution.base_twist();
    ensure_finite(
        &what,
        tip.iter()
            .chain(rot.iter())
            .chain(nb.iter())
            .chain(mb.iter())
            .chain(twist.iter().flatten()),
    )?;
    ensure_finite(
        &what,
        backbone
            .s
            .iter()
            .chain(backbone.position.iter().flat_map(|p| p.iter())),
    )?;
    ensure_finite(&what, frames.iter().flat_map(|r| r.iter()))?;
    if let Some(stability) = solution.stability() {
        ensure_finite(
            &format!("{label}: the stability measure"),
            std::iter::once(&stability.measure).chain(&stability.conjugate_points),
        )?;
    }
    if let Some(s) = sensitivity {
        ensure_finite(
            &format!("{label}: the tip compliance or actuation Jacobian"),
            s.tip_compliance.iter().chain(s.actuation_jacobian.iter()),
        )?;
    }
    Ok(())
}

/// The `--json` report: the stable keys of docs/json-output.md plus `length` and `stats`;
/// under loads `base_force` and `base_moment`; `tip_compliance` and `actuation_jacobian` when
/// asked for.
fn json_report(
    model: &Model,
    solution: &ModelShape,
    backbone: &Backbone,
    sensitivity: Option<&Sensitivity>,
    args: &SolveArgs,
) -> Value {
    let tip = solution.tip_position();
    let mut v = json!({
        "tip_position": [tip.x, tip.y, tip.z],
        "tip_rotation": matrix_rows(&solution.tip_rotation()),
        "base_twist": solution.base_twist(),
        "backbone": backbone,
        "stability": solution.stability(),
        "length": solution.length(),
        "stats": solution.stats(),
    });
    if model.loads().is_some() {
        let (nb, mb) = (solution.base_force(), solution.base_moment());
        v["base_force"] = json!([nb.x, nb.y, nb.z]);
        v["base_moment"] = json!([mb.x, mb.y, mb.z]);
    }
    if let Some(s) = sensitivity.filter(|_| args.compliance) {
        let c = DMatrix::from_iterator(6, 6, s.tip_compliance.iter().copied());
        v["tip_compliance"] = json!(matrix_rows(&c));
    }
    if let Some(s) = sensitivity.filter(|_| args.jacobian) {
        v["actuation_jacobian"] = json!(matrix_rows(&s.actuation_jacobian));
    }
    v
}

/// The summary's first lines: the robot, the tip, the base twist and the stability.
fn summary(
    label: &str,
    file: &cannula::io::InputFile,
    solution: &ModelShape,
    elapsed: Duration,
) -> String {
    let _ = elapsed;
    let mm = |x: f64| fixed(x * 1e3, 6);
    let n = file.robot.len();
    let mut out = String::new();
    let tubes = tube_count(n);
    let model = match &file.model {
        Model::Loaded(_) => ", loaded model (Cosserat rods)",
        Model::Friction(_) => ", friction model (torsion with friction between tubes)",
        _ => "",
    };
    let _ = writeln!(
        out,
        "{label}: {tubes}, robot length {} mm{model}",
        mm(solution.length())
    );
    let tip = solution.tip_position();
    let _ = writeln!(
        out,
        "tip position (mm):  x = {}, y = {}, z = {}",
        mm(tip.x),
        mm(tip.y),
        mm(tip.z)
    );
    let d = solution.tip_rotation().column(2).into_owned();
    let _ = writeln!(
        out,
        "tip direction:      [{}, {}, {}]",
        fixed(d.x, 9),
        fixed(d.y, 9),
        fixed(d.z, 9)
    );
    let _ = writeln!(out, "base twist u_z(0) (rad/m):");
    let labels: Vec<String> = (0..n)
        .map(|i| format!("{}:", tube_label(file, i)))
        .collect();
    let width = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    for (label, twist) in labels.iter().zip(solution.base_twist()) {
        let value = match twist {
            Some(u) => format!("{:>13}", fixed(u, 9)),
            None => "not present at s = 0 (extension <= 0)".to_owned(),
        };
        let _ = writeln!(out, "  {label:<width$}  {value}");
    }
    let _ = writeln!(
        out,
        "stability:          {}",
        solution
            .stability()
            .map_or_else(|| "not tested for this model".to_owned(), stability_text)
    );
    out
}

/// The summary's `solver:` line: iterations, the residual as the model words it, RK steps
/// and integrations, the stages of its continuation when there were any, and the wall time.
fn solver_line(out: &mut String, model: &Model, st: &cannula::mechanics::Stats, elapsed: Duration) {
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    if let Model::Friction(_) = model {
        // The grid's proximal Newton method (docs/friction.md, section 4).
        let rounds = st.continuation_stages + 1;
        let _ = writeln!(
            out,
            "solver: {} proximal Newton iteration{} ({} active-set iteration{}), last step \
             {:.2e} rad, {rounds} round{} of the point bounds, {:.3} ms",
            st.iterations,
            plural(st.iterations),
            st.integrations,
            plural(st.integrations),
            st.residual,
            plural(rounds),
            elapsed.as_secs_f64() * 1e3
        );
        return;
    }
    let (residual, stages) = match model.loads() {
        Some(_) => (
            format!("scaled residual {:.2e}", st.residual),
            (st.load_steps, "load-continuation stages"),
        ),
        None => (
            format!("residual {:.2e} rad", st.residual),
            (st.continuation_stages, "continuation stages"),
        ),
    };
    let mut line = format!(
        "solver: {} Newton iteration{}, {residual}, {} RK steps, {} integration{}",
        st.iterations,
        if st.iterations == 1 { "" } else { "s" },
        st.steps,
        st.integrations,
        if st.integrations == 1 { "" } else { "s" },
    );
    if stages.0 > 0 {
        let _ = write!(line, ", {} {}", stages.0, stages.1);
    }
    let _ = writeln!(out, "{line}, {:.3} ms", elapsed.as_secs_f64() * 1e3);
}

/// Where the conjugate points are, for reading: `s = 12.3 mm` on the robot, `12.3 mm behind
/// s = 0 (transmission)` in the held transmissions.
fn point_text(s: f64) -> String {
    if s >= 0.0 {
        format!("s = {} mm", fixed(s * 1e3, 2))
    } else {
        format!("{} mm behind s = 0 (transmission)", fixed(-s * 1e3, 2))
    }
}

/// The stability verdict of the human summary: "stable (…)" or "UNSTABLE (n conjugate points
/// at …)" (docs/stability.md).
pub fn stability_text(st: &cannula::Stability) -> String {
    if st.stable {
        return format!(
            "stable (Jacobi test: no conjugate point; stability measure {})",
            fixed(st.measure, 4)
        );
    }
    let n = st.count();
    let places: Vec<String> = st.conjugate_points.iter().map(|&s| point_text(s)).collect();
    if places.is_empty() {
        return format!(
            "UNSTABLE (at a fold: stability measure {})",
            fixed(st.measure, 4)
        );
    }
    format!(
        "UNSTABLE ({n} conjugate point{} at {}; stability measure {})",
        if n == 1 { "" } else { "s" },
        places.join(", "),
        fixed(st.measure, 4)
    )
}

/// The warning on standard error when the only equilibrium found is unstable.
fn unstable_warning(label: &str, model: &Model, st: &cannula::Stability) -> String {
    match model.loads() {
        Some(_) => format!(
            "warning: {label}: the loaded equilibrium is {}: a saddle of the elastic energy under \
             these loads, which a real robot cannot hold (it snaps or buckles). See \
             docs/stability.md.",
            stability_text(st)
        ),
        None => format!(
            "warning: {label}: no stable equilibrium was found for this configuration; the shape \
             returned is {}: a saddle of the elastic energy that a real robot cannot hold (it \
             snaps to another shape). See `cannula branches` and `cannula stability`.",
            stability_text(st)
        ),
    }
}

/// What the torsion model's solve tried before it returned an unstable equilibrium
/// (docs/stability.md, "The search for a stable equilibrium").
fn search_note(restarts: usize) -> String {
    match restarts {
        0 => "Tried: Newton from the default start only (no search over the tip angles: \
              `prefer_stable` is off, the solve was warm-started, or the scan found no start)."
            .to_owned(),
        n => format!(
            "Tried: Newton from the default start, then from {n} starts at the minima of the \
             residual on a scan of the relative tip angles (a second scan, up to 16 times as fine, \
             where the first found no stable equilibrium)."
        ),
    }
}

pub(super) fn csv(backbone: &Backbone, frames: &[Matrix3<f64>]) -> String {
    let mut out = String::with_capacity(256 * backbone.s.len());
    out.push_str(CSV_HEADER);
    out.push('\n');
    for ((s, p), r) in backbone.s.iter().zip(&backbone.position).zip(frames) {
        let mut fields = vec![exact(*s), exact(p.x), exact(p.y), exact(p.z)];
        for i in 0..3 {
            for j in 0..3 {
                fields.push(exact(r[(i, j)]));
            }
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_verdict_names_every_conjugate_point() {
        let st = cannula::Stability {
            stable: false,
            conjugate_points: vec![-0.01, 0.0123],
            measure: -0.25,
        };
        let text = stability_text(&st);
        assert_eq!(
            text,
            "UNSTABLE (2 conjugate points at 10.00 mm behind s = 0 (transmission), \
             s = 12.30 mm; stability measure -0.2500)"
        );
        let warning = unstable_warning("f.toml", &Model::Torsion, &st);
        assert!(warning.starts_with("warning: f.toml: no stable equilibrium"));
        let st = cannula::Stability::trivial();
        assert!(stability_text(&st).starts_with("stable (Jacobi test"));
    }
}
