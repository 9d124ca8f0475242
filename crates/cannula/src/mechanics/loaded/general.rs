//! The loaded equations on a general segment: tubes of any precurvature (segments, a
//! profile's pieces, u*_y ≠ 0) and keyed chains (docs/tubes.md, "The model with a general
//! precurvature"), with the loads.
//!
//! The unknowns are the torsion model's bodies (a tube, or a keyed chain turning as one):
//! body b's state is its angle ψ_b and w_b = M_b/G_0J_0, its torsional moment over its root
//! tube's stiffness, as in `torsion::problem`. Its precurvature moment in the Bishop frame
//! is (a_b, b_b) = e^{iψ_b} K_b(s), K_b = Σ_m E_mI_m e^{i·offset_m}(u*_mx + i u*_my) over
//! the members present, linear in s on a profile's piece, and
//!
//! ```text
//! u_xy = (b_xy + S)/EI,  S = Σ_b (a_b, b_b),
//! ψ_b' = r_b w_b + τ_b(s),   w_b' = (u_x b_b − u_y a_b)/G_0J_0,
//! ```
//!
//! r_b = G_0J_0/Σ_m G_mJ_m and τ_b = Σ_m G_mJ_m u*_mz/Σ_m G_mJ_m over the members present:
//! eq. 7 summed over a body's members, each member's source E_mI_m (u_mx u*_my − u_my u*_mx)
//! taken in its own material frame. For one tube of u* = [κ, 0, τ] these are the classic
//! equations of [`super::shooting`]; with n = m = 0 they are the torsion model's general
//! form. Since w_b is the torsional moment (over a constant), it is continuous where u*_z
//! jumps, and u_z − u*_z of a tube with it. The variational columns are the classic ones
//! with k_j (cos ψ_j, sin ψ_j) replaced by (a_j, b_j):
//!
//! ```text
//! δS = Σ_b δψ_b (−b_b, a_b),   δψ_b' = r_b δw_b,
//! δw_b' = (δψ_b (a_b u_x + b_b u_y) + δu_x b_b − δu_y a_b)/G_0J_0,
//! ```
//!
//! and an extension's column is forced where its tube's precurvature varies along the
//! segment ([`Slope`]): growing the tube by δe shifts its precurvature distally, so its
//! body's K_b and τ_b change by −δe dK/ds and −δe dτ/ds of that tube.

use nalgebra::Vector3;
use wide::f64x2;

use super::problem::{LSeg, LoadedProblem, Slope, PSI};
use super::shooting::{
    backbone, for_count, rk_stages, Bending, BodyTerms, Cols, Stage, StageRhs, CPHI, CPSI, LANES,
};
use crate::geometry::trig::sin_cos;
use crate::mechanics::torsion::problem::General;
use crate::numerics::simd::avx2_dispatch;
use crate::numerics::tableau::C;

/// Where a Runge–Kutta step on a general segment is, and which columns it forces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GeneralStep<'a> {
    /// The segment's general coefficients (index into `Problem::general`).
    pub gi: usize,
    /// The step's start, from the segment's lower end (m).
    pub t: f64,
    /// The forced columns, each with its tube's slope ([`super::shooting::Pass::slides`]).
    pub forcing: &'a [(usize, Slope)],
}

/// Explicit general coefficients at one arc length.
pub(crate) struct GeneralAt<'a> {
    /// Bodies `0..np` may be present.
    pub np: usize,
    /// K_b, τ_b (and their rates) and r_b per compact body, as the torsion model's.
    pub c: &'a General,
    /// 1/G_0J_0 per compact body where present, else 0.
    pub inv_gj: &'a [f64],
    /// Arc length from the lower end of the coefficients' segment (m).
    pub t: f64,
    /// Σ E_mI_m of the present tubes.
    pub ei: f64,
    /// Line force f at full load.
    pub line_force: Vector3<f64>,
}

/// The coefficients of `seg` (general, `gi`) at `t` beyond its lower end.
fn at<'a>(p: &'a LoadedProblem, seg: &LSeg, gi: usize, t: f64) -> GeneralAt<'a> {
    GeneralAt {
        np: seg.np,
        c: &p.base.general[gi],
        inv_gj: &p.general[gi].inv_gj,
        t: seg.t0 + t,
        ei: seg.ei,
        line_force: seg.line_force,
    }
}

/// The state derivative on general segment `seg` (coefficients `gi`) at `t` beyond its
/// lower end; `sc` receives (a_b, b_b) then (sin ψ_b, cos ψ_b) of every body (2n values).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn rhs_state(
    p: &LoadedProblem,
    seg: &LSeg,
    gi: usize,
    t: f64,
    mu: f64,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) -> Bending {
    rhs_core(p, &at(p, seg, gi, t), mu, y, dy, sc)
}

/// [`rhs_state`] with explicit coefficients (the module's equations).
#[inline(always)]
pub(crate) fn rhs_core(
    p: &LoadedProblem,
    at: &GeneralAt<'_>,
    mu: f64,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) -> Bending {
    let n = p.n();
    let (np, g, t) = (at.np, at.c, at.t);
    let (mut sx, mut sy) = (0.0, 0.0);
    for j in 0..np {
        let (s, c) = sin_cos(y[PSI + j]);
        let kx = g.kx[j] + t * g.dkx[j];
        let ky = g.ky[j] + t * g.dky[j];
        let (a, b) = (c * kx - s * ky, s * kx + c * ky);
        sc[j] = (a, b);
        sc[n + j] = (s, c);
        sx += a;
        sy += b;
    }
    let bending = backbone(at.ei, at.line_force, mu, [sx, sy], y, dy);
    let [ux, uy] = bending.u;
    let w0 = PSI + n;
    for j in 0..np {
        let (a, b) = sc[j];
        dy[PSI + j] = g.ratio[j] * y[w0 + j] + (g.tau[j] + t * g.dtau[j]);
        dy[w0 + j] = at.inv_gj[j] * (b * ux - a * uy);
    }
    for j in np..n {
        dy[PSI + j] = 0.0;
        dy[w0 + j] = 0.0;
    }
    bending
}

/// The bodies' terms of the columns on a general segment ([`BodyTerms`]): moment and lever
/// (b_j, a_j), coupling 1/G_0J_0, r_j.
struct Terms<'a> {
    np: usize,
    ab: &'a [(f64, f64)],
    inv_gj: &'a [f64],
    ratio: &'a [f64],
}

impl BodyTerms for Terms<'_> {
    #[inline(always)]
    fn np(&self) -> usize {
        self.np
    }
    #[inline(always)]
    fn moment(&self, j: usize) -> (f64, f64) {
        let (a, b) = self.ab[j];
        (b, a)
    }
    #[inline(always)]
    fn lever(&self, j: usize) -> (f64, f64) {
        let (a, b) = self.ab[j];
        (b, a)
    }
    #[inline(always)]
    fn coupling(&self, j: usize) -> f64 {
        self.inv_gj[j]
    }
    #[inline(always)]
    fn twist(&self, j: usize, dw: f64x2) -> f64x2 {
        dw * self.ratio[j]
    }
}

/// The right-hand side of the state and `cols` columns on a general segment at `t` from
/// the segment's lower end (see [`super::shooting`]'s classic `rhs`), with the forcing of
/// the extension columns in `forcing`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rhs(
    p: &LoadedProblem,
    seg: &LSeg,
    step: GeneralStep<'_>,
    mu: f64,
    cols: usize,
    lay: Cols,
    by: (&[f64], &mut [f64], f64),
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    let d = p.dim();
    let n = p.n();
    let c = at(p, seg, step.gi, step.t);
    let bending = rhs_core(p, &c, mu, &y[..d], &mut dy[..d], sc);
    if cols == 0 {
        return;
    }
    let stage = Stage {
        seg_ei: seg.ei,
        bending,
        y,
        positions: lay.positions,
    };
    let terms = Terms {
        np: seg.np,
        ab: &sc[..n],
        inv_gj: c.inv_gj,
        ratio: &c.c.ratio,
    };
    for_count(n, &stage, &terms, cols, by, dy);
    for &(col, slope) in step.forcing.iter().filter(|f| f.0 < cols) {
        force(&c, lay, d, bending, sc, col, slope, dy);
    }
}

/// Adds to column `col`'s derivative the forcing of its tube's `slope` (per unit δe: K_b
/// and τ_b change by −dK/ds and −dτ/ds): δS = e^{iψ_b}(−dK), δu = δS/EI into φ' and every
/// body's δw', the body's own source through (δa_b, δb_b) = δS, and −dτ into δψ_b'.
#[allow(clippy::too_many_arguments)]
fn force(
    c: &GeneralAt<'_>,
    lay: Cols,
    d: usize,
    bending: Bending,
    sc: &[(f64, f64)],
    col: usize,
    slope: Slope,
    dy: &mut [f64],
) {
    let n = lay.n;
    let [ux, uy] = bending.u;
    let j = slope.body;
    let (s, co) = sc[n + j];
    let [kx, ky] = slope.dk;
    let (fa, fb) = (-(co * kx - s * ky), -(s * kx + co * ky));
    let (dux, duy) = (fa / c.ei, fb / c.ei);
    let at = |v: usize| d + (col / LANES) * LANES * lay.dim() + v * LANES + col % LANES;
    dy[at(CPHI)] += dux;
    dy[at(CPHI + 1)] += duy;
    let cw = lay.w();
    for (i, &(a, b)) in sc.iter().enumerate().take(c.np) {
        dy[at(cw + i)] += c.inv_gj[i] * (dux * b - duy * a);
    }
    dy[at(cw + j)] += c.inv_gj[j] * (ux * fb - uy * fa);
    dy[at(CPSI + j)] -= slope.dtau;
}

avx2_dispatch! {
    /// One Runge–Kutta step on a general segment ([`rk_step_body`]), in its AVX2 copy where
    /// the processor has it.
    pub(crate) fn rk_step => rk_step_body(
        p: &LoadedProblem,
        seg: &LSeg,
        step: GeneralStep<'_>,
        mu: f64,
        cols: usize,
        lay: Cols,
        dpn: (&[f64], &mut [f64]),
        h: f64,
        y: &mut [f64],
        ytmp: &mut [f64],
        k: &mut [f64],
        sc: &mut [(f64, f64)],
    )
}

/// One step of the scheme on a general segment, every stage at its own arc length (the
/// coefficients are linear in s on a profile's piece).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rk_step_body<'a>(
    p: &'a LoadedProblem,
    seg: &'a LSeg,
    step: GeneralStep<'a>,
    mu: f64,
    cols: usize,
    lay: Cols,
    (dn, dp): (&[f64], &mut [f64]),
    h: f64,
    y: &mut [f64],
    ytmp: &mut [f64],
    k: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    let used = p.dim() + lay.block_values(cols);
    let mut stage = Stages {
        p,
        seg,
        step,
        h,
        mu,
        cols,
        lay,
        dn,
        dp,
        sc,
    };
    rk_stages(used, h, y, ytmp, k, &mut stage);
}

/// [`rhs`] on a general segment, each stage at its own arc length, as a [`StageRhs`].
struct Stages<'a> {
    p: &'a LoadedProblem,
    seg: &'a LSeg,
    step: GeneralStep<'a>,
    h: f64,
    mu: f64,
    cols: usize,
    lay: Cols,
    dn: &'a [f64],
    dp: &'a mut [f64],
    sc: &'a mut [(f64, f64)],
}

impl StageRhs for Stages<'_> {
    #[inline(always)]
    fn eval(&mut self, i: usize, weight: f64, y: &[f64], dy: &mut [f64]) {
        let at = GeneralStep {
            t: self.step.t + C[i] * self.h,
            ..self.step
        };
        let by = (self.dn, &mut *self.dp, weight);
        rhs(
            self.p, self.seg, at, self.mu, self.cols, self.lay, by, y, dy, self.sc,
        );
    }
}
