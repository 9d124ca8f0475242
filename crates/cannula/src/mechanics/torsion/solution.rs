//! A solved configuration: the robot's shape and the tubes' torsion, dense in arc length.

use crate::geometry::hermite::{septic_coefficients, septic_eval};
use crate::geometry::{sample_arc_length, Backbone};
use nalgebra::{Matrix3, Rotation3, Vector3};

use super::problem::Problem;
use super::shooting::{node_stride, rk_step, Layout, Parts, Shot, Workspace};
use crate::mechanics::{Stability, Stats};
use crate::numerics::tableau::STAGES;
use std::sync::Arc;

/// One interval between two grid nodes, with the septic Hermite interpolant of p(s)
/// built from p and its first three derivatives at both nodes (eq. 1), as monomials in
/// t = (s − s0)/h.
#[derive(Debug, Clone)]
struct Interval {
    s0: f64,
    s1: f64,
    inv_h: f64,
    node: usize,
    seg: usize,
    /// `coef[power]` = [x, y, z, 0]: four lanes, so that Horner's scheme runs on all three
    /// coordinates at once.
    coef: [[f64; 4]; 8],
}

/// The equilibrium of one configuration.
///
/// Positions come from a septic Hermite interpolant on the integration grid (its error is
/// of the order of the integration error); frames, angles and twists at an arbitrary s from one
/// Runge–Kutta step of the same scheme from the grid node below s.
#[derive(Debug, Clone)]
pub struct Solution {
    problem: Arc<Problem>,
    /// Node states in increasing s: absolute ψ (n), m (n), B (9, row-major), p (3).
    nodes: Vec<f64>,
    node_s: Vec<f64>,
    intervals: Vec<Interval>,
    stats: Stats,
    stability: Stability,
}

impl Solution {
    pub(crate) fn new(problem: Arc<Problem>, ws: &Workspace, shot: &Shot, stats: Stats) -> Self {
        let stability = super::jacobi::stability(&problem, ws, shot);
        let n = problem.n();
        let stride = node_stride(n);
        let count = ws.node_s.len();
        let mut nodes = vec![0.0; stride * count];
        let mut node_s = vec![0.0; count];
        let mut node_seg = vec![0usize; count];
        // Reverse into increasing s.
        for i in 0..count {
            let src = count - 1 - i;
            nodes[i * stride..(i + 1) * stride]
                .copy_from_slice(&ws.nodes[src * stride..(src + 1) * stride]);
            node_s[i] = ws.node_s[src];
            node_seg[i] = ws.node_seg[src];
        }
        if n > 0 {
            // Common turn c restoring compact tube 0's input; 2π multiples per tube so that
            // every ψ_j(0) equals its input exactly where the input is ψ(0).
            let c = problem.target[0] - shot.phi[0];
            let shift: Vec<f64> = (0..n)
                .map(|j| {
                    let turns =
                        ((problem.target[j] - (shot.phi[j] + c)) / std::f64::consts::TAU).round();
                    c + std::f64::consts::TAU * turns
                })
                .collect();
            // The integrated frames leave SO(3) by the integration error (~1e-12 over a
            // solve); project each node back (Gram–Schmidt keeping the tangent).
            for i in 0..count {
                let node = &mut nodes[i * stride..(i + 1) * stride];
                let h = orthonormalize(&Matrix3::from_row_slice(&node[2 * n..2 * n + 9]));
                for r in 0..3 {
                    for col in 0..3 {
                        node[2 * n + 3 * r + col] = h[(r, col)];
                    }
                }
            }
            let h0 = Matrix3::from_row_slice(&nodes[2 * n..2 * n + 9]);
            let q0 = Vector3::from_row_slice(&nodes[2 * n + 9..2 * n + 12]);
            let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), c).into_inner();
            let left = rz * h0.transpose();
            for i in 0..count {
                let node = &mut nodes[i * stride..(i + 1) * stride];
                for j in 0..n {
                    node[j] += shift[j];
                }
                let h = Matrix3::from_row_slice(&node[2 * n..2 * n + 9]);
                let q = Vector3::from_row_slice(&node[2 * n + 9..2 * n + 12]);
                let b = left * h * rz.transpose();
                let pos = left * (q - q0);
                for r in 0..3 {
                    for col in 0..3 {
                        node[2 * n + 3 * r + col] = b[(r, col)];
                    }
                    node[2 * n + 9 + r] = pos[r];
                }
            }
        }
        let mut sol = Solution {
            problem,
            nodes,
            node_s,
            intervals: Vec::new(),
            stats,
            stability,
        };
        sol.build_intervals(&node_seg);
        sol
    }

    fn build_intervals(&mut self, node_seg: &[usize]) {
        let n = self.problem.n();
        let stride = node_stride(n);
        let deriv = |i: usize| -> [Vector3<f64>; 4] {
            let node = &self.nodes[i * stride..(i + 1) * stride];
            let si = node_seg[i];
            let seg = &self.problem.segments[si];
            let (sx, sy, dsx, dsy) = bending_moment(&self.problem, si, node, self.node_s[i]);
            let (ux, uy) = (sx / seg.ei, sy / seg.ei);
            let (dux, duy) = (dsx / seg.ei, dsy / seg.ei);
            let b = Matrix3::from_row_slice(&node[2 * n..2 * n + 9]);
            let p = Vector3::from_row_slice(&node[2 * n + 9..2 * n + 12]);
            // Eq. 1 in the Bishop frame, u = (S_x, S_y, 0)/EI:
            // p' = B e₃, p'' = B (u × e₃), p''' = B (u × (u × e₃) + u' × e₃).
            let d1 = b.column(2).into_owned();
            let d2 = b * Vector3::new(uy, -ux, 0.0);
            let d3 = b * Vector3::new(duy, -dux, -(ux * ux + uy * uy));
            [p, d1, d2, d3]
        };
        let mut intervals = Vec::with_capacity(self.node_s.len());
        for i in 0..self.node_s.len().saturating_sub(1) {
            if node_seg[i] != node_seg[i + 1] {
                continue;
            }
            let (s0, s1) = (self.node_s[i], self.node_s[i + 1]);
            let h = s1 - s0;
            let [p0, v0, a0, j0] = deriv(i);
            let [p1, v1, a1, j1] = deriv(i + 1);
            let coef = septic_coefficients(h, &[p0, v0, a0, j0], &[p1, v1, a1, j1]);
            intervals.push(Interval {
                s0,
                s1,
                inv_h: 1.0 / h,
                node: i,
                seg: node_seg[i],
                coef,
            });
        }
        self.intervals = intervals;
    }

    /// The robot's length L (m).
    pub fn length(&self) -> f64 {
        self.problem.length
    }

    /// Number of tubes of the robot (present or not).
    pub fn tube_count(&self) -> usize {
        self.problem.n_tubes
    }

    /// The boundary value problem this solves.
    pub(crate) fn problem(&self) -> &Arc<Problem> {
        &self.problem
    }

    /// Solver statistics.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    pub(crate) fn set_stats(&mut self, stats: Stats) {
        self.stats = stats;
    }

    /// Each tube's rotation input of the kind the configuration uses: ψ_i(0) for `rotation`,
    /// α_i = ψ_i(0) − d_i m_i(0) − ∫τ_i over the held part for `actuator_rotation`
    /// (docs/json-output.md); `None` for a retracted tube.
    pub fn input_rotations(&self) -> Vec<Option<f64>> {
        let p = &self.problem;
        let n = p.n();
        let mut out = vec![None; p.n_tubes];
        if let Some((y, _)) = self.torsion_state(0.0) {
            for (tube, slot) in out.iter_mut().enumerate() {
                if let Some((j, offset)) = p.tube_body[tube] {
                    *slot = Some(y[j] + offset - p.held[j] * y[n + j] - p.held_twist[j]);
                }
            }
        }
        out
    }

    /// The Jacobi test of this equilibrium (docs/stability.md): stable or not, its conjugate
    /// points and the stability measure.
    pub fn stability(&self) -> &Stability {
        &self.stability
    }

    /// The elastic energy (J): Σ_j ∫ ½G_jJ_j(u_jz − u_jz*)² + ½E_jI_j|u_xy − u_jxy*|² ds over
    /// the robot, which with the bending of eq. 9 is
    /// ∫ Σ_j ½G_jJ_j m_j² + Σ_j ½E_jI_jκ_j² − |Σ_j E_jI_jκ_j e^{iψ_j}|²/(2EI) ds, plus
    /// Σ_j ½G_jJ_j d_j m_j(0)² in the held transmissions under `actuator_rotation`.
    /// Gauss–Legendre (4 points) on every integration step.
    pub fn elastic_energy(&self) -> f64 {
        const X: [f64; 4] = [
            0.069_431_844_202_973_71,
            0.330_009_478_207_571_9,
            0.669_990_521_792_428_1,
            0.930_568_155_797_026_3,
        ];
        const W: [f64; 4] = [
            0.173_927_422_568_726_9,
            0.326_072_577_431_273_1,
            0.326_072_577_431_273_1,
            0.173_927_422_568_726_9,
        ];
        let p = &self.problem;
        let n = p.n();
        let density = |s: f64| -> f64 {
            let Some((y, si)) = self.torsion_state(s) else {
                return 0.0;
            };
            let seg = &p.segments[si];
            if seg.general.is_some() {
                return general_energy(p, si, &y, s);
            }
            let k = &p.seg_k[si * n..(si + 1) * n];
            let (mut e, mut sx, mut sy) = (0.0, 0.0, 0.0);
            for j in 0..seg.np {
                e += 0.5 * p.tors[j] * y[n + j] * y[n + j] + 0.5 * k[j] * k[j] / p.bend[j];
                sx += k[j] * y[j].cos();
                sy += k[j] * y[j].sin();
            }
            e - (sx * sx + sy * sy) / (2.0 * seg.ei)
        };
        let mut total = 0.0;
        for iv in &self.intervals {
            let h = iv.s1 - iv.s0;
            for (x, w) in X.iter().zip(W) {
                total += w * h * density(iv.s0 + x * h);
            }
        }
        if let Some((y, _)) = self.torsion_state(0.0) {
            for j in 0..n {
                total += 0.5 * p.tors[j] * p.held[j] * y[n + j] * y[n + j];
            }
        }
        total
    }

    fn interval(&self, s: f64) -> Option<&Interval> {
        if self.intervals.is_empty() {
            return None;
        }
        let i = self
            .intervals
            .partition_point(|iv| iv.s1 < s)
            .min(self.intervals.len() - 1);
        Some(&self.intervals[i])
    }

    /// Backbone position p(s) (m), eq. 1; `s` is clamped to [0, L].
    pub fn position(&self, s: f64) -> Vector3<f64> {
        match self.interval(s) {
            Some(iv) => eval(iv, s.clamp(0.0, self.problem.length)),
            None => Vector3::zeros(),
        }
    }

    /// Positions at `count` evenly spaced arc lengths from 0 to L, ends included, appended
    /// to `out` (cleared first). Faster than calling [`Solution::position`] in a loop.
    pub fn sample_positions_into(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        let l = self.problem.length;
        if self.intervals.is_empty() {
            out.resize(count, Vector3::zeros());
            return;
        }
        let last = self.intervals.len() - 1;
        out.reserve(count);
        if count == 1 {
            out.push(eval(&self.intervals[0], 0.0));
            return;
        }
        let step = l / (count - 1) as f64;
        let mut k = 0;
        for (i, iv) in self.intervals.iter().enumerate() {
            // The samples s_k = k·step ≤ s1 (all but the end point for the last interval).
            let end = if i == last {
                count - 1
            } else {
                let mut end = k;
                while end < count - 1 && step * end as f64 <= iv.s1 {
                    end += 1;
                }
                end
            };
            out.extend((k..end).map(|m| eval(iv, step * m as f64)));
            debug_assert!(
                k == end || step * (end - 1) as f64 == sample_arc_length(l, end - 1, count)
            );
            k = end;
        }
        out.push(eval(&self.intervals[last], l));
    }

    /// `count` evenly spaced samples of the backbone from 0 to L, ends included.
    pub fn sample(&self, count: usize) -> Backbone {
        Backbone::of(self, count)
    }

    /// Full state at s: (absolute ψ and m per compact tube, B, p, segment index).
    fn state(&self, s: f64) -> Option<State> {
        let (y, iv) = self.integrate_to(s, true)?;
        let lay = Layout::new(self.problem.n());
        let b = Matrix3::from_row_slice(&y[lay.kin()..lay.kin() + 9]);
        let p = Vector3::from_row_slice(&y[lay.kin() + 9..lay.kin() + 12]);
        let y = y[lay.psi()..lay.var()].to_vec();
        Some((y, b, p, iv.seg))
    }

    /// ψ and m per compact tube at s, and the segment index: [`Solution::state`] without the
    /// kinematics, which ψ and m do not depend on (the same values, bit for bit, at a quarter
    /// of the cost for two tubes).
    fn torsion_state(&self, s: f64) -> Option<(Vec<f64>, usize)> {
        let (mut y, iv) = self.integrate_to(s, false)?;
        let lay = Layout::new(self.problem.n());
        y.truncate(lay.var());
        y.drain(..lay.psi());
        Some((y, iv.seg))
    }

    /// The state vector (kinematics, ψ, m) at s: one Runge–Kutta step from the node that
    /// starts s's interval, with the kinematics only if `kinematics`.
    fn integrate_to(&self, s: f64, kinematics: bool) -> Option<(Vec<f64>, &Interval)> {
        let iv = self.interval(s)?;
        let n = self.problem.n();
        let stride = node_stride(n);
        let lay = Layout::new(n);
        let d = lay.dim();
        let node = &self.nodes[iv.node * stride..(iv.node + 1) * stride];
        let mut y = vec![0.0; d];
        let p0 = lay.psi();
        y[p0..p0 + 2 * n].copy_from_slice(&node[..2 * n]);
        y[lay.kin()..lay.kin() + 12].copy_from_slice(&node[2 * n..2 * n + 12]);
        let h = s.clamp(0.0, self.problem.length) - iv.s0;
        let s0 = iv.s0;
        if h != 0.0 {
            let mut ytmp = vec![0.0; d];
            let mut k = vec![0.0; STAGES * d];
            let mut sc = vec![(0.0, 0.0); n];
            let parts = Parts {
                variational: false,
                kinematics,
            };
            rk_step(
                &self.problem,
                lay,
                iv.seg,
                s0,
                1.0,
                parts,
                h,
                &mut y,
                &mut ytmp,
                &mut k,
                &mut sc,
            );
        }
        Some((y, iv))
    }

    /// Backbone frame R(s): the material frame of the innermost tube present at s, with R e₃
    /// the tangent (eq. 1), as integrated (orthonormal to about 1e-13); `s` is clamped to [0, L].
    pub fn frame(&self, s: f64) -> Matrix3<f64> {
        match self.state(s) {
            Some((y, b, _, si)) => {
                let seg = &self.problem.segments[si];
                let angle = y[seg.frame] + seg.frame_offset;
                b * Rotation3::from_axis_angle(&Vector3::z_axis(), angle).into_inner()
            }
            // No tube is present (every extension ≤ 0): the frame at the base is the identity.
            None => Matrix3::identity(),
        }
    }

    /// Position and frame at s.
    pub fn pose(&self, s: f64) -> (Vector3<f64>, Matrix3<f64>) {
        (self.position(s), self.frame(s))
    }

    /// Compact body of tube `tube` and the tube's offset in it, if the tube is present at s.
    fn compact(&self, tube: usize, s: f64) -> Option<(usize, f64)> {
        let (j, offset) = self.problem.tube_body.get(tube).copied().flatten()?;
        (s >= 0.0 && s <= self.problem.tube_ext[tube]).then_some((j, offset))
    }

    /// ψ_i(s) of tube `tube` (0-based, innermost first), or `None` where it is not present.
    pub fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        let (j, offset) = self.compact(tube, s)?;
        self.torsion_state(s).map(|(y, _)| y[j] + offset)
    }

    /// ψ_i(s) of every tube (`None` where a tube is not present), from one evaluation of the
    /// state: cheaper than calling [`Solution::psi`] per tube.
    pub fn psi_all(&self, s: f64) -> Vec<Option<f64>> {
        let mut out = vec![None; self.problem.n_tubes];
        if let Some((y, _)) = self.torsion_state(s) {
            for (tube, slot) in out.iter_mut().enumerate() {
                if let Some((j, offset)) = self.compact(tube, s) {
                    *slot = Some(y[j] + offset);
                }
            }
        }
        out
    }

    /// u_iz(s) = m_i + τ_i(s) of tube `tube`, or `None` where it is not present.
    pub fn twist(&self, tube: usize, s: f64) -> Option<f64> {
        let (j, _) = self.compact(tube, s)?;
        let n = self.problem.n();
        let (y, si) = self.torsion_state(s)?;
        Some(self.problem.body_twist(si, j, y[n + j], s))
    }

    /// Torsional strain u_iz − u_iz* of tube `tube` at s (the torsional moment over G_iJ_i).
    pub fn torsional_strain(&self, tube: usize, s: f64) -> Option<f64> {
        let (j, _) = self.compact(tube, s)?;
        let p = &self.problem;
        let n = p.n();
        let (y, si) = self.torsion_state(s)?;
        Some(match p.segments[si].general {
            None => y[n + j],
            Some(_) => p.body_twist(si, j, y[n + j], s) - p.tube_torsion(si, tube, s),
        })
    }

    /// Tip position p(L).
    pub fn tip_position(&self) -> Vector3<f64> {
        self.position(self.problem.length)
    }

    /// Tip frame R(L).
    pub fn tip_rotation(&self) -> Matrix3<f64> {
        self.frame(self.problem.length)
    }

    /// `base_twist`: u_iz(0) per tube; `None` for a tube not present at s = 0 (e_i ≤ 0).
    pub fn base_twist(&self) -> Vec<Option<f64>> {
        (0..self.problem.n_tubes)
            .map(|i| self.twist(i, 0.0))
            .collect()
    }

    /// ψ_i at each tube's own tip (absolute), `None` for tubes not present; a warm start.
    pub fn tip_angles(&self) -> Vec<Option<f64>> {
        let p = &self.problem;
        (0..p.n_tubes)
            .map(|tube| {
                let (j, offset) = p.tube_body[tube]?;
                self.torsion_state(p.tube_ext[tube])
                    .map(|(y, _)| y[j] + offset)
            })
            .collect()
    }

    /// The extension of each tube in this configuration (0 for a retracted tube).
    pub fn extensions(&self) -> Vec<f64> {
        let p = &self.problem;
        (0..p.n_tubes)
            .map(|i| match p.tube_body[i] {
                Some(_) => p.tube_ext[i],
                None => 0.0,
            })
            .collect()
    }
}

/// The Bishop-frame precurvature moment S = Σ_j e^{iψ_j} K_j and its derivative dS/ds at a
/// node (state `node`, arc length `s`) on segment `si`: (S_x, S_y, dS_x/ds, dS_y/ds), with
/// ψ_j' the bodies' twist rates.
fn bending_moment(p: &Problem, si: usize, node: &[f64], s: f64) -> (f64, f64, f64, f64) {
    let n = p.n();
    let seg = &p.segments[si];
    let (mut sx, mut sy, mut dsx, mut dsy) = (0.0, 0.0, 0.0, 0.0);
    match seg.general {
        None => {
            let k = &p.seg_k[si * n..(si + 1) * n];
            let tau = &p.seg_tau[si * n..(si + 1) * n];
            for j in 0..seg.np {
                let (s, c) = node[j].sin_cos();
                let rate = node[n + j] + tau[j];
                sx += k[j] * c;
                sy += k[j] * s;
                dsx -= k[j] * s * rate;
                dsy += k[j] * c * rate;
            }
        }
        Some(gi) => {
            let g = &p.general[gi];
            let t = s - seg.s0;
            for j in 0..seg.np {
                let (sn, c) = node[j].sin_cos();
                let (kx, ky) = (g.kx[j] + t * g.dkx[j], g.ky[j] + t * g.dky[j]);
                let (a, b) = (c * kx - sn * ky, sn * kx + c * ky);
                let rate = g.ratio[j] * node[n + j] + (g.tau[j] + t * g.dtau[j]);
                sx += a;
                sy += b;
                // d(e^{iψ}K)/ds = i ψ' e^{iψ}K + e^{iψ} dK.
                dsx += -b * rate + (c * g.dkx[j] - sn * g.dky[j]);
                dsy += a * rate + (sn * g.dkx[j] + c * g.dky[j]);
            }
        }
    }
    (sx, sy, dsx, dsy)
}

/// The elastic energy density on a general segment at `s` with torsion state `y` (ψ, w per
/// body): Σ_m ½G_mJ_m(u_z,b − u*_mz)² + Σ_m ½E_mI_m|u*_m,xy|² − |S|²/(2EI).
fn general_energy(p: &Problem, si: usize, y: &[f64], s: f64) -> f64 {
    let n = p.n();
    let seg = &p.segments[si];
    let Some(gi) = seg.general else {
        return 0.0;
    };
    let g = &p.general[gi];
    let t = s - seg.s0;
    let mut e = 0.0;
    for m in &g.members {
        let u = m.u + m.du * t;
        let uz = p.body_twist(si, m.body, y[n + m.body], s);
        e += 0.5 * m.gj * (uz - u.z) * (uz - u.z) + 0.5 * m.ei * (u.x * u.x + u.y * u.y);
    }
    let (mut sx, mut sy) = (0.0, 0.0);
    for (j, psi) in y.iter().enumerate().take(seg.np) {
        let (sn, c) = psi.sin_cos();
        let (kx, ky) = (g.kx[j] + t * g.dkx[j], g.ky[j] + t * g.dky[j]);
        sx += c * kx - sn * ky;
        sy += sn * kx + c * ky;
    }
    e - (sx * sx + sy * sy) / (2.0 * seg.ei)
}

/// The rotation nearest `m` in the Gram–Schmidt sense, keeping the direction of column 3.
fn orthonormalize(m: &Matrix3<f64>) -> Matrix3<f64> {
    let z = m.column(2).normalize();
    let x0 = m.column(0);
    let x = (x0 - z * z.dot(&x0)).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

/// Absolute ψ and m per compact tube, Bishop frame B, position p, segment index.
type State = (Vec<f64>, Matrix3<f64>, Vector3<f64>, usize);

#[inline(always)]
fn eval(iv: &Interval, s: f64) -> Vector3<f64> {
    septic_eval(&iv.coef, (s - iv.s0) * iv.inv_h)
}

impl crate::geometry::DenseCurve for Solution {
    fn length(&self) -> f64 {
        Solution::length(self)
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        Solution::position(self, s)
    }

    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        self.sample_positions_into(count, out);
    }

    /// The septic Hermite intervals `position` evaluates (t = (s − s0)/h, as there).
    fn polynomial_pieces(&self, out: &mut Vec<crate::geometry::PolynomialPiece>) -> bool {
        out.clear();
        out.extend(
            self.intervals
                .iter()
                .map(|iv| crate::geometry::PolynomialPiece {
                    s0: iv.s0,
                    s1: iv.s1,
                    coef: std::array::from_fn(|k| {
                        Vector3::new(iv.coef[k][0], iv.coef[k][1], iv.coef[k][2])
                    }),
                }),
        );
        !out.is_empty()
    }
}

impl crate::mechanics::Equilibrium for Solution {
    fn tube_count(&self) -> usize {
        Solution::tube_count(self)
    }

    fn frame(&self, s: f64) -> Matrix3<f64> {
        Solution::frame(self, s)
    }

    fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        Solution::psi(self, tube, s)
    }

    fn psi_all(&self, s: f64) -> Vec<Option<f64>> {
        Solution::psi_all(self, s)
    }

    fn stability(&self) -> Option<&Stability> {
        Some(&self.stability)
    }

    fn tip_angles(&self) -> Vec<Option<f64>> {
        Solution::tip_angles(self)
    }

    fn tip_position(&self) -> Vector3<f64> {
        Solution::tip_position(self)
    }

    fn tip_rotation(&self) -> Matrix3<f64> {
        Solution::tip_rotation(self)
    }

    fn base_twist(&self) -> Vec<Option<f64>> {
        Solution::base_twist(self)
    }

    fn stats(&self) -> &crate::mechanics::Stats {
        Solution::stats(self)
    }
}
