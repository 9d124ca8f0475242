//! The backbone of a frictional equilibrium (eq. 1 with the bending of eq. 9): the Bishop
//! frame and position integrated along s from the solved angles ψ_j(s) (the element
//! polynomials), by the crate's 8th-order Runge–Kutta scheme on sub-steps of every element, and
//! drawn between nodes with the septic Hermite interpolant of p, p′, p″, p‴ (as the torsion
//! model's `Solution`).
//!
//! ```text
//! B′ = B [u]×,  p′ = B e₃,  B(0) = I,  p(0) = 0,  u = (S_x, S_y, 0)/EI,  S = Σ_j R(ψ_j) E_jI_j u*_j,xy
//! R(s) = B(s) R_z(ψ_b(s))      (b: the innermost tube present, docs/model.md "Frames")
//! ```

use nalgebra::{Matrix3, Vector3};

use super::grid::Grid;
use crate::geometry::hermite::{septic_coefficients, septic_eval};
use crate::geometry::trig::sin_cos;
use crate::numerics::tableau::{A, B as WEIGHTS, C, STAGES};

/// Steps turn the frame by at most about this much (rad), as the torsion model's.
const STEP_ANGLE: f64 = 0.3;

/// One interval between kinematic nodes, with p's septic Hermite interpolant in t = (s − s0)/h.
#[derive(Debug, Clone)]
pub(crate) struct Interval {
    pub s0: f64,
    pub s1: f64,
    inv_h: f64,
    /// The node at its start.
    node: usize,
    /// Its element.
    pub element: usize,
    pub coef: [[f64; 4]; 8],
}

/// The integrated backbone: B and p at every kinematic node, and the intervals between them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Kinematics {
    /// Per node: B (row-major) then p.
    nodes: Vec<[f64; 12]>,
    pub intervals: Vec<Interval>,
    /// Runge–Kutta steps of the integration.
    pub steps: usize,
}

/// An explicit Runge–Kutta method: the 8th-order DOP853 for elements of degree 3 and more,
/// the classical 4th-order method for linear and quadratic elements (whose angles are only
/// second- or third-order accurate, so a 4th-order backbone adds nothing measurable).
struct Method {
    a: &'static [[f64; STAGES]],
    b: &'static [f64],
    c: &'static [f64],
}

const RK4_A: [[f64; STAGES]; 4] = {
    let mut a = [[0.0; STAGES]; 4];
    a[1][0] = 0.5;
    a[2][1] = 0.5;
    a[3][2] = 1.0;
    a
};
const RK4: Method = Method {
    a: &RK4_A,
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    c: &[0.0, 0.5, 0.5, 1.0],
};
const DOP853: Method = Method {
    a: &A,
    b: &WEIGHTS,
    c: &C,
};

fn method(grid: &Grid) -> &'static Method {
    if grid.per_element() <= 3 {
        &RK4
    } else {
        &DOP853
    }
}

/// u = S/EI (Bishop frame) at s on element `e`, and u′ when `rate` is given scratch for
/// the basis derivatives; `basis` holds p + 1 values.
fn curvature(
    grid: &Grid,
    psi: &[f64],
    e: usize,
    s: f64,
    basis: &mut [f64],
    rate: Option<&mut [f64]>,
) -> ([f64; 2], [f64; 2]) {
    let el = &grid.elements[e];
    let seg = &grid.problem.segments[el.seg];
    let m = grid.per_element();
    let t = ((s - el.s0) / el.h).clamp(0.0, 1.0);
    grid.gll.basis(t, basis);
    let mut dbasis = rate;
    if let Some(db) = dbasis.as_deref_mut() {
        grid.gll.basis_derivative(t, db);
    }
    let (mut sx, mut sy, mut dsx, mut dsy) = (0.0, 0.0, 0.0, 0.0);
    for j in 0..seg.np {
        let k = grid.kxy(el.seg, j);
        let (mut v, mut dv) = (0.0, 0.0);
        for q in 0..m {
            let x = psi[grid.dof(el.first + q, j)];
            v += basis[q] * x;
            if let Some(db) = dbasis.as_deref() {
                dv += db[q] * x;
            }
        }
        let (sn, cs) = sin_cos(v);
        let a = [cs * k[0] - sn * k[1], sn * k[0] + cs * k[1]];
        sx += a[0];
        sy += a[1];
        dsx -= a[1] * dv / el.h;
        dsy += a[0] * dv / el.h;
    }
    ([sx / seg.ei, sy / seg.ei], [dsx / seg.ei, dsy / seg.ei])
}

/// y′ = (B [u]×, B e₃) for y = (B, p).
fn rhs(u: [f64; 2], y: &[f64; 12]) -> [f64; 12] {
    let mut dy = [0.0; 12];
    for r in 0..3 {
        let (a, b, c) = (y[3 * r], y[3 * r + 1], y[3 * r + 2]);
        dy[3 * r] = -c * u[1];
        dy[3 * r + 1] = c * u[0];
        dy[3 * r + 2] = a * u[1] - b * u[0];
        dy[9 + r] = c;
    }
    dy
}

/// One Runge–Kutta step of length h from (s, y) on element `e`. The curvature does not depend
/// on y, so a stage at an abscissa in `known` (with its u) or at the previous stage's abscissa
/// (RK4's two midpoint stages) takes that u instead of evaluating it again: the same numbers.
#[allow(clippy::too_many_arguments)]
fn step(
    grid: &Grid,
    psi: &[f64],
    e: usize,
    s: f64,
    h: f64,
    y: &[f64; 12],
    basis: &mut [f64],
    known: &[(f64, [f64; 2])],
) -> [f64; 12] {
    let rk = method(grid);
    let stages = rk.b.len();
    let mut k = [[0.0; 12]; STAGES];
    let mut last: Option<(f64, [f64; 2])> = None;
    for i in 0..stages {
        let mut yi = *y;
        for (j, kj) in k.iter().enumerate().take(i) {
            let a = rk.a[i][j];
            if a != 0.0 {
                for l in 0..12 {
                    yi[l] += h * a * kj[l];
                }
            }
        }
        let si = s + rk.c[i] * h;
        let u = match known.iter().chain(&last).find(|(x, _)| *x == si) {
            Some(&(_, u)) => u,
            None => curvature(grid, psi, e, si, basis, None).0,
        };
        last = Some((si, u));
        k[i] = rhs(u, &yi);
    }
    let mut out = *y;
    for (i, ki) in k.iter().enumerate().take(stages) {
        if rk.b[i] != 0.0 {
            for l in 0..12 {
                out[l] += h * rk.b[i] * ki[l];
            }
        }
    }
    out
}

/// p, p′, p″, p‴ from the state y at an abscissa where the curvature is u and its rate u′.
fn derivatives(u: [f64; 2], du: [f64; 2], y: &[f64; 12]) -> [Vector3<f64>; 4] {
    let b = Matrix3::from_row_slice(&y[..9]);
    [
        Vector3::new(y[9], y[10], y[11]),
        b.column(2).into_owned(),
        b * Vector3::new(u[1], -u[0], 0.0),
        b * Vector3::new(du[1], -du[0], -(u[0] * u[0] + u[1] * u[1])),
    ]
}

impl Kinematics {
    /// Integrates the backbone of the angles `psi` on `grid`.
    pub fn new(grid: &Grid, psi: &[f64]) -> Self {
        let mut scratch = vec![0.0; grid.per_element()];
        let mut rate_scratch = vec![0.0; grid.per_element()];
        let mut y = [0.0; 12];
        (y[0], y[4], y[8]) = (1.0, 1.0, 1.0);
        let mut out = Kinematics::default();
        for (e, el) in grid.elements.iter().enumerate() {
            let rate: f64 = (0..grid.problem.segments[el.seg].np)
                .map(|j| {
                    let k = grid.kxy(el.seg, j);
                    k[0].hypot(k[1])
                })
                .sum::<f64>()
                / grid.problem.segments[el.seg].ei;
            let sub = ((el.h * rate / STEP_ANGLE).ceil() as usize).max(1);
            let h = el.h / sub as f64;
            for i in 0..sub {
                let s0 = el.s0 + h * i as f64;
                let s1 = if i + 1 == sub { el.s0 + el.h } else { s0 + h };
                let mut at = |s| curvature(grid, psi, e, s, &mut scratch, Some(&mut rate_scratch));
                let ((ua, dua), (ub, dub)) = (at(s0), at(s1));
                let y1 = step(
                    grid,
                    psi,
                    e,
                    s0,
                    s1 - s0,
                    &y,
                    &mut scratch,
                    &[(s0, ua), (s1, ub)],
                );
                let a = derivatives(ua, dua, &y);
                let b = derivatives(ub, dub, &y1);
                out.nodes.push(y);
                out.intervals.push(Interval {
                    s0,
                    s1,
                    inv_h: 1.0 / (s1 - s0),
                    node: out.nodes.len() - 1,
                    element: e,
                    coef: septic_coefficients(s1 - s0, &a, &b),
                });
                y = y1;
                out.steps += 1;
            }
        }
        out
    }

    /// The interval holding s (the last one if s is beyond).
    fn interval(&self, s: f64) -> Option<&Interval> {
        let i = self.intervals.partition_point(|iv| iv.s1 < s);
        self.intervals
            .get(i.min(self.intervals.len().checked_sub(1)?))
    }

    /// p(s) (m), s clamped to [0, L]; 0 without tubes.
    pub fn position(&self, s: f64) -> Vector3<f64> {
        match self.interval(s) {
            Some(iv) => septic_eval(
                &iv.coef,
                ((s.clamp(iv.s0, iv.s1) - iv.s0) * iv.inv_h).clamp(0.0, 1.0),
            ),
            None => Vector3::zeros(),
        }
    }

    /// The Bishop frame B(s) and the element at s: one Runge–Kutta step from the node below.
    pub fn bishop(&self, grid: &Grid, psi: &[f64], s: f64) -> Option<(Matrix3<f64>, usize)> {
        let iv = self.interval(s)?;
        let s = s.clamp(iv.s0, iv.s1);
        let mut scratch = vec![0.0; grid.per_element()];
        let y0 = &self.nodes[iv.node];
        let y = if s == iv.s0 {
            *y0
        } else {
            step(
                grid,
                psi,
                iv.element,
                iv.s0,
                s - iv.s0,
                y0,
                &mut scratch,
                &[],
            )
        };
        Some((Matrix3::from_row_slice(&y[..9]), iv.element))
    }
}
