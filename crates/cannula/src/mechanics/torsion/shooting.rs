//! Shooting from the tube tips toward the base (eq. 7–8, 9 and 1 integrated together).
//!
//! State per present tube j: the angle ψ_j and the torsional strain m_j = u_jz − u_jz*,
//! which is continuous where the precurved torsion jumps. On a segment (constant
//! coefficients) eq. 7 reads
//!
//! ```text
//! ψ_j' = m_j + τ_j,   m_j' = (E_jI_j κ_j / (G_jJ_j EI)) Σ_k E_kI_k κ_k sin(ψ_j − ψ_k)
//!                          = c_j (sin ψ_j · S_x − cos ψ_j · S_y),
//! S_x = Σ_k E_kI_k κ_k cos ψ_k,  S_y = Σ_k E_kI_k κ_k sin ψ_k.
//! ```
//!
//! Integration starts at s = L with every tube's free-end condition m_j(e_j) = 0 (eq. 8)
//! built in: tube j joins at its tip with the unknown angle x_j. The equations are invariant
//! under turning every ψ by one angle, so compact tube 0's tip angle is fixed at 0 and the
//! common turn is restored afterwards; the unknowns are the N−1 other tip angles and the
//! residuals the N−1 base-angle differences. The variational equations (∂ψ/∂x, ∂m/∂x)
//! give the Jacobian exactly.
//!
//! The backbone is integrated alongside in the rotation-minimising (Bishop) frame B of
//! eq. 1 with `u = [S_x, S_y, 0]/EI` (eq. 9 turned by ψ of the backbone tube), relative to
//! the tip: H(s) = B(L)⁻¹B(s), q(s) = ∫_L^s H e₃. The material frame of the backbone tube
//! is `R = B R_z(ψ_frame)`, so the frame hand-over where a tube ends (docs/model.md, "Frames") is
//! automatic.

use super::problem::{General, Problem, Segment};
use crate::geometry::trig::sin_cos;
use crate::geometry::wrap;
use crate::numerics::simd::avx2_dispatch;
use crate::numerics::tableau::{C, SPARSE_A, SPARSE_B, STAGES};

/// Offsets into the flat state vector.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    /// Present tubes.
    pub n: usize,
    /// Variational columns (unknowns).
    pub cols: usize,
}

impl Layout {
    pub fn new(n: usize) -> Self {
        Layout {
            n,
            cols: n.saturating_sub(1),
        }
    }
    /// Offset of H (row-major 3×3), followed by q (3): first, so that every combination of
    /// parts integrated is one contiguous range (kinematics, angles and strains,
    /// variational columns).
    pub fn kin(&self) -> usize {
        0
    }
    /// Offset of the angles ψ (n), followed by the strains m (n).
    pub fn psi(&self) -> usize {
        12
    }
    /// Offset of the variational columns (∂ψ/∂x_c then ∂m/∂x_c, 2n each).
    pub fn var(&self) -> usize {
        12 + 2 * self.n
    }
    pub fn dim(&self) -> usize {
        self.var() + 2 * self.n * self.cols
    }
    /// The variational columns that change on a segment where compact tubes 0..`np` are
    /// present: column c (the unknown of compact tube c + 1) only once that tube is. Beyond
    /// its tip the column is constant, the present tubes' entries 0, so it is not integrated.
    pub fn live_cols(&self, np: usize) -> usize {
        np.saturating_sub(1).min(self.cols)
    }
    /// The range of the state integrated for `parts` on a segment where compact tubes
    /// 0..`np` are present.
    pub fn active(&self, parts: Parts, np: usize) -> std::ops::Range<usize> {
        let lo = if parts.kinematics { 0 } else { self.psi() };
        let hi = if parts.variational {
            self.var() + 2 * self.n * self.live_cols(np)
        } else {
            self.var()
        };
        lo..hi
    }
}

/// What to integrate besides ψ and m.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Parts {
    pub variational: bool,
    pub kinematics: bool,
}

/// Scratch space reused across integrations.
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    pub y: Vec<f64>,
    ytmp: Vec<f64>,
    k: Vec<f64>,
    sc: Vec<(f64, f64)>,
    /// Recorded nodes in the order integrated (s decreasing), `node_stride` values each.
    pub nodes: Vec<f64>,
    /// Arc length of each recorded node.
    pub node_s: Vec<f64>,
    /// Segment of each recorded node.
    pub node_seg: Vec<usize>,
    /// RK steps taken in the last integration.
    pub steps: usize,
    /// det Z(s) of the Jacobi test at each recorded node, when the variational equations
    /// were integrated with the kinematics (see [`super::jacobi`]); empty otherwise.
    pub node_det: Vec<f64>,
    /// d(det Z)/ds at each recorded node, alongside `node_det`.
    pub node_ddet: Vec<f64>,
    det_scratch: Vec<f64>,
}

/// Stride of a recorded node: ψ (n), m (n), H (9), q (3).
pub(crate) fn node_stride(n: usize) -> usize {
    2 * n + 12
}

/// Right-hand side on segment `seg` (index `si`) at arc length `s`, with coupling scaled by
/// `mu` (continuation; 1 is the physical problem): the classic form of eq. 7 below, or
/// [`rhs_general`] on a general segment.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rhs(
    p: &Problem,
    lay: Layout,
    seg: &Segment,
    si: usize,
    s: f64,
    mu: f64,
    parts: Parts,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    let n = lay.n;
    let base = si * n;
    let classic = || (&p.seg_k[base..base + n], &p.seg_coef[base..base + n]);
    if let Some(gi) = seg.general {
        let (t, g) = (s - seg.s0, &p.general[gi]);
        if !g.twist_only {
            return rhs_general(lay, seg, g, t, mu, parts, y, dy, sc);
        }
        let (k, coef) = classic();
        let (tau, dtau) = (&g.tau[..n], &g.dtau[..n]);
        let twist = |j: usize| tau[j] + t * dtau[j];
        return rhs_classic(lay, seg, k, coef, twist, mu, parts, y, dy, sc);
    }
    let (k, coef) = classic();
    let tau = &p.seg_tau[base..base + n];
    rhs_classic(lay, seg, k, coef, |j| tau[j], mu, parts, y, dy, sc)
}

/// The classic form of eq. 7 (module text) on a segment with coupling `k`, `coef` and
/// precurved torsion `twist(j)` of compact tube j (constant on a classic segment; on a
/// general segment with [`General::twist_only`], linear in s).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rhs_classic(
    lay: Layout,
    seg: &Segment,
    k: &[f64],
    coef: &[f64],
    twist: impl Fn(usize) -> f64,
    mu: f64,
    parts: Parts,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    let n = lay.n;
    let np = seg.np;
    // Kinematics first, then ψ, m and the variational columns (see `Layout`).
    let (yk, y) = y.split_at(lay.psi());
    let (dk, dy) = dy.split_at_mut(lay.psi());
    let (mut sx, mut sy) = (0.0, 0.0);
    for j in 0..np {
        let (s, c) = sin_cos(y[j]);
        sc[j] = (s, c);
        sx += k[j] * c;
        sy += k[j] * s;
    }
    let m0 = n;
    for j in 0..np {
        let (s, c) = sc[j];
        dy[j] = y[m0 + j] + twist(j);
        dy[m0 + j] = mu * coef[j] * (s * sx - c * sy);
    }
    for j in np..n {
        dy[j] = 0.0;
        dy[m0 + j] = 0.0;
    }
    if parts.variational {
        let v0 = 2 * n;
        for col in 0..lay.live_cols(np) {
            let o = v0 + col * 2 * n;
            let (mut a, mut b) = (0.0, 0.0);
            for j in 0..np {
                let (s, c) = sc[j];
                a += k[j] * c * y[o + j];
                b += k[j] * s * y[o + j];
            }
            for j in 0..np {
                let (s, c) = sc[j];
                let pj = c * sx + s * sy;
                dy[o + j] = y[o + n + j];
                dy[o + n + j] = mu * coef[j] * (pj * y[o + j] - (c * a + s * b));
            }
            for j in np..n {
                dy[o + j] = 0.0;
                dy[o + n + j] = 0.0;
            }
        }
    }
    if parts.kinematics {
        kinematics(sx / seg.ei, sy / seg.ei, yk, dk);
    }
}

/// The right-hand side on a general segment (see [`super::problem`]): body j's precurvature
/// moment K_j(t) = K_j + t·dK_j turned into the Bishop frame, (a_j, b_j) = e^{iψ_j} K_j,
///
/// ```text
/// ψ_j' = r_j w_j + τ_j(t),   w_j' = μ g_j (b_j S_x − a_j S_y),   S = Σ_k (a_k, b_k),
/// δw_j' = μ g_j ((a_j S_x + b_j S_y) δψ_j − (a_j A + b_j B)),  (A, B) = Σ_k (a_k, b_k) δψ_k,
/// ```
///
/// the classic form with k_j (cos ψ_j, sin ψ_j) replaced by (a_j, b_j).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rhs_general(
    lay: Layout,
    seg: &Segment,
    g: &General,
    t: f64,
    mu: f64,
    parts: Parts,
    y: &[f64],
    dy: &mut [f64],
    ab: &mut [(f64, f64)],
) {
    let n = lay.n;
    let np = seg.np;
    let (yk, y) = y.split_at(lay.psi());
    let (dk, dy) = dy.split_at_mut(lay.psi());
    let (mut sx, mut sy) = (0.0, 0.0);
    for j in 0..np {
        let (s, c) = sin_cos(y[j]);
        let kx = g.kx[j] + t * g.dkx[j];
        let ky = g.ky[j] + t * g.dky[j];
        let (a, b) = (c * kx - s * ky, s * kx + c * ky);
        ab[j] = (a, b);
        sx += a;
        sy += b;
    }
    let m0 = n;
    for j in 0..np {
        let (a, b) = ab[j];
        dy[j] = g.ratio[j] * y[m0 + j] + (g.tau[j] + t * g.dtau[j]);
        dy[m0 + j] = mu * g.g[j] * (b * sx - a * sy);
    }
    for j in np..n {
        dy[j] = 0.0;
        dy[m0 + j] = 0.0;
    }
    if parts.variational {
        let v0 = 2 * n;
        for col in 0..lay.live_cols(np) {
            let o = v0 + col * 2 * n;
            let (mut aa, mut bb) = (0.0, 0.0);
            for j in 0..np {
                let (a, b) = ab[j];
                aa += a * y[o + j];
                bb += b * y[o + j];
            }
            for j in 0..np {
                let (a, b) = ab[j];
                let pj = a * sx + b * sy;
                dy[o + j] = g.ratio[j] * y[o + n + j];
                dy[o + n + j] = mu * g.g[j] * (pj * y[o + j] - (a * aa + b * bb));
            }
            for j in np..n {
                dy[o + j] = 0.0;
                dy[o + n + j] = 0.0;
            }
        }
    }
    if parts.kinematics {
        kinematics(sx / seg.ei, sy / seg.ei, yk, dk);
    }
}

/// The kinematics of eq. 1 in the Bishop frame relative to the tip: H' = H [u]×, q' = H e₃,
/// u = (ux, uy, 0).
#[inline(always)]
fn kinematics(ux: f64, uy: f64, yk: &[f64], dk: &mut [f64]) {
    for r in 0..3 {
        let (a, b, c) = (yk[3 * r], yk[3 * r + 1], yk[3 * r + 2]);
        dk[3 * r] = -c * uy;
        dk[3 * r + 1] = c * ux;
        dk[3 * r + 2] = a * uy - b * ux;
        dk[9 + r] = c;
    }
}

/// y += f·x.
#[inline(always)]
fn axpy(f: f64, x: &[f64], y: &mut [f64]) {
    for (v, xv) in y.iter_mut().zip(x) {
        *v += f * xv;
    }
}

avx2_dispatch! {
    /// One explicit Runge–Kutta step of length `h` (negative when going toward the base).
    /// `k` holds the stage derivatives, `STAGES` vectors of the state's length, one after
    /// another. Runs [`rk_step_body`]'s AVX2 copy where the processor has it
    /// ([`crate::numerics::simd`]: the same results to the bit, `tests::avx2_changes_no_bit`).
    pub(crate) fn rk_step => rk_step_body(
        p: &Problem,
        lay: Layout,
        si: usize,
        s: f64,
        mu: f64,
        parts: Parts,
        h: f64,
        y: &mut [f64],
        ytmp: &mut [f64],
        k: &mut [f64],
        sc: &mut [(f64, f64)],
    )
}

/// [`rk_step`]'s work.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rk_step_body(
    p: &Problem,
    lay: Layout,
    si: usize,
    s: f64,
    mu: f64,
    parts: Parts,
    h: f64,
    y: &mut [f64],
    ytmp: &mut [f64],
    k: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    // Only the parts in use are touched: one contiguous range. Its common lengths get
    // fixed-size code (unrolled, no bounds checks): most of a solve is spent here.
    let r = lay.active(parts, p.segments[si].np);
    macro_rules! fixed {
        ($($len:literal),*) => {
            match r.len() {
                $($len => stages::<$len>(p, lay, si, s, mu, parts, h, y, ytmp, k, sc, r.start),)*
                _ => stages_dyn(p, lay, si, s, mu, parts, h, y, ytmp, k, sc, r),
            }
        };
    }
    fixed!(2, 4, 6, 8, 12, 14, 16, 18, 20, 24, 26, 30, 32, 44)
}

/// [`rk_step`] on the active range `lo..lo + L`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stages<const L: usize>(
    p: &Problem,
    lay: Layout,
    si: usize,
    s: f64,
    mu: f64,
    parts: Parts,
    h: f64,
    y: &mut [f64],
    ytmp: &mut [f64],
    k: &mut [f64],
    sc: &mut [(f64, f64)],
    lo: usize,
) {
    let d = lay.dim();
    let seg = &p.segments[si];
    let (rows, lens) = &SPARSE_A;
    rhs(p, lay, seg, si, s, mu, parts, y, &mut k[..d], sc);
    for i in 1..STAGES {
        let (done, rest) = k.split_at_mut(i * d);
        {
            let yt: &mut [f64; L] = (&mut ytmp[lo..lo + L]).try_into().unwrap();
            yt.copy_from_slice(&y[lo..lo + L]);
            for &(j, a) in &rows[i][..lens[i]] {
                let f = h * a;
                let kj: &[f64; L] = done[j * d + lo..j * d + lo + L].try_into().unwrap();
                for l in 0..L {
                    yt[l] += f * kj[l];
                }
            }
        }
        rhs(
            p,
            lay,
            seg,
            si,
            s + C[i] * h,
            mu,
            parts,
            ytmp,
            &mut rest[..d],
            sc,
        );
    }
    let (brow, blen) = &SPARSE_B;
    let yr: &mut [f64; L] = (&mut y[lo..lo + L]).try_into().unwrap();
    for &(i, b) in &brow[..*blen] {
        let f = h * b;
        let ki: &[f64; L] = k[i * d + lo..i * d + lo + L].try_into().unwrap();
        for l in 0..L {
            yr[l] += f * ki[l];
        }
    }
}

/// [`rk_step`] on any active range.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stages_dyn(
    p: &Problem,
    lay: Layout,
    si: usize,
    s: f64,
    mu: f64,
    parts: Parts,
    h: f64,
    y: &mut [f64],
    ytmp: &mut [f64],
    k: &mut [f64],
    sc: &mut [(f64, f64)],
    r: std::ops::Range<usize>,
) {
    let d = lay.dim();
    let seg = &p.segments[si];
    let (rows, lens) = &SPARSE_A;
    rhs(p, lay, seg, si, s, mu, parts, y, &mut k[..d], sc);
    for i in 1..STAGES {
        let (done, rest) = k.split_at_mut(i * d);
        let yt = &mut ytmp[r.clone()];
        yt.copy_from_slice(&y[r.clone()]);
        for &(j, a) in &rows[i][..lens[i]] {
            axpy(h * a, &done[j * d..(j + 1) * d][r.clone()], yt);
        }
        rhs(
            p,
            lay,
            seg,
            si,
            s + C[i] * h,
            mu,
            parts,
            ytmp,
            &mut rest[..d],
            sc,
        );
    }
    let (brow, blen) = &SPARSE_B;
    let yr = &mut y[r.clone()];
    for &(i, b) in &brow[..*blen] {
        axpy(h * b, &k[i * d..(i + 1) * d][r.clone()], yr);
    }
}

/// Result of one shooting pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Shot {
    /// φ_j: ψ_j(0), less `d_j m_j(0) + ∫τ` for `actuator_rotation` — the quantity the input fixes.
    pub phi: Vec<f64>,
    /// ∂φ_j/∂x_c, row-major n × cols.
    pub dphi: Vec<f64>,
    /// ∂ψ_j(0)/∂x_c, row-major n × cols (with the variational equations only).
    pub dpsi0: Vec<f64>,
    /// ∂m_j(0)/∂x_c, row-major n × cols (with the variational equations only).
    pub dm0: Vec<f64>,
}

impl Workspace {
    fn prepare(&mut self, lay: Layout) {
        let d = lay.dim();
        self.y.clear();
        self.y.resize(d, 0.0);
        self.ytmp.resize(d, 0.0);
        // Stages are only read where they were written in the same step.
        self.k.resize(STAGES * d, 0.0);
        self.sc.resize(lay.n, (0.0, 0.0));
    }
}

/// Which grid to integrate on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Grid {
    /// The grid the options ask for.
    Fine,
    /// About four times fewer steps, for the first Newton iterations.
    Coarse,
}

/// Integrates from s = L to s = 0 with relative tip angles `x` (compact tubes 1..) at
/// coupling `mu`; records nodes when the kinematics are integrated.
pub(crate) fn shoot(
    p: &Problem,
    x: &[f64],
    mu: f64,
    parts: Parts,
    grid: Grid,
    ws: &mut Workspace,
    shot: &mut Shot,
) {
    let record = parts.kinematics;
    let n = p.n();
    let lay = Layout::new(n);
    ws.prepare(lay);
    ws.nodes.clear();
    ws.node_s.clear();
    ws.node_seg.clear();
    ws.node_det.clear();
    ws.node_ddet.clear();
    ws.steps = 0;
    let kin = lay.kin();
    let p0 = lay.psi();
    ws.y[kin] = 1.0;
    ws.y[kin + 4] = 1.0;
    ws.y[kin + 8] = 1.0;
    let mut np_above = 0;
    let stride = node_stride(n);
    for si in (0..p.segments.len()).rev() {
        let seg = &p.segments[si];
        for j in np_above..seg.np {
            ws.y[p0 + j] = if j == 0 { 0.0 } else { x[j - 1] };
            ws.y[p0 + n + j] = 0.0;
            if parts.variational {
                for col in 0..lay.cols {
                    let o = lay.var() + col * 2 * n;
                    ws.y[o + j] = if col + 1 == j { 1.0 } else { 0.0 };
                    ws.y[o + n + j] = 0.0;
                }
            }
        }
        np_above = seg.np;
        let det_np = if parts.variational { seg.np } else { 0 };
        let steps = match grid {
            Grid::Fine => seg.steps,
            Grid::Coarse => seg.coarse_steps,
        };
        let h = -(seg.s1 - seg.s0) / steps as f64;
        if record {
            push_node(ws, lay, stride, seg.s1, si, det_np);
        }
        for step in 0..steps {
            let Workspace { y, ytmp, k, sc, .. } = ws;
            let s = seg.s1 + h * step as f64;
            rk_step(p, lay, si, s, mu, parts, h, y, ytmp, k, sc);
            if record {
                let s = if step + 1 == steps {
                    seg.s0
                } else {
                    seg.s1 + h * (step + 1) as f64
                };
                push_node(ws, lay, stride, s, si, det_np);
            }
        }
        ws.steps += steps;
    }
    record_shot(p, lay, &ws.y, parts.variational, shot);
}

/// The shooting's result from the state at s = 0: φ_j and, with the variational equations,
/// its derivatives (see [`Shot`]).
fn record_shot(p: &Problem, lay: Layout, y: &[f64], variational: bool, shot: &mut Shot) {
    let (n, p0) = (lay.n, lay.psi());
    shot.phi.clear();
    shot.dphi.clear();
    shot.dpsi0.clear();
    shot.dm0.clear();
    for j in 0..n {
        shot.phi
            .push(y[p0 + j] - p.held[j] * y[p0 + n + j] - p.held_twist[j]);
    }
    if variational {
        for j in 0..n {
            for col in 0..lay.cols {
                let o = lay.var() + col * 2 * n;
                shot.dphi.push(y[o + j] - p.held[j] * y[o + n + j]);
                shot.dpsi0.push(y[o + j]);
                shot.dm0.push(y[o + n + j]);
            }
        }
    }
}

fn push_node(ws: &mut Workspace, lay: Layout, stride: usize, s: f64, si: usize, det_np: usize) {
    let n = lay.n;
    if det_np > 0 {
        let det = jacobi_det(ws, lay, det_np, None);
        ws.node_det.push(det);
        // Jacobi's formula column by column: (∂ψ/∂x_c)' = ∂m/∂x_c, and 𝟙 is constant.
        let ddet = (1..det_np)
            .map(|c| jacobi_det(ws, lay, det_np, Some(c)))
            .sum();
        ws.node_ddet.push(ddet);
    }
    let start = ws.nodes.len();
    ws.nodes.resize(start + stride, 0.0);
    let p0 = lay.psi();
    ws.nodes[start..start + 2 * n].copy_from_slice(&ws.y[p0..p0 + 2 * n]);
    ws.nodes[start + 2 * n..start + stride].copy_from_slice(&ws.y[lay.kin()..lay.kin() + 12]);
    ws.node_s.push(s);
    ws.node_seg.push(si);
}

/// det Z(s) of the Jacobi test (docs/stability.md) from the current state: the
/// `np` × `np` determinant of [𝟙, ∂ψ/∂x_1, …, ∂ψ/∂x_{np−1}] over the tubes present at s
/// (compact tubes 0..np), the column 𝟙 standing for the rigid turn of every tip angle.
/// With `derivative = Some(c)`, column c holds ∂m/∂x_c instead (a term of d(det Z)/ds).
fn jacobi_det(ws: &mut Workspace, lay: Layout, np: usize, derivative: Option<usize>) -> f64 {
    let n = lay.n;
    let a = &mut ws.det_scratch;
    a.clear();
    a.resize(np * np, 0.0);
    for i in 0..np {
        a[i * np] = 1.0;
        for c in 1..np {
            let strain = if derivative == Some(c) { n } else { 0 };
            a[i * np + c] = ws.y[lay.var() + (c - 1) * 2 * n + strain + i];
        }
    }
    lu_det(a, np)
}

/// Determinant of the row-major `k` × `k` matrix `a` by Gaussian elimination with partial
/// pivoting (overwrites `a`; sizes up to 3 by cofactors, `a` left as it was): for the small
/// matrices of the Jacobi test, without allocating.
pub(crate) fn lu_det(a: &mut [f64], k: usize) -> f64 {
    // The sizes of two- and three-tube sets by the rule of Sarrus (no pivoting needed).
    match k {
        0 => return 1.0,
        1 => return a[0],
        2 => return a[0] * a[3] - a[1] * a[2],
        3 => {
            return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6])
                + a[2] * (a[3] * a[7] - a[4] * a[6])
        }
        _ => {}
    }
    let mut det = 1.0;
    for col in 0..k {
        let piv = (col..k)
            .max_by(|&i, &j| a[i * k + col].abs().total_cmp(&a[j * k + col].abs()))
            .unwrap_or(col);
        if a[piv * k + col] == 0.0 {
            return 0.0;
        }
        if piv != col {
            for c in 0..k {
                a.swap(piv * k + c, col * k + c);
            }
            det = -det;
        }
        let d = a[col * k + col];
        det *= d;
        for r in col + 1..k {
            let f = a[r * k + col] / d;
            if f != 0.0 {
                for c in col..k {
                    a[r * k + c] -= f * a[col * k + c];
                }
            }
        }
    }
    det
}

/// Residuals r_c = wrap((φ_j − φ_0) − (target_j − target_0)), j = c + 1, and their Jacobian
/// (row-major cols × cols).
pub(crate) fn residual(p: &Problem, shot: &Shot, r: &mut Vec<f64>, jac: Option<&mut Vec<f64>>) {
    let n = p.n();
    let cols = n.saturating_sub(1);
    r.clear();
    for j in 1..n {
        r.push(wrap(
            (shot.phi[j] - shot.phi[0]) - (p.target[j] - p.target[0]),
        ));
    }
    if let Some(jac) = jac {
        jac.clear();
        for j in 1..n {
            for c in 0..cols {
                jac.push(shot.dphi[j * cols + c] - shot.dphi[c]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Configuration, Robot, Tube};
    use proptest::prelude::*;

    /// A solve's tip pose, base twist and 101 backbone positions, as bits.
    #[cfg(target_arch = "x86_64")]
    fn bits(robot: &Robot, config: &Configuration) -> Vec<u64> {
        let mut solver = crate::Solver::new(crate::SolverOptions::default()).unwrap();
        let sol = solver.solve(robot, config).unwrap();
        let mut positions = Vec::new();
        sol.sample_positions_into(101, &mut positions);
        let twist = sol.base_twist();
        sol.tip_position()
            .iter()
            .chain(sol.tip_rotation().iter())
            .chain(twist.iter().flatten())
            .chain(positions.iter().flat_map(|p| p.iter()))
            .chain(std::iter::once(&sol.position(0.37 * sol.length())[0]))
            .map(|v| v.to_bits())
            .collect()
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_changes_no_bit() {
        use crate::numerics::simd::both_paths;
        use crate::test_problems::{five_tubes, nitinol_three, paper_configuration, paper_pair};
        let cases = [
            (
                paper_pair(12.0),
                paper_configuration(0.1, 160f64.to_radians()),
            ),
            nitinol_three(),
            // An active range of a length without fixed-size code.
            five_tubes(),
        ];
        for (robot, config) in &cases {
            let (plain, wide) = both_paths(|| bits(robot, config));
            assert_eq!(plain, wide);
        }
    }

    proptest! {
        /// The Jacobi test's determinants equal nalgebra's LU determinant, at every size.
        #[test]
        fn lu_det_matches_nalgebra(k in 1usize..=5, values in prop::collection::vec(-2.0f64..2.0, 25)) {
            let m = nalgebra::DMatrix::from_row_slice(k, k, &values[..k * k]);
            let mut a = values[..k * k].to_vec();
            let ours = lu_det(&mut a, k);
            let theirs = m.determinant();
            prop_assert!((ours - theirs).abs() <= 1e-12 * (1.0 + theirs.abs()), "{ours} vs {theirs}");
        }
    }

    fn robot_strategy() -> impl Strategy<Value = (Robot, Configuration, Vec<f64>)> {
        (2usize..=4).prop_flat_map(|n| {
            let tube = (
                0.2f64..0.5,
                0.1f64..1.0,
                0.0f64..25.0,
                -10.0f64..10.0,
                0.2f64..3.0,
                0.2f64..3.0,
            );
            (
                proptest::collection::vec(tube, n),
                proptest::collection::vec(0.01f64..0.2, n),
                proptest::collection::vec(-3.0f64..3.0, n),
                proptest::collection::vec(-1.0f64..1.0, n - 1),
                any::<bool>(),
            )
                .prop_map(|(tubes, ext, rot, x, actuator)| {
                    let tubes: Vec<Tube> = tubes
                        .into_iter()
                        .map(|(len, frac, k, tau, ei, gj)| {
                            Tube::new(len, k, ei, gj)
                                .with_torsion(tau)
                                .with_curved_length(len * frac)
                        })
                        .collect();
                    let ext: Vec<f64> = ext
                        .iter()
                        .zip(&tubes)
                        .map(|(e, t)| e.min(t.length))
                        .collect();
                    let robot = Robot::new(tubes).unwrap();
                    let config = if actuator {
                        Configuration::with_actuator_rotation(ext, rot)
                    } else {
                        Configuration::with_base_rotation(ext, rot)
                    };
                    (robot, config, x)
                })
        })
    }

    /// Robots of every tube form: segments with out-of-plane u*, linear profiles, keyed
    /// pairs (base rotations only, as keys need them).
    fn general_strategy() -> impl Strategy<Value = (Robot, Configuration, Vec<f64>)> {
        use crate::model::{Precurvature, Profile, Segment};
        use nalgebra::Vector3;
        let u = || (-15.0f64..15.0, -15.0f64..15.0, -8.0f64..8.0);
        let tube = (
            0.2f64..0.4,
            0usize..3,
            u(),
            u(),
            0.3f64..2.0,
            0.3f64..2.0,
            any::<bool>(),
            -3.0f64..3.0,
        );
        (2usize..=4).prop_flat_map(move |n| {
            (
                proptest::collection::vec(tube.clone(), n),
                proptest::collection::vec(0.02f64..0.2, n),
                proptest::collection::vec(-3.0f64..3.0, n),
                proptest::collection::vec(-1.0f64..1.0, n),
            )
                .prop_map(|(specs, ext, mut rot, x)| {
                    let n = specs.len();
                    let tubes: Vec<Tube> = specs
                        .iter()
                        .enumerate()
                        .map(|(i, &(len, form, a, b, ei, gj, keyed, key))| {
                            let (a, b) = (Vector3::new(a.0, a.1, a.2), Vector3::new(b.0, b.1, b.2));
                            let p = match form {
                                0 => Precurvature::Segments(vec![
                                    Segment {
                                        length: 0.6 * len,
                                        precurvature: a,
                                    },
                                    Segment {
                                        length: 0.4 * len,
                                        precurvature: b,
                                    },
                                ]),
                                1 => Precurvature::Profile(Profile {
                                    arc_length: vec![0.0, 0.5 * len, len],
                                    precurvature: vec![a, b, a],
                                }),
                                _ => Precurvature::constant(len, a.x, a.z),
                            };
                            let t = Tube::new(len, 0.0, ei, gj).with_precurvature(p);
                            if keyed && i + 1 < n {
                                t.with_key(key)
                            } else {
                                t
                            }
                        })
                        .collect();
                    for i in (0..n - 1).rev() {
                        if let Some(k) = tubes[i].key {
                            rot[i] = rot[i + 1] + k;
                        }
                    }
                    let ext: Vec<f64> = ext
                        .iter()
                        .zip(&tubes)
                        .map(|(e, t)| e.min(t.length))
                        .collect();
                    let x = x[..n - 1].to_vec();
                    (
                        Robot::new(tubes).unwrap(),
                        Configuration::with_base_rotation(ext, rot),
                        x,
                    )
                })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// The variational Jacobian of the general equations (segments, profiles, keys)
        /// equals central differences of the shooting map.
        #[test]
        fn general_jacobian_matches_central_differences((robot, config, x) in general_strategy()) {
            let p = Problem::new(&robot, &config, 0.02, 0.3).unwrap();
            let parts = Parts { variational: true, kinematics: false };
            let mut ws = Workspace::default();
            let mut shot = Shot::default();
            let x = &x[..p.unknowns()];
            shoot(&p, x, 1.0, parts, Grid::Fine, &mut ws, &mut shot);
            let cols = p.unknowns();
            let jac = shot.dphi.clone();
            let mut phi_at = |xs: &[f64]| {
                let mut s = Shot::default();
                shoot(&p, xs, 1.0, Parts { variational: false, kinematics: false }, Grid::Fine, &mut ws, &mut s);
                s.phi
            };
            let h = 1e-6;
            for c in 0..cols {
                let mut xp = x.to_vec();
                let mut xm = x.to_vec();
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (phi_at(&xp), phi_at(&xm));
                for j in 0..p.n() {
                    let fd = (fp[j] - fm[j]) / (2.0 * h);
                    let an = jac[j * cols + c];
                    prop_assert!((fd - an).abs() <= 1e-6 * (1.0 + an.abs()), "∂φ{j}/∂x{c}: {an} vs {fd}");
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The variational Jacobian equals central differences of the shooting map.
        #[test]
        fn jacobian_matches_central_differences((robot, config, x) in robot_strategy()) {
            let p = Problem::new(&robot, &config, 0.02, 0.3).unwrap();
            let parts = Parts { variational: true, kinematics: false };
            let mut ws = Workspace::default();
            let mut shot = Shot::default();
            shoot(&p, &x, 1.0, parts, Grid::Fine, &mut ws, &mut shot);
            let cols = p.unknowns();
            let jac = shot.dphi.clone();
            let phi_at = |xs: &[f64], ws: &mut Workspace| {
                let mut s = Shot::default();
                shoot(&p, xs, 1.0, Parts { variational: false, kinematics: false }, Grid::Fine, ws, &mut s);
                s.phi
            };
            let h = 1e-6;
            for c in 0..cols {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (phi_at(&xp, &mut ws), phi_at(&xm, &mut ws));
                for j in 0..p.n() {
                    let fd = (fp[j] - fm[j]) / (2.0 * h);
                    let an = jac[j * cols + c];
                    prop_assert!((fd - an).abs() <= 1e-6 * (1.0 + an.abs()), "∂φ{j}/∂x{c}: {an} vs {fd}");
                }
            }
        }
    }
}
