//! Shooting from the base to the tip through the Cosserat equations of concentric tubes.
//!
//! State y = [p, B, n, m, ψ_j, w_j]: position, the backbone's rotation-minimising (Bishop)
//! frame B (row-major; u_z = 0), the internal force n and moment m (base frame), every
//! present body's angle ψ_j about the backbone's z axis and torsional state w_j (for a body
//! of one tube its strain u_jz − u_jz*; keyed chains and tubes of other forms are
//! integrated on general segments, [`super::general`]). On a classic segment (every body
//! one tube of constant u* = [κ_j, 0, τ_j])
//!
//! ```text
//! b = Bᵀ m,   u_x = (b_x + S_x)/EI,   u_y = (b_y + S_y)/EI,   S = Σ_j E_jI_j κ_j (cos ψ_j, sin ψ_j),
//! p' = B e₃,   B' = B [u]×,   n' = −μ f,   m' = −p' × n,
//! ψ_j' = w_j + τ_j,   w_j' = (E_jI_j κ_j / G_jJ_j)(sin ψ_j u_x − cos ψ_j u_y),
//! ```
//!
//! which with n = m = 0 is eq. 7 and 9 exactly. Tube j's material frame is B R_z(ψ_j).
//! The variational equations (the linearisation of the right-hand side, integrated by the
//! same Runge–Kutta steps) give the derivative of the shooting map. A column carries only
//! what varies along s and is read (see [`Cols`]): the frame's variation as a rotation
//! vector φ in the body frame, δB = B \[φ\]× (3 values instead of 9: B stays a rotation),
//! whose equation follows from B' = B \[u\]×,
//!
//! ```text
//! φ' = δu − u × φ,   δb = Bᵀ δm − φ × b,   δt = B (φ × e₃),   δm' = −δt × n − t × δn,
//! ```
//!
//! n′ = −μf does not depend on the state, so δn is constant between break points and kept
//! apart, and δp, which nothing else depends on, is integrated only when the tip position's
//! derivative is wanted. (δB = B \[φ\]× holds exactly for the differential equations; for
//! their Runge–Kutta solution it holds to the integration's truncation error, so the
//! columns are the derivative of the discrete map to that accuracy: Newton's method still
//! converges quadratically down to it, and the sensitivities agree with central
//! differences of the discrete map as closely as those can be formed, `tests/loads.rs`.)

use nalgebra::{Matrix3, Vector3};
use wide::f64x2;

use super::general::{self, GeneralStep};
use super::problem::{LSeg, LoadedProblem, Slope, BF, MM, NF, P, PSI};
use crate::geometry::trig::sin_cos;
use crate::numerics::simd::avx2_dispatch;
use crate::numerics::tableau::{SPARSE_A, SPARSE_B, STAGES};

/// Which grid to integrate on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Grid {
    /// The grid of the options.
    Fine,
    /// The cheaper grid for the first Newton iterations.
    Coarse,
    /// The fine grid with every step cut into this many (the Jacobi test's nodes).
    Refined(usize),
}

/// Layout of one variational column: [φ (3: δB = B \[φ\]×), δm (3), δψ_j (n), δw_j (n)].
/// Columns are stored in blocks of [`LANES`], value by value interleaved (column c's value
/// v at `d + (c / LANES)·dim·LANES + v·LANES + c % LANES`, [`Workspace::at`]), so that the
/// right-hand side of a block is formed in SIMD registers, all its columns at once.
/// With `positions`, every column's δp is kept apart in [`Workspace::dp`]: nothing reads
/// it, so it is only summed from each stage's δt with the step's weights ([`rk_step`]),
/// never formed at the stages. δn, constant along s but for the jumps of moving break
/// points, is kept in [`Workspace::dn`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Cols {
    /// Number of present tubes.
    pub n: usize,
    /// Whether δp is integrated.
    pub positions: bool,
}

/// Columns per block of the interleaved layout ([`Cols`]): a SIMD register of f64.
pub(crate) const LANES: usize = 2;

/// Index of component `r` (0..3) of column `c`'s δn in [`Workspace::dn`] or δp in
/// [`Workspace::dp`]: interleaved by blocks of [`LANES`] as the columns' values are.
pub(crate) fn triple(c: usize, r: usize) -> usize {
    (c / LANES) * 3 * LANES + r * LANES + c % LANES
}

/// Offset of the frame's rotation vector φ in a column.
pub(crate) const CPHI: usize = 0;
/// Offset of δm in a column.
pub(crate) const CM: usize = 3;
/// Offset of δψ in a column.
pub(crate) const CPSI: usize = 6;

impl Cols {
    /// Offset of δw.
    pub fn w(&self) -> usize {
        CPSI + self.n
    }

    /// Values per column (δp apart).
    pub fn dim(&self) -> usize {
        CPSI + 2 * self.n
    }

    /// Values of the blocks holding `cols` columns (the last block padded with zero
    /// columns).
    pub fn block_values(&self, cols: usize) -> usize {
        cols.div_ceil(LANES) * LANES * self.dim()
    }

    /// The state index each column value varies, in column order (`None` for φ, which is
    /// not a state component: see [`Workspace::col_add`]).
    fn state_index(&self, i: usize) -> Option<usize> {
        let w = self.w();
        match i {
            _ if i < CM => None,
            _ if i < CPSI => Some(MM + i - CM),
            _ if i < w => Some(PSI + i - CPSI),
            _ => Some(PSI + self.n + i - w),
        }
    }
}

/// Scratch space and results of one shooting pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    /// The state (`dim` values) then the variational columns in interleaved blocks of
    /// [`LANES`] ([`Cols`], [`Workspace::at`]; δp apart, in `dp`), at the tip after
    /// [`shoot`].
    pub y: Vec<f64>,
    /// The columns' layout of the last pass.
    pub lay: Cols,
    /// δn of every column (3 each, interleaved as the values: [`triple`]), at the tip after [`shoot`].
    pub dn: Vec<f64>,
    /// With [`Cols::positions`]: δp of every column (as δn), at the tip after [`shoot`].
    pub dp: Vec<f64>,
    /// The columns integrated: `0..active` (the others are zero, waiting for a jump at a
    /// break point to start them: [`Pass::waiting`]).
    pub active: usize,
    /// Length of the state.
    pub d: usize,
    ytmp: Vec<f64>,
    k: Vec<f64>,
    sc: Vec<(f64, f64)>,
    /// Per compact tube j: w_j(e_j) and its derivative along each column (`1 + cols` values).
    pub ends: Vec<f64>,
    /// Per compact tube j: the right-hand side w_j' just below e_j (for moving ends).
    pub end_rates: Vec<f64>,
    /// Recorded states (`dim` each) in increasing s, with their arc length and segment.
    pub nodes: Vec<f64>,
    /// See `nodes`.
    pub node_s: Vec<f64>,
    /// See `nodes`.
    pub node_seg: Vec<usize>,
    /// Variational columns of the last pass.
    pub cols: usize,
    /// With [`Pass::cuts`]: the arc length of every node, from s = 0 on.
    pub cut_s: Vec<f64>,
    /// With [`Pass::cuts`]: the Jacobi test's determinant at every node
    /// ([`super::stability::cut_det`]).
    pub cut_det: Vec<f64>,
}

impl Workspace {
    /// Index in `y` of value `v` of column `c`.
    pub fn at(&self, c: usize, v: usize) -> usize {
        self.d + (c / LANES) * LANES * self.lay.dim() + v * LANES + c % LANES
    }

    /// Value `v` of variational column `c` (δp apart: [`Workspace::col_p`]).
    pub fn col_value(&self, c: usize, v: usize) -> f64 {
        self.y[self.at(c, v)]
    }

    /// Starts the waiting columns up to `c`, all of them: columns start in increasing order
    /// (the caller orders them so). Zeroes the blocks not integrated so far (the padding of
    /// the integrated values may have written into them; the waiting columns of a block
    /// already integrated are zero, their equations being linear and homogeneous).
    pub fn start(&mut self, c: usize) {
        if c >= self.active {
            let bv = LANES * self.lay.dim();
            let (from, to) = (self.active.div_ceil(LANES), (c + 1).div_ceil(LANES));
            if to > from {
                self.y[self.d + from * bv..self.d + to * bv].fill(0.0);
            }
            self.active = c + 1;
        }
    }

    /// Adds `a` times column `src` to column `dst`: its values, δn, δp and the values at
    /// the tubes' ends.
    pub fn col_axpy(&mut self, dst: usize, a: f64, src: usize) {
        if a == 0.0 {
            return;
        }
        for i in 0..self.lay.dim() {
            let (od, os) = (self.at(dst, i), self.at(src, i));
            self.y[od] += a * self.y[os];
        }
        // δp is empty without `positions`.
        for v in [&mut self.dn, &mut self.dp] {
            if !v.is_empty() {
                for r in 0..3 {
                    v[triple(dst, r)] += a * v[triple(src, r)];
                }
            }
        }
        let stride = self.cols + 1;
        for j in 0..self.ends.len() / stride {
            self.ends[j * stride + 1 + dst] += a * self.ends[j * stride + 1 + src];
        }
    }

    /// δp of column `c` (with `positions`).
    pub fn col_p(&self, c: usize) -> Vector3<f64> {
        Vector3::from_fn(|r, _| self.dp[triple(c, r)])
    }

    /// δn of column `c`.
    pub fn col_n(&self, c: usize) -> Vector3<f64> {
        Vector3::from_fn(|r, _| self.dn[triple(c, r)])
    }

    /// The variation of the frame δB = B \[φ\]×, of the force and of the moment carried by
    /// column `c`, at the current state.
    pub fn col_parts(&self, c: usize) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let v = |i: usize| self.col_value(c, i);
        let b = Matrix3::from_row_slice(&self.y[BF..BF + 9]);
        let phi = Vector3::new(v(CPHI), v(CPHI + 1), v(CPHI + 2));
        (
            b * phi.cross_matrix(),
            self.col_n(c),
            Vector3::new(v(CM), v(CM + 1), v(CM + 2)),
        )
    }

    /// Adds `f − g` (state layout, `g` zero when `None`) to column `c`; the frame's part
    /// δB as φ = vex(Bᵀ δB), B the current state's frame (exact when Bᵀ δB is skew, as the
    /// jumps of B' = B \[u\]× are).
    pub fn col_add(&mut self, c: usize, f: &[f64], g: Option<&[f64]>) {
        let lay = self.lay;
        let dv = lay.dim();
        let diff = |i: usize| f[i] - g.map_or(0.0, |g| g[i]);
        let db = Matrix3::from_fn(|r, k| diff(BF + 3 * r + k));
        let a = Matrix3::from_row_slice(&self.y[BF..BF + 9]).transpose() * db;
        let phi = [
            0.5 * (a[(2, 1)] - a[(1, 2)]),
            0.5 * (a[(0, 2)] - a[(2, 0)]),
            0.5 * (a[(1, 0)] - a[(0, 1)]),
        ];
        for i in 0..dv {
            let at = self.at(c, i);
            self.y[at] += match lay.state_index(i) {
                Some(si) => diff(si),
                None => phi[i - CPHI],
            };
        }
        if lay.positions {
            for r in 0..3 {
                self.dp[triple(c, r)] += diff(P + r);
            }
        }
        for r in 0..3 {
            self.dn[triple(c, r)] += diff(NF + r);
        }
    }
}

/// The state derivative f(y) on `seg` at load `mu`, `t` (m) beyond its lower end (state
/// part only, `dim` values): the classic equations above or, on a general segment, those of
/// [`super::general`].
#[inline(always)]
pub(crate) fn rhs_state(
    p: &LoadedProblem,
    seg: &LSeg,
    t: f64,
    mu: f64,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) -> Bending {
    match seg.general {
        None => rhs_classic(p, seg, mu, y, dy, sc),
        Some(gi) => super::general::rhs_state(p, seg, gi, t, mu, y, dy, sc),
    }
}

/// [`rhs_state`] on a classic segment.
#[inline(always)]
fn rhs_classic(
    p: &LoadedProblem,
    seg: &LSeg,
    mu: f64,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) -> Bending {
    let n = p.n();
    let base = seg.tseg * n;
    let coef = Coefficients {
        np: seg.np,
        k: &p.base.seg_k[base..base + n],
        kt: &p.seg_kt[base..base + n],
        tau: &p.base.seg_tau[base..base + n],
        ei: seg.ei,
        line_force: seg.line_force,
    };
    rhs_core(p, &coef, mu, y, dy, sc)
}

/// The coefficients of the right-hand side on one piece of the backbone.
pub(crate) struct Coefficients<'a> {
    /// Tubes `0..np` may be present; tubes with k = 0 and τ = 0 among them contribute nothing.
    pub np: usize,
    /// E_jI_j κ_j per compact tube.
    pub k: &'a [f64],
    /// E_jI_j κ_j / G_jJ_j per compact tube.
    pub kt: &'a [f64],
    /// τ_j per compact tube.
    pub tau: &'a [f64],
    /// Σ E_jI_j of the present tubes.
    pub ei: f64,
    /// Line force f at full load.
    pub line_force: Vector3<f64>,
}

/// The state's curvature and the body-frame moment b = Bᵀm that the variational columns
/// reuse.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bending {
    /// u_x, u_y.
    pub u: [f64; 2],
    /// b = Bᵀ m.
    pub b: [f64; 3],
}

/// [`rhs_state`] with explicit classic coefficients.
#[inline(always)]
pub(crate) fn rhs_core(
    p: &LoadedProblem,
    seg: &Coefficients<'_>,
    mu: f64,
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) -> Bending {
    let n = p.n();
    let np = seg.np;
    let k = seg.k;
    let tau = seg.tau;
    let (mut sx, mut sy) = (0.0, 0.0);
    for j in 0..np {
        let (s, c) = sin_cos(y[PSI + j]);
        sc[j] = (s, c);
        sx += k[j] * c;
        sy += k[j] * s;
    }
    let bending = backbone(seg.ei, seg.line_force, mu, [sx, sy], y, dy);
    let [ux, uy] = bending.u;
    let w0 = PSI + n;
    for j in 0..np {
        let (s, c) = sc[j];
        dy[PSI + j] = y[w0 + j] + tau[j];
        dy[w0 + j] = seg.kt[j] * (s * ux - c * uy);
    }
    for j in np..n {
        dy[PSI + j] = 0.0;
        dy[w0 + j] = 0.0;
    }
    bending
}

/// The backbone's part of the right-hand side, whatever the tubes' coefficients, given the
/// precurvature moment S in the Bishop frame (`s` = [S_x, S_y]): u_xy = (b_xy + S)/EI,
/// p' = B e₃, B' = B \[u\]×, n' = −μ f, m' = −p' × n.
#[inline(always)]
pub(crate) fn backbone(
    ei: f64,
    line_force: Vector3<f64>,
    mu: f64,
    [sx, sy]: [f64; 2],
    y: &[f64],
    dy: &mut [f64],
) -> Bending {
    let b = &y[BF..BF + 9];
    let m = &y[MM..MM + 3];
    let bx = b[0] * m[0] + b[3] * m[1] + b[6] * m[2];
    let by = b[1] * m[0] + b[4] * m[1] + b[7] * m[2];
    let bz = b[2] * m[0] + b[5] * m[1] + b[8] * m[2];
    let ux = (bx + sx) / ei;
    let uy = (by + sy) / ei;
    let t = [b[2], b[5], b[8]];
    dy[P..P + 3].copy_from_slice(&t);
    for r in 0..3 {
        let (a, bb, c) = (b[3 * r], b[3 * r + 1], b[3 * r + 2]);
        dy[BF + 3 * r] = -c * uy;
        dy[BF + 3 * r + 1] = c * ux;
        dy[BF + 3 * r + 2] = a * uy - bb * ux;
    }
    let nf = &y[NF..NF + 3];
    for r in 0..3 {
        dy[NF + r] = -mu * line_force[r];
    }
    dy[MM] = -(t[1] * nf[2] - t[2] * nf[1]);
    dy[MM + 1] = -(t[2] * nf[0] - t[0] * nf[2]);
    dy[MM + 2] = -(t[0] * nf[1] - t[1] * nf[0]);
    Bending {
        u: [ux, uy],
        b: [bx, by, bz],
    }
}

/// f(y) and its linearisation along every variational column (layout `lay`, δn in `dn`) on
/// a classic segment; with `positions`, adds `weight` δt of every column to its δp in `dp`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rhs(
    p: &LoadedProblem,
    seg: &LSeg,
    mu: f64,
    cols: usize,
    lay: Cols,
    by: (&[f64], &mut [f64], f64),
    y: &[f64],
    dy: &mut [f64],
    sc: &mut [(f64, f64)],
) {
    let d = p.dim();
    let bending = rhs_classic(p, seg, mu, &y[..d], &mut dy[..d], sc);
    if cols == 0 {
        return;
    }
    let at = Stage {
        seg_ei: seg.ei,
        bending,
        y,
        positions: lay.positions,
    };
    let (n, base) = (p.n(), seg.tseg * p.n());
    let terms = Classic {
        np: seg.np,
        k: &p.base.seg_k[base..base + n],
        kt: &p.seg_kt[base..base + n],
        sc: &sc[..n],
    };
    for_count(p.n(), &at, &terms, cols, by, dy);
}

/// [`columns`] for `n` present bodies, with `n` a constant for the common counts.
#[inline(always)]
pub(crate) fn for_count<B: BodyTerms>(
    n: usize,
    at: &Stage<'_>,
    terms: &B,
    cols: usize,
    by: (&[f64], &mut [f64], f64),
    dy: &mut [f64],
) {
    match n {
        1 => columns(Fixed::<1>, at, terms, cols, by, dy),
        2 => columns(Fixed::<2>, at, terms, cols, by, dy),
        3 => columns(Fixed::<3>, at, terms, cols, by, dy),
        4 => columns(Fixed::<4>, at, terms, cols, by, dy),
        n => columns(Dynamic(n), at, terms, cols, by, dy),
    }
}

/// The number of present tubes, known at compile time for the common counts ([`Fixed`]) so
/// that the loops over tubes of [`columns`] unroll and its indices are constants.
pub(crate) trait TubeCount: Copy {
    /// The count.
    fn n(self) -> usize;
}

/// A count known at compile time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed<const N: usize>;

impl<const N: usize> TubeCount for Fixed<N> {
    #[inline(always)]
    fn n(self) -> usize {
        N
    }
}

/// Any other count.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dynamic(usize);

impl TubeCount for Dynamic {
    #[inline(always)]
    fn n(self) -> usize {
        self.0
    }
}

/// What the columns' right-hand side reads of one stage.
pub(crate) struct Stage<'a> {
    /// Σ E_jI_j of the present tubes.
    pub seg_ei: f64,
    /// The stage's curvature and body-frame moment.
    pub bending: Bending,
    /// The stage's state and columns.
    pub y: &'a [f64],
    /// Whether δp is summed.
    pub positions: bool,
}

/// The bodies' terms of the variational equations at one stage, for [`columns`]: body j's
/// precurvature moment in the Bishop frame e^{iψ_j} K_j = (a_j, b_j) enters δS =
/// Σ δψ_j (−b_j, a_j), and its torsion equation w_j' = c_j (u_x L_s − u_y L_c) with the
/// lever (L_s, L_c) and coupling c_j; ψ_j' = r_j w_j + τ_j.
pub(crate) trait BodyTerms {
    /// Bodies `0..np` are present.
    fn np(&self) -> usize;
    /// (b_j, a_j).
    fn moment(&self, j: usize) -> (f64, f64);
    /// (L_s, L_c).
    fn lever(&self, j: usize) -> (f64, f64);
    /// c_j.
    fn coupling(&self, j: usize) -> f64;
    /// r_j δw_j.
    fn twist(&self, j: usize, dw: f64x2) -> f64x2;
}

/// The classic terms: one tube per body, u* = [κ_j, 0, τ_j], (a_j, b_j) = k_j (cos ψ_j,
/// sin ψ_j), lever (sin ψ_j, cos ψ_j), coupling k_j/G_jJ_j, r_j = 1.
pub(crate) struct Classic<'a> {
    /// Present tubes.
    pub np: usize,
    /// E_jI_j κ_j.
    pub k: &'a [f64],
    /// E_jI_j κ_j / G_jJ_j.
    pub kt: &'a [f64],
    /// (sin ψ_j, cos ψ_j).
    pub sc: &'a [(f64, f64)],
}

impl BodyTerms for Classic<'_> {
    #[inline(always)]
    fn np(&self) -> usize {
        self.np
    }
    #[inline(always)]
    fn moment(&self, j: usize) -> (f64, f64) {
        let (s, c) = self.sc[j];
        (self.k[j] * s, self.k[j] * c)
    }
    #[inline(always)]
    fn lever(&self, j: usize) -> (f64, f64) {
        self.sc[j]
    }
    #[inline(always)]
    fn coupling(&self, j: usize) -> f64 {
        self.kt[j]
    }
    #[inline(always)]
    fn twist(&self, _j: usize, dw: f64x2) -> f64x2 {
        dw
    }
}

/// The variational columns' part of the right-hand side, block by block ([`LANES`]
/// columns at once), the bodies' terms from `terms`.
#[inline(always)]
fn columns<T: TubeCount, B: BodyTerms>(
    tubes: T,
    at: &Stage<'_>,
    terms: &B,
    cols: usize,
    (dn_all, dp, weight): (&[f64], &mut [f64], f64),
    dy: &mut [f64],
) {
    let Stage { y, bending, .. } = *at;
    let [ux, uy] = bending.u;
    let n = tubes.n();
    let d = PSI + 2 * n;
    let np = terms.np();
    let dvn = CPSI + 2 * n;
    let cw = CPSI + n;
    let bv = LANES * dvn;
    let zero = f64x2::ZERO;
    for blk in 0..cols.div_ceil(LANES) {
        let o = d + blk * bv;
        let yv = &y[o..o + bv];
        let dv = &mut dy[o..o + bv];
        let mut st = |i: usize, v: f64x2| {
            dv[LANES * i..LANES * i + LANES].copy_from_slice(&v.to_array());
        };
        let ld = |i: usize| f64x2::new([yv[LANES * i], yv[LANES * i + 1]]);
        let (mut dsx, mut dsy) = (zero, zero);
        for j in 0..n {
            if j < np {
                let (ks, kc) = terms.moment(j);
                let dpsi = ld(CPSI + j);
                dsx -= dpsi * ks;
                dsy += dpsi * kc;
            }
        }
        let by = (dn_all, &mut *dp, weight);
        let (dux, duy) = frame_columns(at, blk, [dsx, dsy], &ld, &mut st, by);
        for j in 0..n {
            if j < np {
                let (s, c) = terms.lever(j);
                let dpsi = ld(CPSI + j);
                st(CPSI + j, terms.twist(j, ld(cw + j)));
                st(
                    cw + j,
                    (dpsi * (c * ux) + dux * s + dpsi * (s * uy) - duy * c) * terms.coupling(j),
                );
            } else {
                st(CPSI + j, zero);
                st(cw + j, zero);
            }
        }
    }
}

/// The backbone's part of one block of columns, given δS = (`ds`): δu, φ' = δu − u × φ,
/// δm' = −δt × n − t × δn (stored through `st`), and δp += `weight` δt with `positions`.
/// Returns (δu_x, δu_y).
#[inline(always)]
fn frame_columns(
    at: &Stage<'_>,
    blk: usize,
    [dsx, dsy]: [f64x2; 2],
    ld: &impl Fn(usize) -> f64x2,
    st: &mut impl FnMut(usize, f64x2),
    (dn_all, dp, weight): (&[f64], &mut [f64], f64),
) -> (f64x2, f64x2) {
    let Bending {
        u: [ux, uy],
        b: [bx, by, bz],
    } = at.bending;
    let y = at.y;
    let b = &y[BF..BF + 9];
    let nf = &y[NF..NF + 3];
    let t = [b[2], b[5], b[8]];
    let inv_ei = 1.0 / at.seg_ei;
    let zero = f64x2::ZERO;
    let o3 = 3 * blk * LANES;
    let dn = [0, 1, 2].map(|r| {
        let at = o3 + LANES * r;
        f64x2::new([dn_all[at], dn_all[at + 1]])
    });
    let (fx, fy, fz) = (ld(CPHI), ld(CPHI + 1), ld(CPHI + 2));
    let (dm0, dm1, dm2) = (ld(CM), ld(CM + 1), ld(CM + 2));
    // δb = Bᵀ δm − φ × b (x and y).
    let dbx = dm0 * b[0] + dm1 * b[3] + dm2 * b[6] - (fy * bz - fz * by);
    let dby = dm0 * b[1] + dm1 * b[4] + dm2 * b[7] - (fz * bx - fx * bz);
    let dux = (dbx + dsx) * inv_ei;
    let duy = (dby + dsy) * inv_ei;
    // φ' = δu − u × φ, u = (u_x, u_y, 0).
    st(CPHI, dux - fz * uy);
    st(CPHI + 1, duy + fz * ux);
    st(CPHI + 2, fx * uy - fy * ux);
    // δt = B (φ × e₃) = B (φ_y, −φ_x, 0).
    let dt = [
        fy * b[0] - fx * b[1],
        fy * b[3] - fx * b[4],
        fy * b[6] - fx * b[7],
    ];
    // δm' = −δt × n − t × δn.
    st(
        CM,
        zero - (dt[1] * nf[2] - dt[2] * nf[1] + dn[2] * t[1] - dn[1] * t[2]),
    );
    st(
        CM + 1,
        zero - (dt[2] * nf[0] - dt[0] * nf[2] + dn[0] * t[2] - dn[2] * t[0]),
    );
    st(
        CM + 2,
        zero - (dt[0] * nf[1] - dt[1] * nf[0] + dn[1] * t[0] - dn[0] * t[1]),
    );
    if at.positions && weight != 0.0 {
        for (r, t) in dt.iter().enumerate() {
            let at = o3 + LANES * r;
            let sum = f64x2::new([dp[at], dp[at + 1]]) + *t * weight;
            dp[at..at + LANES].copy_from_slice(&sum.to_array());
        }
    }
    (dux, duy)
}

/// Stage vectors are padded to a multiple of this many values, so that the vectorised loop
/// of [`combine`] has no scalar remainder (measured: 2 % fewer instructions than none, as
/// many as 8).
const BLOCK: usize = 4;

/// The length of the stage vectors holding `values` values: padded to whole blocks (the
/// padding is combined with the rest and never read).
pub(crate) fn padded(values: usize) -> usize {
    values.div_ceil(BLOCK) * BLOCK
}

/// out = base + Σ_t f_t k_{j_t} over the first `len` values, `T` terms, stage vectors `len`
/// apart in `k`: one pass over the values, each sum in a register (instead of one axpy per
/// term through memory: 15–20 % fewer instructions for a solve), formed in the order of the
/// terms as the axpys did, so the results are the same to the bit.
#[inline(always)]
fn combine<const T: usize>(
    out: &mut [f64],
    base: &[f64],
    k: &[f64],
    len: usize,
    terms: &[(usize, f64)],
    h: f64,
) {
    let mut f = [0.0; T];
    let mut ks: [&[f64]; T] = [&[]; T];
    for t in 0..T {
        let at = terms[t].0 * len;
        ks[t] = &k[at..at + len];
        f[t] = h * terms[t].1;
    }
    for (i, (o, &b)) in out[..len].iter_mut().zip(&base[..len]).enumerate() {
        let mut a = b;
        for t in 0..T {
            a += f[t] * ks[t][i];
        }
        *o = a;
    }
}

/// [`combine`] with the number of terms known at run time (at most [`STAGES`]).
#[inline(always)]
fn combine_any(
    out: &mut [f64],
    base: &[f64],
    k: &[f64],
    len: usize,
    terms: &[(usize, f64)],
    h: f64,
) {
    macro_rules! by_count {
        ($($t:literal),*) => {
            match terms.len() {
                $($t => combine::<$t>(out, base, k, len, terms, h),)*
                _ => combine::<STAGES>(out, base, k, len, terms, h),
            }
        };
    }
    by_count!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11)
}

avx2_dispatch! {
    /// [`rk_step_body`], in its AVX2 copy where the processor has it
    /// ([`crate::numerics::simd`]): the stages' sums ([`combine`]) then run four values wide
    /// instead of two, with the same results to the bit (`tests::avx2_changes_no_bit`).
    fn rk_step => rk_step_body(
        p: &LoadedProblem,
        seg: &LSeg,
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

/// One step of the 8th-order scheme of [`crate::numerics::tableau`] on the state and `cols`
/// variational columns (layout `lay`, δn in `dn`, δp in `dp`) of a classic segment
/// ([`rk_stages`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rk_step_body(
    p: &LoadedProblem,
    seg: &LSeg,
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
    let mut stage = ClassicStage {
        p,
        seg,
        mu,
        cols,
        lay,
        dn,
        dp,
        sc,
    };
    rk_stages(used, h, y, ytmp, k, &mut stage);
}

/// The right-hand side of one stage, for [`rk_stages`] (a trait rather than a closure: a
/// closure is compiled apart from the AVX2 copy of the step that calls it, and without its
/// instructions).
pub(crate) trait StageRhs {
    /// Stage `i`'s derivative `dy` at `y`, with `weight` = h b_i its weight in the step's
    /// final sum (for the columns' δp).
    fn eval(&mut self, i: usize, weight: f64, y: &[f64], dy: &mut [f64]);
}

/// [`rhs`] on a classic segment, as a [`StageRhs`].
struct ClassicStage<'a> {
    p: &'a LoadedProblem,
    seg: &'a LSeg,
    mu: f64,
    cols: usize,
    lay: Cols,
    dn: &'a [f64],
    dp: &'a mut [f64],
    sc: &'a mut [(f64, f64)],
}

impl StageRhs for ClassicStage<'_> {
    #[inline(always)]
    fn eval(&mut self, _i: usize, weight: f64, y: &[f64], dy: &mut [f64]) {
        let by = (self.dn, &mut *self.dp, weight);
        rhs(
            self.p, self.seg, self.mu, self.cols, self.lay, by, y, dy, self.sc,
        );
    }
}

/// The stages and final sum of one step over the first `used` values of `y`, the stages'
/// right-hand side from `stage`: every stage's sum is one pass over the values
/// ([`combine`]); the columns' δp, which no stage reads, is summed by `stage` from the
/// stages' δt with the weights of the step's final sum.
#[inline(always)]
pub(crate) fn rk_stages<S: StageRhs>(
    used: usize,
    h: f64,
    y: &mut [f64],
    ytmp: &mut [f64],
    k: &mut [f64],
    stage: &mut S,
) {
    let len = padded(used);
    let (rows, lens) = &SPARSE_A;
    let (brow, blen) = &SPARSE_B;
    let mut weight = [0.0; STAGES];
    for &(i, b) in &brow[..*blen] {
        weight[i] = h * b;
    }
    stage.eval(0, weight[0], &y[..used], &mut k[..used]);
    for i in 1..STAGES {
        let (done, rest) = k.split_at_mut(i * len);
        let yt = &mut ytmp[..len];
        combine_any(yt, &y[..len], done, len, &rows[i][..lens[i]], h);
        stage.eval(i, weight[i], &yt[..used], &mut rest[..used]);
    }
    ytmp[..len].copy_from_slice(&y[..len]);
    combine_any(&mut y[..len], &ytmp[..len], k, len, &brow[..*blen], h);
}

/// One Runge–Kutta step of the state alone on segment `si` from `t` beyond its lower end
/// (dense evaluation of a solution).
pub(crate) fn state_step(p: &LoadedProblem, si: usize, t: f64, h: f64, y: &mut [f64]) {
    let d = p.dim();
    let len = padded(d);
    let mut yp = vec![0.0; len];
    yp[..d].copy_from_slice(&y[..d]);
    let mut ytmp = vec![0.0; len];
    let mut k = vec![0.0; STAGES * len];
    let mut sc = vec![(0.0, 0.0); 2 * p.n()];
    let lay = Cols {
        n: p.n(),
        positions: false,
    };
    let seg = &p.segs[si];
    let dpn = (&[][..], &mut [][..]);
    match seg.general {
        None => rk_step(
            p, seg, 1.0, 0, lay, dpn, h, &mut yp, &mut ytmp, &mut k, &mut sc,
        ),
        Some(gi) => {
            let at = GeneralStep {
                gi,
                t,
                forcing: &[],
            };
            general::rk_step(
                p, seg, at, 1.0, 0, lay, dpn, h, &mut yp, &mut ytmp, &mut k, &mut sc,
            )
        }
    }
    y[..d].copy_from_slice(&yp[..d]);
}

/// The state at s = 0 from scaled unknowns `x` (see [`LoadedProblem::unknowns`]).
pub(crate) fn base_state(p: &LoadedProblem, x: &[f64], y: &mut [f64]) {
    let n = p.n();
    let b = &p.base;
    y[..p.dim()].fill(0.0);
    y[BF] = 1.0;
    y[BF + 4] = 1.0;
    y[BF + 8] = 1.0;
    if x.len() < 5 + n {
        return;
    }
    for r in 0..3 {
        y[NF + r] = x[r] / p.scale_f;
    }
    y[MM] = x[3] / p.scale_m;
    y[MM + 1] = x[4] / p.scale_m;
    let mut mz = 0.0;
    for j in 0..n {
        let w = x[5 + j] / p.scale_w;
        y[PSI + n + j] = w;
        y[PSI + j] = b.target[j] + b.held[j] * w + b.held_twist[j];
        mz += b.tors[j] * w;
    }
    y[MM + 2] = mz;
}

/// The variational seed of unknown `c`: ∂y(0)/∂x_c.
pub(crate) fn seed(p: &LoadedProblem, c: usize, v: &mut [f64]) {
    let n = p.n();
    v.fill(0.0);
    match c {
        0..=2 => v[NF + c] = 1.0 / p.scale_f,
        3 | 4 => v[MM + c - 3] = 1.0 / p.scale_m,
        _ => {
            let j = c - 5;
            v[PSI + n + j] = 1.0 / p.scale_w;
            v[PSI + j] = p.base.held[j] / p.scale_w;
            v[MM + 2] = p.base.tors[j] / p.scale_w;
        }
    }
}

/// Hook called at every segment boundary s1 (after segment `si`, before the next one's
/// point-force jump), with the state and variational columns; used for moving break points.
pub(crate) type Boundary<'a> = &'a mut dyn FnMut(usize, &mut Workspace);

/// What one shooting pass integrates besides the state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pass<'a> {
    /// The grid.
    pub grid: Grid,
    /// Integrate the unknowns' variational columns.
    pub jacobian: bool,
    /// Further columns, seeded with these values (each `dim` values).
    pub extra: &'a [Vec<f64>],
    /// Record the nodes of the solution.
    pub record: bool,
    /// Record the Jacobi test's determinant at every node (needs `jacobian`).
    pub cuts: bool,
    /// Integrate δp in the columns (the tip position's derivative).
    pub positions: bool,
    /// With `jacobian`: the leading unknowns held fixed, without a column (the base force
    /// n(0), known in closed form under dead loads, for Newton's method).
    pub fixed: usize,
    /// The last this many `extra` columns (seeded zero) wait, not integrated, until the
    /// boundary hook starts them ([`Workspace::start`]) as it adds a jump to them, or a
    /// segment on which their tube's precurvature varies (`slides`) begins.
    pub waiting: usize,
    /// Per tube of the robot, the column of its extension (`usize::MAX` for none), which a profile's varying precurvature forces on
    /// general segments ([`super::general`]); empty for no such columns.
    pub slides: &'a [usize],
}

/// Integrates from s = 0 to L as `pass` says.
pub(crate) fn shoot(
    p: &LoadedProblem,
    x: &[f64],
    mu: f64,
    pass: Pass<'_>,
    ws: &mut Workspace,
    mut boundary: Option<Boundary<'_>>,
) {
    let d = p.dim();
    let n = p.n();
    let cols = prepare(p, x, &pass, ws);
    let cuts = pass.cuts && pass.jacobian;
    let mut dtmp = vec![0.0; d];
    let cw = ws.lay.w();
    let mut forcing = Vec::new();
    for (si, seg) in p.segs.iter().enumerate() {
        for r in 0..3 {
            ws.y[NF + r] -= mu * seg.jump[r];
        }
        let steps = match pass.grid {
            Grid::Fine => seg.steps,
            Grid::Coarse => seg.coarse_steps,
            Grid::Refined(k) => seg.steps * k.max(1),
        };
        let h = (seg.s1 - seg.s0) / steps as f64;
        if pass.record {
            push_node(ws, d, seg.s0, si);
        }
        if cuts && si == 0 {
            push_cut(p, ws, seg.np, seg.s0);
        }
        forcing_on(p, seg, pass.slides, ws, &mut forcing);
        for step in 0..steps {
            integrate_step(p, seg, mu, h, step, &forcing, ws);
            let s = if step + 1 == steps {
                seg.s1
            } else {
                seg.s0 + h * (step + 1) as f64
            };
            if pass.record {
                push_node(ws, d, s, si);
            }
            if cuts {
                push_cut(p, ws, seg.np, s);
            }
        }
        let np_next = p.segs.get(si + 1).map_or(0, |s| s.np);
        if np_next < seg.np {
            rhs_state(
                p,
                seg,
                seg.s1 - seg.s0,
                mu,
                &ws.y[..d],
                &mut dtmp,
                &mut ws.sc,
            );
        }
        for j in np_next..seg.np {
            ws.ends[j * (cols + 1)] = ws.y[PSI + n + j];
            for c in 0..ws.active {
                ws.ends[j * (cols + 1) + c + 1] = ws.col_value(c, cw + j);
            }
            ws.end_rates[j] = dtmp[PSI + n + j];
        }
        if let Some(hook) = boundary.as_mut() {
            hook(si, ws);
        }
    }
}

/// Sizes and clears the workspace for `pass` and sets the state at s = 0 and the columns'
/// seeds; returns the number of columns.
fn prepare(p: &LoadedProblem, x: &[f64], pass: &Pass<'_>, ws: &mut Workspace) -> usize {
    let d = p.dim();
    let n = p.n();
    let fixed = pass.fixed.min(p.unknowns());
    let unk = if pass.jacobian {
        p.unknowns() - fixed
    } else {
        0
    };
    let extra = pass.extra;
    let cols = unk + extra.len();
    let positions = pass.positions;
    let lay = Cols { n, positions };
    ws.cols = cols;
    ws.lay = lay;
    ws.d = d;
    let len = padded(d + lay.block_values(cols));
    // δn and δp of the zero columns padding the last block too.
    let lanes = cols.div_ceil(LANES) * LANES;
    ws.y.clear();
    ws.y.resize(len, 0.0);
    ws.dn.clear();
    ws.dn.resize(3 * lanes, 0.0);
    ws.dp.clear();
    ws.dp.resize(if positions { 3 * lanes } else { 0 }, 0.0);
    ws.active = cols - pass.waiting.min(extra.len());
    // Scratch, only grown: what an earlier pass left there is overwritten before it is read,
    // but for the stage vectors' padding (values `used..len`), which the stage sums combine
    // into padding only, never read (and `Workspace::start` zeroes where columns begin).
    grow(&mut ws.ytmp, len);
    grow(&mut ws.k, STAGES * len);
    ws.sc.resize(2 * n, (0.0, 0.0));
    ws.ends.clear();
    ws.ends.resize(n * (cols + 1), 0.0);
    ws.end_rates.clear();
    ws.end_rates.resize(n, 0.0);
    ws.nodes.clear();
    ws.node_s.clear();
    ws.node_seg.clear();
    ws.cut_s.clear();
    ws.cut_det.clear();
    base_state(p, x, &mut ws.y);
    let mut dtmp = vec![0.0; d];
    for c in 0..unk {
        seed(p, fixed + c, &mut dtmp);
        ws.col_add(c, &dtmp, None);
    }
    for (e, v) in extra.iter().enumerate() {
        debug_assert!(
            unk + e < ws.active || v.iter().all(|&x| x == 0.0),
            "a waiting column must be seeded zero"
        );
        ws.col_add(unk + e, v, None);
    }
    cols
}

/// The forced columns of general segment `seg` (see [`Pass::slides`]) into `forcing`, each
/// with its tube's slope; starts them ([`Workspace::start`]).
fn forcing_on(
    p: &LoadedProblem,
    seg: &LSeg,
    slides: &[usize],
    ws: &mut Workspace,
    forcing: &mut Vec<(usize, Slope)>,
) {
    forcing.clear();
    let Some(gi) = seg.general.filter(|_| !slides.is_empty()) else {
        return;
    };
    for slope in &p.general[gi].slopes {
        let col = slides[slope.tube];
        if col != usize::MAX {
            ws.start(col);
            forcing.push((col, *slope));
        }
    }
}

/// Step `step` of length `h` on segment `seg`, classic or general.
fn integrate_step(
    p: &LoadedProblem,
    seg: &LSeg,
    mu: f64,
    h: f64,
    step: usize,
    forcing: &[(usize, Slope)],
    ws: &mut Workspace,
) {
    let Workspace {
        y,
        ytmp,
        k,
        sc,
        dn,
        dp,
        active,
        lay,
        ..
    } = ws;
    match seg.general {
        None => rk_step(p, seg, mu, *active, *lay, (dn, dp), h, y, ytmp, k, sc),
        Some(gi) => {
            let at = GeneralStep {
                gi,
                t: h * step as f64,
                forcing,
            };
            general::rk_step(p, seg, at, mu, *active, *lay, (dn, dp), h, y, ytmp, k, sc)
        }
    }
}

/// Lengthens `v` to at least `len` values (zeros), never shortens it.
fn grow(v: &mut Vec<f64>, len: usize) {
    if v.len() < len {
        v.resize(len, 0.0);
    }
}

fn push_cut(p: &LoadedProblem, ws: &mut Workspace, np: usize, s: f64) {
    let det = super::stability::cut_det(p, ws, np);
    ws.cut_s.push(s);
    ws.cut_det.push(det);
}

fn push_node(ws: &mut Workspace, d: usize, s: f64, si: usize) {
    let start = ws.nodes.len();
    ws.nodes.extend_from_slice(&ws.y[..d]);
    debug_assert_eq!(ws.nodes.len(), start + d);
    ws.node_s.push(s);
    ws.node_seg.push(si);
}

/// The tip frame B(L) and force/moment of a state.
pub(crate) fn tip_parts(y: &[f64]) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    (
        Matrix3::from_row_slice(&y[BF..BF + 9]),
        Vector3::from_row_slice(&y[NF..NF + 3]),
        Vector3::from_row_slice(&y[MM..MM + 3]),
    )
}

/// Scaled residuals r(x; μ) of the tip and tube-end conditions, and with `jac` their
/// derivative along the first `cols` variational columns (row-major `unknowns × cols`):
/// n(L) = μF, (Bᵀ(m(L) − μM))_xy = 0, w_c(L) = μ M·t/G_cJ_c for the tube carrying the tip,
/// w_j(e_j) = 0 for the others.
pub(crate) fn residual(
    p: &LoadedProblem,
    ws: &Workspace,
    mu: f64,
    r: &mut Vec<f64>,
    jac: Option<(&mut Vec<f64>, usize)>,
) {
    let d = p.dim();
    let n = p.n();
    let cols_all = ws.cols;
    let (b, nf, m) = tip_parts(&ws.y[..d]);
    let f = p.tip_force * mu;
    let mt = p.tip_moment * mu;
    let q = b.transpose() * (m - mt);
    let t = b.column(2).into_owned();
    let tc = p.tip_carrier;
    r.clear();
    for i in 0..3 {
        r.push((nf[i] - f[i]) * p.scale_f);
    }
    r.push(q[0] * p.scale_m);
    r.push(q[1] * p.scale_m);
    for j in 0..n {
        let mut w = ws.ends[j * (cols_all + 1)];
        if j == tc {
            w -= mt.dot(&t) / p.base.tors[j];
        }
        r.push(w * p.scale_w);
    }
    if let Some((jac, cols)) = jac {
        jac.clear();
        jac.resize((5 + n) * cols, 0.0);
        for c in 0..cols {
            let (db, dn, dm) = ws.col_parts(c);
            let dq = db.transpose() * (m - mt) + b.transpose() * dm;
            for (i, dni) in dn.iter().enumerate() {
                jac[i * cols + c] = dni * p.scale_f;
            }
            jac[3 * cols + c] = dq[0] * p.scale_m;
            jac[4 * cols + c] = dq[1] * p.scale_m;
            for j in 0..n {
                let mut dw = ws.ends[j * (cols_all + 1) + c + 1];
                if j == tc {
                    dw -= mt.dot(&db.column(2).into_owned()) / p.base.tors[j];
                }
                jac[(5 + j) * cols + c] = dw * p.scale_w;
            }
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use nalgebra::Vector3;

    use crate::mechanics::loaded::sensitivity::tests::{general_configuration, general_robot};
    use crate::mechanics::loaded::LoadedSolver;
    use crate::model::Loads;
    use crate::numerics::simd::both_paths;
    use crate::test_problems::{
        five_tubes, heavy_nitinol_three, pair_tip_load, paper_configuration, paper_pair,
    };
    use crate::{Configuration, Robot, SolverOptions};

    /// Tip pose, base force and both matrices, as bits.
    fn bits(robot: &Robot, config: &Configuration, loads: &Loads) -> Vec<u64> {
        let mut solver = LoadedSolver::new(SolverOptions::default(), loads.clone()).unwrap();
        let sol = solver.solve(robot, config).unwrap();
        let sens = solver.sensitivity(&sol).unwrap();
        let mid = sol.position(0.5 * sol.length());
        sol.tip_position()
            .iter()
            .chain(sol.tip_rotation().iter())
            .chain(sol.base_force().iter())
            .chain(mid.iter())
            .chain(sens.tip_compliance.iter())
            .chain(sens.actuation_jacobian.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    #[test]
    fn avx2_changes_no_bit() {
        let (heavy, config, gravity) = heavy_nitinol_three();
        // Five tubes: the columns' code for a count not known at compile time.
        let (five, five_config) = five_tubes();
        let lateral = Loads {
            tip_force: Vector3::new(-0.2, 0.1, 0.05),
            distributed_force: Vector3::new(0.3, 0.0, -0.2),
            ..Loads::default()
        };
        let cases = [
            (
                paper_pair(12.0),
                paper_configuration(0.1, 160f64.to_radians()),
                pair_tip_load(),
            ),
            (heavy, config, gravity),
            (five, five_config, lateral.clone()),
            (general_robot(), general_configuration(), lateral),
        ];
        for (robot, config, loads) in &cases {
            let (plain, wide) = both_paths(|| bits(robot, config, loads));
            assert_eq!(plain, wide);
        }
    }
}
