//! `cannula solve` with `[loads]`, `--compliance` or `--jacobian`: the loaded model
//! (docs/loads.md "External loads"). Without them `solve` keeps the torsion model.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use cannula::io::InputFile;
use cannula::mechanics::loaded::sensitivity::Sensitivity;
use cannula::mechanics::loaded::{LoadedSolution, LoadedSolver};
use cannula::model::Loads;
use cannula::{Backbone, Configuration, SolveError, SolverOptions, Stats};
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::Serialize;

use super::solve::{csv, stability_text, SolveArgs};
use crate::error::CliError;
use crate::output::{ensure_finite, fixed, tube_count, write_file};

/// The `--json` report of a loaded solve: the keys of the torsion report, `base_force` and
/// `base_moment` when loads are given, `tip_compliance` / `actuation_jacobian` when asked for.
#[derive(Serialize)]
struct LoadedReport<'a> {
    tip_position: [f64; 3],
    tip_rotation: [[f64; 3]; 3],
    base_twist: Vec<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    base_force: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    base_moment: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tip_compliance: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    actuation_jacobian: Option<Vec<Vec<f64>>>,
    backbone: &'a Backbone,
    stability: &'a cannula::Stability,
    length: f64,
    stats: &'a Stats,
}

/// The loaded solve when the file has a non-zero `[loads]` or a sensitivity is asked for;
/// `None` leaves `solve` on the torsion model.
pub fn run(
    args: &SolveArgs,
    file: &InputFile,
    config: &Configuration,
    options: &SolverOptions,
    label: &str,
) -> Result<Option<String>, CliError> {
    let loads = file.loads.clone().unwrap_or_default();
    if loads.is_zero() && !args.compliance && !args.jacobian {
        return Ok(None);
    }
    let fail = |source: SolveError| CliError::Solve {
        file: label.to_owned(),
        source,
    };
    let start = Instant::now();
    let mut solver = LoadedSolver::new(options.clone(), loads.clone()).map_err(fail)?;
    let sol = solver.solve(&file.robot, config).map_err(fail)?;
    let sens = if args.compliance || args.jacobian {
        Some(solver.sensitivity(&sol).map_err(fail)?)
    } else {
        None
    };
    let elapsed = start.elapsed();
    let backbone = sol.sample(args.points);
    let frames: Vec<Matrix3<f64>> = match args.csv {
        Some(_) => backbone.s.iter().map(|&s| sol.frame(s)).collect(),
        None => Vec::new(),
    };
    let what = format!("{label}: the solution");
    let (tip, rot) = (sol.tip_position(), sol.tip_rotation());
    let (nb, mb) = (sol.base_force(), sol.base_moment());
    let twist = sol.base_twist();
    ensure_finite(
        &what,
        tip.iter()
            .chain(rot.iter())
            .chain(nb.iter())
            .chain(mb.iter())
            .chain(twist.iter().flatten()),
    )?;
    ensure_finite(&what, backbone.position.iter().flat_map(|p| p.iter()))?;
    ensure_finite(&what, frames.iter().flat_map(|r| r.iter()))?;
    let stability = sol.stability();
    ensure_finite(
        &format!("{label}: the stability measure"),
        std::iter::once(&stability.measure).chain(&stability.conjugate_points),
    )?;
    if !stability.stable {
        eprintln!(
            "warning: {label}: the loaded equilibrium is {}: a saddle of the elastic energy under \
             these loads, which a real robot cannot hold (it snaps or buckles). See \
             docs/stability.md.",
            stability_text(stability)
        );
    }
    if let Some(s) = &sens {
        let what = format!("{label}: the tip compliance or actuation Jacobian");
        ensure_finite(
            &what,
            s.tip_compliance.iter().chain(s.actuation_jacobian.iter()),
        )?;
    }
    let text = if args.json {
        let report = LoadedReport {
            tip_position: tip.into(),
            tip_rotation: rows3(&rot),
            base_twist: twist,
            base_force: (!loads.is_zero()).then(|| nb.into()),
            base_moment: (!loads.is_zero()).then(|| mb.into()),
            tip_compliance: sens.as_ref().filter(|_| args.compliance).map(|s| {
                matrix_rows(&DMatrix::from_iterator(
                    6,
                    6,
                    s.tip_compliance.iter().copied(),
                ))
            }),
            actuation_jacobian: sens
                .as_ref()
                .filter(|_| args.jacobian)
                .map(|s| matrix_rows(&s.actuation_jacobian)),
            backbone: &backbone,
            stability,
            length: sol.length(),
            stats: sol.stats(),
        };
        let mut s = serde_json::to_string_pretty(&report).expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let mut s = String::new();
        header(&mut s, label, file, &sol);
        if !loads.is_zero() {
            let unloaded = cannula::solve(&file.robot, config, options).map_err(fail)?;
            load_lines(&mut s, &loads, &sol, &unloaded);
        }
        solver_line(&mut s, sol.stats(), elapsed);
        if let Some(sens) = &sens {
            sensitivity_lines(&mut s, sens, args);
        }
        s
    };
    if let Some(path) = &args.csv {
        write_file(path, csv(&backbone, &frames).as_bytes())?;
    }
    Ok(Some(text))
}

fn rows3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)]))
}

fn matrix_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn vector(x: &Vector3<f64>, decimals: usize) -> String {
    format!(
        "[{}, {}, {}]",
        fixed(x.x, decimals),
        fixed(x.y, decimals),
        fixed(x.z, decimals)
    )
}

fn header(out: &mut String, label: &str, file: &InputFile, sol: &LoadedSolution) {
    let n = file.robot.len();
    let tubes = tube_count(n);
    let _ = writeln!(
        out,
        "{label}: {tubes}, robot length {} mm, loaded model (Cosserat rods)",
        fixed(sol.length() * 1e3, 6)
    );
    let tip = sol.tip_position() * 1e3;
    let _ = writeln!(
        out,
        "tip position (mm):  x = {}, y = {}, z = {}",
        fixed(tip.x, 6),
        fixed(tip.y, 6),
        fixed(tip.z, 6)
    );
    let d = sol.tip_rotation().column(2).into_owned();
    let _ = writeln!(out, "tip direction:      {}", vector(&d, 9));
    let _ = writeln!(
        out,
        "stability:          {}",
        stability_text(sol.stability())
    );
}

/// The loads, the tip deflection they cause against the unloaded shape, and the base
/// reaction.
fn load_lines(out: &mut String, loads: &Loads, sol: &LoadedSolution, unloaded: &cannula::Solution) {
    let _ = writeln!(out, "loads (base frame):");
    let zero = Vector3::zeros();
    for (name, v, unit) in [
        ("tip force", loads.tip_force, "N"),
        ("tip moment", loads.tip_moment, "N·m"),
        ("distributed force", loads.distributed_force, "N/m"),
        ("gravity", loads.gravity, "m/s²"),
    ] {
        if v != zero {
            let _ = writeln!(out, "  {name:<18} {} {unit}", vector(&v, 6));
        }
    }
    for p in &loads.point_forces {
        let _ = writeln!(
            out,
            "  point force        {} N at s = {} mm",
            vector(&p.force, 6),
            fixed(p.s * 1e3, 3)
        );
    }
    let shift = (sol.tip_position() - unloaded.tip_position()) * 1e3;
    let _ = writeln!(
        out,
        "tip deflection against the unloaded shape (mm): {}, |Δp| = {}",
        vector(&shift, 6),
        fixed(shift.norm(), 6)
    );
    let (r, r0) = (sol.tip_rotation(), unloaded.tip_rotation());
    let cos = ((r0.transpose() * r).trace() - 1.0) / 2.0;
    let _ = writeln!(
        out,
        "tip rotation against the unloaded shape: {}°",
        fixed(cos.clamp(-1.0, 1.0).acos().to_degrees(), 6)
    );
    let _ = writeln!(
        out,
        "base force n(0) = {} N, base moment m(0) = {} N·m",
        vector(&sol.base_force(), 6),
        vector(&sol.base_moment(), 6)
    );
}

fn solver_line(out: &mut String, st: &Stats, elapsed: Duration) {
    let residual = format!("scaled residual {:.2e}", st.residual);
    super::solve::solver_line(
        out,
        st,
        &residual,
        (st.load_steps, "load-continuation stages"),
        elapsed,
    );
}

fn sensitivity_lines(out: &mut String, s: &Sensitivity, args: &SolveArgs) {
    let mut block = |name: &str, m: &DMatrix<f64>| {
        let _ = writeln!(out, "{name}:");
        for row in matrix_rows(m) {
            let cells: Vec<String> = row.iter().map(|x| format!("{x:>12.4e}")).collect();
            let _ = writeln!(out, "  {}", cells.join(" "));
        }
    };
    if args.compliance {
        let c = DMatrix::from_iterator(6, 6, s.tip_compliance.iter().copied());
        block(
            "tip compliance (rows [x y z θx θy θz] in m and rad, columns [Fx Fy Fz Mx My Mz] in N and N·m)",
            &c,
        );
    }
    if args.jacobian {
        block(
            "actuation Jacobian (rows [x y z θx θy θz], columns [extension_1..N in m, rotation_1..N in rad])",
            &s.actuation_jacobian,
        );
    }
}
