//! The Jacobi (conjugate point) test of a loaded equilibrium (docs/stability.md, "Under
//! loads"), after Ha, Park & Dupont (2016), who extend the test to conservative loads.
//!
//! The shooting from the base gives every variational column ∂y(s)/∂x of the base unknowns x
//! (n(0), the bending moment, each tube's torsional strain). Cut the robot at s and load the
//! cut with the internal force and moment it carries there, held fixed (dead): the cut
//! robot is in equilibrium, and its shooting Jacobian A(s) is the matrix of the tip
//! conditions' variations at s, δn, (Bᵀδm)_xy, and δw_j of every tube present at s (minus
//! the dead moment's m·δt/G_cJ_c for the tube carrying the tip) or at the end of a tube that
//! ended before s. A(0⁺) is non-singular (the seeds), A(L) is the Newton Jacobian at the
//! solution; each zero of det A(s) on (0, L] is a conjugate point, and the equilibrium is
//! stable when there is none. With zero load this is the torsion model's test run from the
//! other end (the same equilibria are called stable: `tests/loads.rs`).
//!
//! Limit: the sign of det A(s) changes at conjugate points of odd multiplicity. A double one
//! (two bending planes buckling at once, as a straight isotropic shaft under axial
//! compression does) leaves the sign unchanged; such points are found from the dip of the
//! normalised determinant ([`DOUBLE_ROOT`]) instead, and reported as conjugate points.

use nalgebra::DMatrix;

use super::problem::LoadedProblem;
use super::shooting::{residual, shoot, tip_parts, Grid, Pass, Workspace};
use super::solution::LoadedSolution;
use crate::mechanics::Stability;

/// A local minimum of det A(s) without a sign change is taken for a double conjugate point
/// when the parabola through it and its two neighbours dips to at most this fraction of the
/// larger neighbour (to zero, up to rounding and the parabola's error, at a true double root).
pub const DOUBLE_ROOT: f64 = 1e-3;

/// The test's nodes: every step of the fine grid cut into this many, so that the dip of a
/// double root is resolved.
pub const REFINE: usize = 8;

/// det A(s) of the current state and columns of `ws` (tubes `0..np` present).
pub(crate) fn cut_det(p: &LoadedProblem, ws: &Workspace, np: usize) -> f64 {
    let d = p.dim();
    let n = p.n();
    let unk = p.unknowns();
    let cols = ws.cols;
    let cw = ws.lay.w();
    if unk == 0 || cols < unk {
        return 1.0;
    }
    let (b, _, m) = tip_parts(&ws.y[..d]);
    let tc = p.tip_carrier;
    let mut a = DMatrix::zeros(unk, unk);
    for c in 0..unk {
        let (db, dn, dm) = ws.col_parts(c);
        let dq = b.transpose() * dm;
        for i in 0..3 {
            a[(i, c)] = dn[i] * p.scale_f;
        }
        a[(3, c)] = dq[0] * p.scale_m;
        a[(4, c)] = dq[1] * p.scale_m;
        for j in 0..n {
            let mut dw = if j < np {
                ws.col_value(c, cw + j)
            } else {
                ws.ends[j * (cols + 1) + c + 1]
            };
            if j == tc {
                dw -= m.dot(&db.column(2).into_owned()) / p.base.tors[j];
            }
            a[(5 + j, c)] = dw * p.scale_w;
        }
    }
    a.determinant()
}

/// The Jacobi test of `sol`: one more integration with the variational columns, on the fine
/// grid refined [`REFINE`] times, det A(s) at every node.
pub fn stability(sol: &LoadedSolution) -> Stability {
    let p = &sol.problem;
    let unk = p.unknowns();
    if unk == 0 || p.n() <= 1 && p.load_size == 0.0 {
        return Stability::trivial();
    }
    let mut ws = Workspace::default();
    let pass = Pass {
        grid: Grid::Refined(REFINE),
        jacobian: true,
        extra: &[],
        record: false,
        cuts: true,
        positions: false,
        fixed: 0,
        waiting: 0,
        slides: &[],
    };
    shoot(p, &sol.x, 1.0, pass, &mut ws, None);
    let points = conjugate_points(&ws.cut_s, &ws.cut_det);
    let mut r = Vec::new();
    let mut jac = Vec::new();
    residual(p, &ws, 1.0, &mut r, Some((&mut jac, unk)));
    let sigma = DMatrix::from_row_slice(unk, unk, &jac)
        .singular_values()
        .min();
    let stable = points.is_empty();
    Stability {
        stable,
        conjugate_points: points,
        measure: if stable { sigma } else { -sigma },
    }
}

/// Zeros of det A along s (nodes in increasing s from 0): sign changes, located by linear
/// interpolation, a zero at the last node, and double roots ([`DOUBLE_ROOT`]).
fn conjugate_points(s: &[f64], det: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..det.len() {
        let (da, db) = (det[i - 1], det[i]);
        if !(da.is_finite() && db.is_finite()) {
            continue;
        }
        if da != 0.0 && db != 0.0 && da.signum() != db.signum() {
            out.push(s[i - 1] + (s[i] - s[i - 1]) * da / (da - db));
        } else if db == 0.0 && da != 0.0 {
            out.push(s[i]);
        }
        if i + 1 < det.len() {
            if let Some(x) = double_root(det[i - 1], db, det[i + 1]) {
                out.push(s[i] + x * (s[i + 1] - s[i]));
            }
        }
    }
    out
}

/// A double zero near the middle of three equally spaced values of one sign, `b` the least:
/// the offset of the parabola's vertex (in steps, within ±1) when the parabola dips to
/// [`DOUBLE_ROOT`] of the larger outer value or below.
fn double_root(a: f64, b: f64, c: f64) -> Option<f64> {
    let (a, b, c) = (a * b.signum(), b.abs(), c * b.signum());
    if !(b > 0.0 && a > b && c > b) {
        return None;
    }
    let curvature = a - 2.0 * b + c;
    let offset = (a - c) / (2.0 * curvature);
    let vertex = b - (a - c) * (a - c) / (8.0 * curvature);
    (vertex <= DOUBLE_ROOT * a.max(c)).then_some(offset)
}
