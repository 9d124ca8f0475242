//! The Jacobi (conjugate point) test of the torsional boundary value problem (docs/stability.md).
//!
//! The second variation of the elastic energy about an equilibrium is
//! δ²E = Σ_j ∫ G_jJ_j η_j'² ds + ∫ ηᵀ V_ψψ η ds (+ Σ_j G_jJ_j ∫ η_j'² over the transmissions),
//! with η_j = 0 where the input fixes the angle and free where tube j ends. Its Jacobi fields
//! that satisfy every free-end condition are the columns of Z(s) = ∂ψ(s)/∂ψ(tips), which the
//! shooting's variational equations integrate from the tips toward the base. The rigid turn
//! of every tip angle is the column 𝟙, so det Z(s) over the tubes present at s is
//! det [𝟙, ∂ψ/∂x_1, …, ∂ψ/∂x_{np−1}]; it is 1 at the tip, continuous where a tube joins, and
//! each of its zeros toward the base is a conjugate point. The equilibrium is stable
//! (strict local minimum) exactly when there is none, the end included.

use nalgebra::DMatrix;

use super::problem::Problem;
use super::shooting::{lu_det, Shot, Workspace};
use crate::mechanics::Stability;

/// Samples per transmission piece and present tube when looking for sign changes of the
/// (polynomial) determinant along the transmissions.
const TRANSMISSION_SAMPLES: usize = 16;

/// The Jacobi test from an integration that recorded det Z at its nodes (`ws.node_det`) and
/// the base variations (`shot.dpsi0`, `shot.dm0`).
pub(crate) fn stability(p: &Problem, ws: &Workspace, shot: &Shot) -> Stability {
    let n = p.n();
    if n <= 1 {
        return Stability::trivial();
    }
    let mut points = robot_zeros(&ws.node_s, &ws.node_det, &ws.node_ddet);
    let end = ws.node_det.last().copied().unwrap_or(1.0);
    let mut end_det = end;
    if p.held.iter().any(|&d| d > 0.0) && shot.dm0.len() == n * (n - 1) {
        let (zeros, det) = transmission_zeros(p, shot, end);
        points.extend(zeros);
        end_det = det;
    }
    if end_det == 0.0 && points.is_empty() {
        points.push(-p.held.iter().fold(0.0f64, |a, &d| a.max(d)));
    }
    points.sort_by(f64::total_cmp);
    let stable = points.is_empty() && end_det > 0.0;
    let sigma = smallest_singular_value(p, shot);
    Stability {
        stable,
        conjugate_points: points,
        measure: if stable { sigma } else { -sigma },
    }
}

/// The zeros of det Z between recorded nodes (s decreasing), located on the cubic Hermite
/// interpolant of det Z and its derivative between the nodes where its sign changes; a zero
/// at the last node (s = 0) is a fold.
fn robot_zeros(s: &[f64], det: &[f64], ddet: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    let mut last: Option<(f64, f64, f64)> = None;
    for ((&si, &di), &gi) in s.iter().zip(det).zip(ddet) {
        if di == 0.0 || !di.is_finite() {
            continue;
        }
        if let Some((sa, da, ga)) = last {
            if da.signum() != di.signum() {
                let h = si - sa;
                let cubic = |x: f64| {
                    let t = (x - sa) / h;
                    let (t2, t3) = (t * t, t * t * t);
                    (2.0 * t3 - 3.0 * t2 + 1.0) * da
                        + (t3 - 2.0 * t2 + t) * h * ga
                        + (-2.0 * t3 + 3.0 * t2) * di
                        + (t3 - t2) * h * gi
                };
                out.push(bisect(cubic, sa, si, da));
            }
        }
        last = Some((si, di, gi));
    }
    if det.last() == Some(&0.0) {
        out.push(s.last().copied().unwrap_or(0.0));
    }
    out
}

/// det [𝟙, ∂ψ(0)/∂x + max(σ, −d_j) ∂m(0)/∂x] at σ ≤ 0 behind the base: the Jacobi fields
/// continued along the straight, uncoupled transmissions (η'' = 0), tube j's row frozen at
/// its actuator σ = −d_j.
fn transmission_det(p: &Problem, shot: &Shot, sigma: f64, a: &mut Vec<f64>) -> f64 {
    let n = p.n();
    let cols = n - 1;
    a.clear();
    a.resize(n * n, 0.0);
    for j in 0..n {
        let t = sigma.max(-p.held[j]);
        a[j * n] = 1.0;
        for c in 0..cols {
            a[j * n + c + 1] = shot.dpsi0[j * cols + c] + t * shot.dm0[j * cols + c];
        }
    }
    lu_det(a, n)
}

/// The zeros of [`transmission_det`] over σ ∈ [−max d_j, 0) (reported as σ), and its value at
/// the actuators; `start` is det Z(0) from the robot side (the same determinant at σ = 0).
fn transmission_zeros(p: &Problem, shot: &Shot, start: f64) -> (Vec<f64>, f64) {
    let mut cuts: Vec<f64> = p.held.iter().copied().filter(|&d| d > 0.0).collect();
    cuts.push(0.0);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut a = Vec::new();
    let mut zeros = Vec::new();
    let (mut sa, mut da) = (0.0, start);
    let samples = TRANSMISSION_SAMPLES * p.n();
    for w in cuts.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        for k in 1..=samples {
            let sb = -(lo + (hi - lo) * k as f64 / samples as f64);
            let db = transmission_det(p, shot, sb, &mut a);
            if da != 0.0 && db != 0.0 && da.signum() != db.signum() {
                zeros.push(bisect(|x| transmission_det(p, shot, x, &mut a), sa, sb, da));
            }
            if db != 0.0 {
                (sa, da) = (sb, db);
            }
        }
    }
    let end = cuts.last().copied().unwrap_or(0.0);
    let end_det = transmission_det(p, shot, -end, &mut a);
    (zeros, end_det)
}

/// A zero of `f` between `a` (where f = `fa`) and `b`, of opposite signs, by bisection.
fn bisect(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, fa: f64) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if fm.signum() == fa.signum() {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// σ_min of the reduced shooting Jacobian ∂r/∂x (rows: input-angle differences to compact
/// tube 0, columns: tip-angle differences).
fn smallest_singular_value(p: &Problem, shot: &Shot) -> f64 {
    let n = p.n();
    let cols = n - 1;
    if shot.dphi.len() != n * cols {
        return f64::NAN;
    }
    let entry = |r: usize, c: usize| shot.dphi[(r + 1) * cols + c] - shot.dphi[c];
    if cols == 1 {
        // A 1 × 1 matrix (two tubes): its singular value is its magnitude.
        return entry(0, 0).abs();
    }
    DMatrix::from_fn(cols, cols, entry).singular_values().min()
}
