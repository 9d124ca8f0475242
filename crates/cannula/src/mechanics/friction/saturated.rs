//! The saturated equilibria by shooting (docs/friction.md, section 5): with the friction at
//! the fraction σ of its bound one way at every contact — f = στ along every common length and
//! F = σμ_c C at every point where bending moments jump — eq. 7 has no stick–slip switch
//! left, only constant torques, and is as smooth as the frictionless problem. It is solved by
//! the torsion model's shooting, on that model's segments and steps, to that model's accuracy.
//!
//! On a segment, compact tube j's torsional strain obeys w_j′ = F_j(ψ) + d_j, the
//! frictionless coupling F_j plus the constant d_j = (f_below − f_above)/G_jJ_j (the inner
//! tube of a pair gets −f, the outer +f); at a point s_p it jumps,
//! w_a(s_p⁻) = w_a(s_p⁺) + F/G_aJ_a for the pair's inner tube a and w_b(s_p⁻) = w_b(s_p⁺) −
//! F/G_bJ_b for its outer tube b. With D_j the piecewise-linear function of those rates and
//! jumps that is 0 beyond the tube's tip, w̃_j = w_j − D_j obeys the frictionless equation
//! w̃_j′ = F_j(ψ), is continuous and 0 at the tip, and ψ_j′ = w̃_j + τ_j + D_j(s): a precurved
//! torsion linear in s on every segment, which the torsion model's general segments carry.
//! The transmission behind the base reads w_j(0⁻) = w̃_j(0) + D_j(0⁻), a constant shift of
//! its held twist. The couples C depend on the angles at the points: they are found by a fixed
//! point (one round without point friction).

use std::sync::Arc;

use nalgebra::Vector3;

use super::contacts::{adjacent_pairs, is_tiny, point_couple, Point, Side};
use super::grid::Precurvature;
use crate::mechanics::torsion::problem::{General, MemberTerm, Problem};
use crate::mechanics::torsion::{warm_start, Solution, Solver};
use crate::mechanics::{SolveError, Stats};
use crate::model::{Friction, Robot};

/// A saturated equilibrium solved by shooting: the torsion model's solution of the problem
/// with the friction torques added (see the module's text), and what the friction adds to it.
#[derive(Debug, Clone)]
pub struct SaturatedShape {
    /// The solution of the shifted problem: its angles, twist rates, frames and backbone are
    /// those of the saturated equilibrium.
    pub(crate) solution: Solution,
    /// The fraction of the bound, σ ∈ [−1, 1].
    pub(crate) sigma: f64,
    /// Per robot tube, the torque its actuator applies (N·m), −G_jJ_j w_j(0⁻).
    pub(crate) base_torque: Vec<Option<f64>>,
    /// What the held transmissions' energy gains at the true w_j(0⁻) over the shifted
    /// problem's w̃_j(0) (J): Σ ½G_jJ_j ℓ_j (w_j(0⁻)² − w̃_j(0)²), ℓ_j the held length.
    pub(crate) held_energy: f64,
}

impl SaturatedShape {
    /// The fraction σ of the bound the friction is at, one way at every contact.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Rounds of the fixed point on the point couples μ_c·C(ψ) (1 without point friction):
    /// the stats' `continuation_stages` + 1, as on the grid.
    pub fn rounds(&self) -> usize {
        self.solution.stats().continuation_stages + 1
    }

    /// The elastic energy (J) of eq. 7–9's strains, the held transmissions' at the true
    /// w_j(0⁻) (computed on each call).
    pub fn elastic_energy(&self) -> f64 {
        self.solution.elastic_energy() + self.held_energy
    }
}

/// The friction's terms on a problem: per segment and compact tube (`seg * n + j`) the
/// constant d_j added to w_j′, and per point (`k * n + j`, k = 0 at s = 0, k the start of
/// segment k, the last at s = L) the jump w_j(s_k⁻) − w_j(s_k⁺).
#[derive(Debug, Clone, PartialEq)]
struct Terms {
    rates: Vec<f64>,
    jumps: Vec<f64>,
}

/// The distributed rates d for the torque per length `f` = στ at every adjacent pair.
fn rates(p: &Problem, f: f64) -> Vec<f64> {
    let n = p.n();
    let mut d = vec![0.0; p.segments.len() * n];
    for (si, seg) in p.segments.iter().enumerate() {
        for (a, b) in adjacent_pairs(&p.active, seg.np) {
            d[si * n + a] -= f / p.tors[a];
            d[si * n + b] += f / p.tors[b];
        }
    }
    d
}

/// A point where bending moments jump, as the grid has it (`contacts::build`): its index k
/// in [`Terms::jumps`], arc length, sides, the tubes present there (`0..present`) and those
/// whose adjacent pairs exchange its couple (`0..pairs`: the segment below's; at s = 0 the
/// first segment's). A segment of rounding length is joined with the point below it.
struct JumpPoint {
    k: usize,
    s: f64,
    point: Point,
    present: usize,
    pairs: usize,
}

/// Every point of `p`, from the base up.
fn points(p: &Problem) -> Vec<JumpPoint> {
    let segs = &p.segments;
    let real: Vec<usize> = (0..segs.len()).filter(|&si| !is_tiny(p, si)).collect();
    let mut out = Vec::with_capacity(real.len() + 1);
    let mut below: Option<usize> = None;
    for &si in &real {
        let (left, pairs, from) = match below {
            None => (Side::Held, segs[si].np, 0),
            Some(b) => (Side::Segment(b), segs[b].np, b),
        };
        let present = (from..=si).map(|k| segs[k].np).max().unwrap_or(0);
        out.push(JumpPoint {
            k: if below.is_none() { 0 } else { si },
            s: if below.is_none() { 0.0 } else { segs[si].s0 },
            point: Point {
                left,
                right: Side::Segment(si),
            },
            present,
            pairs,
        });
        below = Some(si);
    }
    if let Some(b) = below {
        let present = (b..segs.len()).map(|k| segs[k].np).max().unwrap_or(0);
        out.push(JumpPoint {
            k: segs.len(),
            s: p.length,
            point: Point {
                left: Side::Segment(b),
                right: Side::Empty,
            },
            present,
            pairs: segs[b].np,
        });
    }
    out
}

/// The point jumps for the point friction `mu` = σμ_c, the couples evaluated at the angles of
/// `shape` (a solution of `p` or of a problem shifted from it).
fn jumps(p: &Problem, pre: &Precurvature, mu: f64, shape: &Solution) -> Vec<f64> {
    let n = p.n();
    let mut out = vec![0.0; (p.segments.len() + 1) * n];
    if mu == 0.0 {
        return out;
    }
    for pt in points(p) {
        let angle = |j: usize| {
            if j < pt.present {
                shape.psi(p.active[j], pt.s).unwrap_or(0.0)
            } else {
                0.0
            }
        };
        for (a, b) in adjacent_pairs(&p.active, pt.pairs) {
            let f = mu * point_couple(p, pre, pt.point, a, pt.present, &angle);
            out[pt.k * n + a] += f / p.tors[a];
            out[pt.k * n + b] -= f / p.tors[b];
        }
    }
    out
}

/// `p` with the friction's `terms` added: every segment general with only its precurved
/// torsion changed ([`General::twist_only`]: the classic coefficients kept), τ_j + D_j(s),
/// and the held twist of every transmission shifted by d_j·D_j(0⁻). Returns it with D_j(0⁺)
/// and D_j(0⁻) per compact tube.
fn shifted(p: &Problem, terms: &Terms) -> (Problem, [Vec<f64>; 2]) {
    let n = p.n();
    let mut q = p.clone();
    let mut general = vec![General::default(); p.segments.len()];
    // D_j from the tip down: 0 beyond each tube's tip, jumping at the points.
    let mut d = vec![0.0; n];
    for si in (0..p.segments.len()).rev() {
        let seg = &p.segments[si];
        // (`Terms` holds n values per segment and per point.)
        let jumps = &terms.jumps[(si + 1) * n..(si + 2) * n];
        let rates = &terms.rates[si * n..(si + 1) * n];
        for ((dj, jump), rate) in d.iter_mut().zip(jumps).zip(rates) {
            *dj += jump - rate * (seg.s1 - seg.s0);
        }
        general[si] = twisting_segment(p, si, &d, rates);
    }
    q.general = general;
    for (si, seg) in q.segments.iter_mut().enumerate() {
        seg.general = Some(si);
    }
    let plus = d.clone();
    let base = &terms.jumps[..n];
    for (((dj, jump), held), twist) in d.iter_mut().zip(base).zip(&q.held).zip(&mut q.held_twist) {
        *dj += jump;
        *twist += held * *dj;
    }
    (q, [plus, d])
}

/// Segment `si` of `p` as a [`General::twist_only`] segment: compact tube j's precurved
/// torsion τ_j + D_j(s0⁺) + d_j·(s − s0), `start` holding D(s0⁺) and `rates` d.
fn twisting_segment(p: &Problem, si: usize, start: &[f64], rates: &[f64]) -> General {
    let (n, seg) = (p.n(), &p.segments[si]);
    let mut g = General {
        twist_only: true,
        ..General::default()
    };
    for (j, (d0, rate)) in start.iter().zip(rates).enumerate() {
        let at = si * n + j;
        let present = j < seg.np;
        let on = |v: f64| if present { v } else { 0.0 };
        let (k, tau) = (p.seg_k[at], p.seg_tau[at]);
        g.kx.push(k);
        g.ky.push(0.0);
        g.dkx.push(0.0);
        g.dky.push(0.0);
        g.tau.push(on(tau + d0));
        g.dtau.push(on(*rate));
        g.ratio.push(on(1.0));
        g.g.push(on(1.0 / (p.tors[j] * seg.ei)));
        if present {
            g.members.push(MemberTerm {
                tube: p.active[j],
                body: j,
                ei: p.bend[j],
                gj: p.tors[j],
                u: Vector3::new(k / p.bend[j], 0.0, tau),
                du: Vector3::zeros(),
            });
        }
    }
    g
}

impl Solver {
    /// The equilibrium of the classic problem `p` (built with this solver's step options)
    /// with the friction of `friction` saturated at the fraction `sigma` of its bound one way
    /// at every contact, by Newton's method from the relative tip angles `x`. Point friction
    /// by a fixed point on its couples, at most `max_rounds` rounds, the first at the couples
    /// of `start` (a solution of `p`; none without it).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn saturated_shape(
        &mut self,
        robot: &Robot,
        p: &Problem,
        start: Option<&Solution>,
        friction: &Friction,
        sigma: f64,
        mut x: Vec<f64>,
        max_rounds: usize,
    ) -> Result<SaturatedShape, SolveError> {
        let tol = self.options().tolerance;
        let mu = sigma * friction.moment_jump_coefficient;
        let pre = (mu != 0.0).then(|| Precurvature::of(p, robot));
        let couples = |shape: Option<&Solution>| match (&pre, shape) {
            (Some(pre), Some(shape)) => jumps(p, pre, mu, shape),
            _ => vec![0.0; (p.segments.len() + 1) * p.n()],
        };
        let mut terms = Terms {
            rates: rates(p, sigma * friction.torque_per_length),
            jumps: couples(start),
        };
        let (mut iterations, mut integrations, mut change) = (0, 0, f64::INFINITY);
        for round in 1..=max_rounds {
            let (q, behind) = shifted(p, &terms);
            let q = Arc::new(q);
            let sol = self.solve_problem(robot, Arc::clone(&q), &x)?;
            iterations += sol.stats().iterations;
            integrations += sol.stats().integrations;
            let next = couples(Some(&sol));
            change = (next.iter().zip(&terms.jumps))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            // A change δ of a jump turns the angles by about δ·L.
            if change * p.length <= tol {
                let stats = Stats {
                    iterations,
                    integrations,
                    continuation_stages: round - 1,
                    ..sol.stats().clone()
                };
                return Ok(finish(p, sol, &behind, sigma, stats));
            }
            x = warm_start(&q, &sol).unwrap_or_default();
            terms.jumps = next;
        }
        Err(SolveError::NotConverged {
            iterations,
            residual: change,
            lambda: robot.bifurcation_parameter(p.length),
        })
    }
}

/// The shape from the shifted problem's solution `sol`: base torques and the held energy at
/// the true w_j(0⁻) = w_j(0⁺) + jump, `behind` holding D_j(0⁺) and D_j(0⁻).
fn finish(
    p: &Problem,
    mut sol: Solution,
    behind: &[Vec<f64>; 2],
    sigma: f64,
    stats: Stats,
) -> SaturatedShape {
    let mut base_torque = vec![None; p.n_tubes];
    let mut held_energy = 0.0;
    // w(0⁺) from the twist rate; w̃(0) = w(0⁺) − D(0⁺); w(0⁻) = w̃(0) + D(0⁻).
    for (j, &tube) in p.active.iter().enumerate() {
        let plus = sol.torsional_strain(tube, 0.0).unwrap_or(0.0);
        let tilde = plus - behind[0][j];
        let minus = tilde + behind[1][j];
        base_torque[tube] = Some(-p.tors[j] * minus);
        held_energy += 0.5 * p.tors[j] * p.held[j] * (minus * minus - tilde * tilde);
    }
    sol.set_stats(stats);
    SaturatedShape {
        solution: sol,
        sigma,
        base_torque,
        held_energy,
    }
}
