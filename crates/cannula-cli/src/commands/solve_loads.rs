//! `cannula solve` with `[loads]`, `--compliance` or `--jacobian`: the loaded model
//! (CONVENTIONS.md "External loads"). Without them `solve` keeps the torsion model.

use std::fmt::Write as _;
use std::time::Instant;

use cannula::io::InputFile;
use cannula::mechanics::loaded::sensitivity::{sensitivity, Sensitivity};
use cannula::mechanics::loaded::{LoadedSolution, LoadedSolver};
use cannula::model::Loads;
use cannula::{Configuration, SolverOptions};
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde_json::{json, Value};

use super::solve::{csv, finite_or_null, rows, SolveArgs};
use crate::error::CliError;
use crate::output::{ensure_finite, fixed, write_file};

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
    let fail = |e: &dyn std::fmt::Display| CliError::new(format!("{label}: {e}"));
    let start = Instant::now();
    let mut solver = LoadedSolver::new(options.clone(), loads.clone()).map_err(|e| fail(&e))?;
    let sol = solver.solve(&file.robot, config).map_err(|e| fail(&e))?;
    let sens = if args.compliance || args.jacobian {
        Some(sensitivity(&sol).map_err(|e| fail(&e))?)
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
    ensure_finite(
        &what,
        tip.iter()
            .chain(rot.iter())
            .chain(nb.iter())
            .chain(mb.iter()),
    )?;
    ensure_finite(&what, backbone.position.iter().flat_map(|p| p.iter()))?;
    ensure_finite(&what, frames.iter().flat_map(|r| r.iter()))?;
    if let Some(s) = &sens {
        ensure_finite(
            &what,
            s.tip_compliance.iter().chain(s.actuation_jacobian.iter()),
        )?;
    }
    let text = if args.json {
        let report = json_report(&sol, &backbone, &loads, sens.as_ref(), args);
        let mut s = serde_json::to_string_pretty(&report).expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        let unloaded = cannula::solve(&file.robot, config, options).map_err(|e| fail(&e))?;
        let shift = tip - unloaded.tip_position();
        let mut s = summary(label, &sol, &loads, shift, elapsed.as_secs_f64());
        if let Some(sens) = &sens {
            sensitivity_summary(&mut s, sens, args);
        }
        s
    };
    if let Some(path) = &args.csv {
        write_file(path, csv(&backbone, &frames).as_bytes())?;
    }
    Ok(Some(text))
}

fn matrix_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn vec3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// The `--json` report of a loaded solve: the keys of the torsion report, `base_force`,
/// `base_moment`, and `tip_compliance` / `actuation_jacobian` when asked for.
fn json_report(
    sol: &LoadedSolution,
    backbone: &cannula::Backbone,
    loads: &Loads,
    sens: Option<&Sensitivity>,
    args: &SolveArgs,
) -> Value {
    let st = sol.stats();
    let mut report = json!({
        "tip_position": vec3(&sol.tip_position()),
        "tip_rotation": rows(&sol.tip_rotation()),
        "base_twist": sol.base_twist().into_iter().map(finite_or_null).collect::<Vec<_>>(),
        "backbone": {
            "s": backbone.s,
            "position": backbone.position.iter().map(|p| vec![p.x, p.y, p.z]).collect::<Vec<_>>(),
        },
        "length": sol.length(),
        "stats": {
            "iterations": st.iterations,
            "integrations": st.integrations,
            "rk_steps": st.steps,
            "residual": finite_or_null(Some(st.residual)),
            "continuation_stages": st.continuation_stages,
            "load_steps": st.load_steps,
            "jacobian_determinant": Value::Null,
        },
    });
    let map = report.as_object_mut().expect("an object");
    if !loads.is_zero() {
        map.insert("base_force".into(), vec3(&sol.base_force()));
        map.insert("base_moment".into(), vec3(&sol.base_moment()));
    }
    if let Some(s) = sens {
        if args.compliance {
            let c = DMatrix::from_iterator(6, 6, s.tip_compliance.iter().copied());
            map.insert("tip_compliance".into(), json!(matrix_rows(&c)));
        }
        if args.jacobian {
            map.insert(
                "actuation_jacobian".into(),
                json!(matrix_rows(&s.actuation_jacobian)),
            );
        }
    }
    report
}

fn summary(
    label: &str,
    sol: &LoadedSolution,
    loads: &Loads,
    shift: Vector3<f64>,
    secs: f64,
) -> String {
    let mm = |x: f64| fixed(x * 1e3, 6);
    let v = |x: &Vector3<f64>| format!("[{}, {}, {}]", fixed(x.x, 6), fixed(x.y, 6), fixed(x.z, 6));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{label}: {} tubes, robot length {} mm, loaded model",
        sol.tube_count(),
        mm(sol.length())
    );
    let _ = writeln!(
        out,
        "loads (base frame): tip force {} N, tip moment {} N·m",
        v(&loads.tip_force),
        v(&loads.tip_moment)
    );
    if loads.distributed_force != Vector3::zeros() || loads.gravity != Vector3::zeros() {
        let _ = writeln!(
            out,
            "  distributed force {} N/m, gravity {} m/s²",
            v(&loads.distributed_force),
            v(&loads.gravity)
        );
    }
    for p in &loads.point_forces {
        let _ = writeln!(out, "  point force {} N at s = {} mm", v(&p.force), mm(p.s));
    }
    let tip = sol.tip_position();
    let _ = writeln!(
        out,
        "tip position (mm):  x = {}, y = {}, z = {}",
        mm(tip.x),
        mm(tip.y),
        mm(tip.z)
    );
    let _ = writeln!(
        out,
        "tip deflection vs unloaded (mm): [{}, {}, {}], |d| = {}",
        mm(shift.x),
        mm(shift.y),
        mm(shift.z),
        mm(shift.norm())
    );
    let _ = writeln!(
        out,
        "base force {} N, base moment {} N·m",
        v(&sol.base_force()),
        v(&sol.base_moment())
    );
    let st = sol.stats();
    let _ = writeln!(
        out,
        "solver: {} Newton iterations, scaled residual {:.2e}, {} RK steps, {} load steps, {:.3} ms",
        st.iterations,
        st.residual,
        st.steps,
        st.load_steps,
        secs * 1e3
    );
    out
}

fn sensitivity_summary(out: &mut String, s: &Sensitivity, args: &SolveArgs) {
    let mut block = |name: &str, m: &DMatrix<f64>| {
        let _ = writeln!(out, "{name}:");
        for row in matrix_rows(m) {
            let cells: Vec<String> = row.iter().map(|x| format!("{x:>12.4e}")).collect();
            let _ = writeln!(out, "  {}", cells.join(" "));
        }
    };
    if args.compliance {
        let c = DMatrix::from_iterator(6, 6, s.tip_compliance.iter().copied());
        block("tip compliance [x y z θx θy θz] / [F; M]", &c);
    }
    if args.jacobian {
        block(
            "actuation Jacobian [x y z θx θy θz] / [extensions, rotations]",
            &s.actuation_jacobian,
        );
    }
}
