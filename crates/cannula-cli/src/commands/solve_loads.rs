//! What `cannula solve`'s summary adds under `[loads]`, `--compliance` or `--jacobian`: the
//! loads and the deflection they cause against the unloaded shape, the base reaction, and the
//! tip compliance and actuation Jacobian (docs/loads.md "External loads").

use std::fmt::Write as _;

use cannula::mechanics::loaded::sensitivity::Sensitivity;
use cannula::model::Loads;
use cannula::Equilibrium;
use nalgebra::{DMatrix, Dim, Matrix, RawStorage, Vector3};

use super::solve::SolveArgs;
use crate::output::fixed;

/// A matrix (a rotation, a compliance, a Jacobian) as a list of rows, for JSON and the
/// summary's blocks.
pub(super) fn matrix_rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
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

/// The loads, the tip deflection they cause against the unloaded shape, and the base
/// reaction.
pub(super) fn load_lines<S: Equilibrium>(out: &mut String, loads: &Loads, sol: &S, unloaded: &S) {
    let _ = writeln!(out, "loads (base frame):");
    for (name, v, unit) in super::ftl::load_vectors(loads) {
        if *v != Vector3::zeros() {
            let _ = writeln!(out, "  {name:<18} {} {unit}", vector(v, 6));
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

/// The tip compliance and the actuation Jacobian as blocks of the summary.
pub(super) fn sensitivity_lines(out: &mut String, s: &Sensitivity, args: &SolveArgs) {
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
