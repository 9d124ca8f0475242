//! A solved loaded configuration: shape, frames, tube angles and internal loads, dense in s.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::problem::{LSeg, LoadedProblem, BF, MM, NF, P, PSI};
use super::shooting::{rhs_state, state_step};
use crate::geometry::hermite::{septic_coefficients, septic_eval};
use crate::geometry::Backbone;
use crate::mechanics::{Stability, Stats};
use std::sync::OnceLock;

/// Septic Hermite interpolant of p on one grid interval, as monomials in t = (s − s0)/h.
#[derive(Debug, Clone)]
struct Interval {
    s0: f64,
    s1: f64,
    inv_h: f64,
    node: usize,
    coef: [[f64; 4]; 8],
}

/// The equilibrium of one configuration under external loads.
///
/// Positions come from a septic Hermite interpolant built from p, p′, p″, p‴ at the grid
/// nodes (eq. 1 with the loaded curvature); frames, angles and internal loads at any s from
/// one Runge–Kutta step from the node below.
#[derive(Debug, Clone)]
pub struct LoadedSolution {
    pub(crate) problem: LoadedProblem,
    nodes: Vec<f64>,
    node_s: Vec<f64>,
    node_seg: Vec<usize>,
    intervals: Vec<Interval>,
    /// Scaled unknowns at the solution.
    pub(crate) x: Vec<f64>,
    stats: Stats,
    /// The Jacobi test, run when first asked for ([`LoadedSolution::stability`]).
    stability: OnceLock<Stability>,
}

impl LoadedSolution {
    pub(crate) fn new(
        problem: LoadedProblem,
        nodes: Vec<f64>,
        node_s: Vec<f64>,
        node_seg: Vec<usize>,
        x: Vec<f64>,
        stats: Stats,
    ) -> Self {
        let mut sol = LoadedSolution {
            problem,
            nodes,
            node_s,
            node_seg,
            intervals: Vec::new(),
            x,
            stats,
            stability: OnceLock::new(),
        };
        sol.build_intervals();
        sol
    }

    /// p, p′, p″, p‴ at node i: p′ = B e₃, p″ = B (u × e₃), p‴ = B (u × (u × e₃) + u′ × e₃),
    /// u′ = (b′ + S′)/EI with b = Bᵀm, b′ = −u × b + (v_y, −v_x, 0), v = Bᵀn.
    fn derivatives(&self, i: usize) -> [Vector3<f64>; 4] {
        let p = &self.problem;
        let d = p.dim();
        let n = p.n();
        let y = &self.nodes[i * d..(i + 1) * d];
        let seg = &p.segs[self.node_seg[i]];
        let mut dy = vec![0.0; d];
        let mut sc = vec![(0.0, 0.0); 2 * n];
        let t = self.node_s[i] - seg.s0;
        let [ux, uy] = rhs_state(p, seg, t, 1.0, y, &mut dy, &mut sc).u;
        let [dsx, dsy] = moment_rate(p, seg, &dy, &sc);
        let b = Matrix3::from_row_slice(&y[BF..BF + 9]);
        let bm = b.transpose() * Vector3::from_row_slice(&y[MM..MM + 3]);
        let v = b.transpose() * Vector3::from_row_slice(&y[NF..NF + 3]);
        let dbx = -uy * bm[2] + v[1];
        let dby = ux * bm[2] - v[0];
        let (dux, duy) = ((dbx + dsx) / seg.ei, (dby + dsy) / seg.ei);
        [
            Vector3::from_row_slice(&y[P..P + 3]),
            b.column(2).into_owned(),
            b * Vector3::new(uy, -ux, 0.0),
            b * Vector3::new(duy, -dux, -(ux * ux + uy * uy)),
        ]
    }

    fn build_intervals(&mut self) {
        let count = self.node_s.len();
        let mut intervals = Vec::with_capacity(count);
        // Each node's derivatives once (an inner node ends one interval and starts the next).
        let derivs: Vec<[Vector3<f64>; 4]> = (0..count).map(|i| self.derivatives(i)).collect();
        for i in 0..count.saturating_sub(1) {
            if self.node_seg[i] != self.node_seg[i + 1] {
                continue;
            }
            let (s0, s1) = (self.node_s[i], self.node_s[i + 1]);
            let h = s1 - s0;
            let coef = septic_coefficients(h, &derivs[i], &derivs[i + 1]);
            intervals.push(Interval {
                s0,
                s1,
                inv_h: 1.0 / h,
                node: i,
                coef,
            });
        }
        self.intervals = intervals;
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

    /// The robot's length L (m).
    pub fn length(&self) -> f64 {
        self.problem.base.length
    }

    /// Number of tubes of the robot (present or not).
    pub fn tube_count(&self) -> usize {
        self.problem.base.n_tubes
    }

    /// Solver statistics (`load_steps`: stages of the load continuation).
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The Jacobi test under the loads ([`super::stability`], docs/stability.md "Under
    /// loads"): one more integration with the variational columns the first time it is
    /// asked for, kept afterwards.
    pub fn stability(&self) -> &Stability {
        self.stability
            .get_or_init(|| super::stability::stability(self))
    }

    /// Backbone position p(s) (m), eq. 1; `s` clamped to [0, L].
    pub fn position(&self, s: f64) -> Vector3<f64> {
        match self.interval(s) {
            Some(iv) => {
                let t = (s.clamp(0.0, self.length()) - iv.s0) * iv.inv_h;
                septic_eval(&iv.coef, t)
            }
            None => Vector3::zeros(),
        }
    }

    /// `count` evenly spaced samples of the backbone from 0 to L, ends included.
    pub fn sample(&self, count: usize) -> Backbone {
        Backbone::of(self, count)
    }

    /// The full state at s (from the node below, one Runge–Kutta step) and its segment.
    fn state(&self, s: f64) -> Option<(Vec<f64>, usize)> {
        let iv = self.interval(s)?;
        let d = self.problem.dim();
        let mut y = self.nodes[iv.node * d..(iv.node + 1) * d].to_vec();
        let si = self.node_seg[iv.node];
        let h = s.clamp(0.0, self.length()) - iv.s0;
        if h != 0.0 {
            let t = iv.s0 - self.problem.segs[si].s0;
            state_step(&self.problem, si, t, h, &mut y);
        }
        Some((y, si))
    }

    /// Backbone frame R(s) = B(s) R_z(ψ_f(s)): the material frame of the innermost tube
    /// present at s (base frame).
    pub fn frame(&self, s: f64) -> Matrix3<f64> {
        match self.state(s) {
            Some((y, si)) => {
                let seg = &self.problem.segs[si];
                let offset = self.problem.base.segments[seg.tseg].frame_offset;
                let angle = with_offset(y[PSI + seg.frame], offset);
                Matrix3::from_row_slice(&y[BF..BF + 9])
                    * Rotation3::from_axis_angle(&Vector3::z_axis(), angle).into_inner()
            }
            None => Matrix3::identity(),
        }
    }

    /// Internal force n(s) (N, base frame).
    pub fn internal_force(&self, s: f64) -> Vector3<f64> {
        self.state(s).map_or(Vector3::zeros(), |(y, _)| {
            Vector3::from_row_slice(&y[NF..NF + 3])
        })
    }

    /// Internal moment m(s) (N·m, base frame).
    pub fn internal_moment(&self, s: f64) -> Vector3<f64> {
        self.state(s).map_or(Vector3::zeros(), |(y, _)| {
            Vector3::from_row_slice(&y[MM..MM + 3])
        })
    }

    /// `base_force`: n(0), what the robot transmits to its base (base frame).
    pub fn base_force(&self) -> Vector3<f64> {
        self.node(0, NF)
    }

    /// `base_moment`: m(0) (base frame).
    pub fn base_moment(&self) -> Vector3<f64> {
        self.node(0, MM)
    }

    fn node(&self, i: usize, at: usize) -> Vector3<f64> {
        let d = self.problem.dim();
        if self.nodes.len() < (i + 1) * d {
            return Vector3::zeros();
        }
        Vector3::from_row_slice(&self.nodes[i * d + at..i * d + at + 3])
    }

    /// Compact body of tube `tube` and the tube's offset in it, if the tube is present at s.
    fn compact(&self, tube: usize, s: f64) -> Option<(usize, f64)> {
        let b = &self.problem.base;
        let (j, offset) = b.tube_body.get(tube).copied().flatten()?;
        (s >= 0.0 && s <= b.tube_ext[tube]).then_some((j, offset))
    }

    /// ψ_i(s) of tube `tube` (its body's angle and key offset), `None` where it is absent.
    pub fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        let (j, offset) = self.compact(tube, s)?;
        self.state(s).map(|(y, _)| with_offset(y[PSI + j], offset))
    }

    /// Torsional strain u_iz − u_iz* of tube `tube` at s: its body's state on a classic
    /// segment, the body's twist rate less the tube's u*_z on a general one.
    pub fn torsional_strain(&self, tube: usize, s: f64) -> Option<f64> {
        let (j, _) = self.compact(tube, s)?;
        let p = &self.problem;
        let n = p.n();
        let (y, si) = self.state(s)?;
        let seg = &p.segs[si];
        let w = y[PSI + n + j];
        Some(match seg.general {
            None => w,
            Some(_) => {
                let s = s.clamp(0.0, self.length());
                p.base.body_twist(seg.tseg, j, w, s) - p.base.tube_torsion(seg.tseg, tube, s)
            }
        })
    }

    /// `base_twist`: u_iz(0) per tube (its body's, equal within a keyed chain), `None` for
    /// a tube not present at s = 0.
    pub fn base_twist(&self) -> Vec<Option<f64>> {
        let n = self.problem.n();
        (0..self.tube_count())
            .map(|i| {
                let (j, _) = self.compact(i, 0.0)?;
                let seg = self.problem.segs.first()?;
                let w = *self.nodes.get(PSI + n + j)?;
                Some(self.problem.base.body_twist(seg.tseg, j, w, 0.0))
            })
            .collect()
    }

    /// Tip position p(L).
    pub fn tip_position(&self) -> Vector3<f64> {
        self.position(self.length())
    }

    /// Tip frame R(L).
    pub fn tip_rotation(&self) -> Matrix3<f64> {
        self.frame(self.length())
    }

    /// ψ_i at each tube's own end, `None` for tubes not present.
    pub fn tip_angles(&self) -> Vec<Option<f64>> {
        let b = &self.problem.base;
        (0..self.tube_count())
            .map(|tube| {
                let (j, offset) = b.tube_body[tube]?;
                self.state(b.tube_ext[tube])
                    .map(|(y, _)| with_offset(y[PSI + j], offset))
            })
            .collect()
    }

    /// Physical base unknowns: n(0), (m_x, m_y)(0) and w_j(0) per tube (`None` if absent).
    pub(crate) fn base_unknowns(&self) -> (Vector3<f64>, [f64; 2], Vec<Option<f64>>) {
        let p = &self.problem;
        let mut w = vec![None; self.tube_count()];
        for (j, &tube) in p.base.active.iter().enumerate() {
            w[tube] = Some(self.x[5 + j] / p.scale_w);
        }
        if self.x.len() < 5 {
            return (Vector3::zeros(), [0.0; 2], w);
        }
        (
            Vector3::new(self.x[0], self.x[1], self.x[2]) / p.scale_f,
            [self.x[3] / p.scale_m, self.x[4] / p.scale_m],
            w,
        )
    }
}

/// A tube's angle from its body's: ψ_b + offset (ψ_b itself for offset 0, so that a tube
/// alone in its body has its body's angle to the bit).
fn with_offset(psi: f64, offset: f64) -> f64 {
    if offset == 0.0 {
        psi
    } else {
        psi + offset
    }
}

/// dS/ds at a state on `seg`, with the state's derivative `dy`
/// and the right-hand side's scratch `sc`: Σ_b d(e^{iψ_b} K_b)/ds = Σ_b (−b_b, a_b) ψ_b' +
/// e^{iψ_b} dK_b/ds (classic: Σ_j k_j (−sin ψ_j, cos ψ_j) ψ_j').
fn moment_rate(p: &LoadedProblem, seg: &LSeg, dy: &[f64], sc: &[(f64, f64)]) -> [f64; 2] {
    let n = p.n();
    let (mut dsx, mut dsy) = (0.0, 0.0);
    match seg.general {
        None => {
            let k = &p.base.seg_k[seg.tseg * n..(seg.tseg + 1) * n];
            for j in 0..seg.np {
                let (s, c) = sc[j];
                dsx -= k[j] * s * dy[PSI + j];
                dsy += k[j] * c * dy[PSI + j];
            }
        }
        Some(gi) => {
            let g = &p.base.general[gi];
            for j in 0..seg.np {
                let ((a, b), (s, c)) = (sc[j], sc[n + j]);
                let rate = dy[PSI + j];
                dsx += -b * rate + (c * g.dkx[j] - s * g.dky[j]);
                dsy += a * rate + (s * g.dkx[j] + c * g.dky[j]);
            }
        }
    }
    [dsx, dsy]
}

impl crate::geometry::DenseCurve for LoadedSolution {
    fn length(&self) -> f64 {
        LoadedSolution::length(self)
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        LoadedSolution::position(self, s)
    }
}

impl crate::mechanics::Equilibrium for LoadedSolution {
    fn tube_count(&self) -> usize {
        LoadedSolution::tube_count(self)
    }

    fn frame(&self, s: f64) -> Matrix3<f64> {
        LoadedSolution::frame(self, s)
    }

    fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        LoadedSolution::psi(self, tube, s)
    }

    fn tip_angles(&self) -> Vec<Option<f64>> {
        LoadedSolution::tip_angles(self)
    }

    fn tip_position(&self) -> Vector3<f64> {
        LoadedSolution::tip_position(self)
    }

    fn tip_rotation(&self) -> Matrix3<f64> {
        LoadedSolution::tip_rotation(self)
    }

    fn base_twist(&self) -> Vec<Option<f64>> {
        LoadedSolution::base_twist(self)
    }

    fn base_force(&self) -> Vector3<f64> {
        LoadedSolution::base_force(self)
    }

    fn base_moment(&self) -> Vector3<f64> {
        LoadedSolution::base_moment(self)
    }

    fn stats(&self) -> &Stats {
        LoadedSolution::stats(self)
    }

    fn stability(&self) -> Option<&Stability> {
        Some(LoadedSolution::stability(self))
    }
}
