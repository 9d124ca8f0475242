//! The loaded boundary value problem of one configuration: the torsion model's segments
//! (compact body order, precurvature coefficients, classic or general: docs/tubes.md) cut
//! further at point forces, with the line force (distributed force and weight) of each
//! segment. Its torsional unknowns are the torsion model's bodies: a tube, or a keyed chain
//! turning as one with one torsional moment.

use nalgebra::Vector3;

use crate::mechanics::torsion::problem::Problem;
use crate::mechanics::torsion::Solution;
use crate::mechanics::SolveError;
use crate::model::{Configuration, Loads, Robot, Tube};

/// Coarse steps turn the frame by about this much (rad), as in the torsion model.
const COARSE_STEP_ANGLE: f64 = 0.8;

/// An interval of constant coefficients and constant line force.
#[derive(Debug, Clone)]
pub(crate) struct LSeg {
    /// Lower end (m).
    pub s0: f64,
    /// Upper end (m).
    pub s1: f64,
    /// The torsion segment it lies in (index into the coefficient tables of [`Problem`]).
    pub tseg: usize,
    /// The torsion segment's general coefficients (index into `Problem::general` and
    /// [`LoadedProblem::general`]), `None` on a classic segment.
    pub general: Option<usize>,
    /// s0 less the torsion segment's lower end: where on the torsion segment's
    /// coefficients (linear in s on a profile's piece) this one starts.
    pub t0: f64,
    /// Present bodies: compact `0..np`.
    pub np: usize,
    /// Compact body of the backbone tube (innermost present).
    pub frame: usize,
    /// Σ E_jI_j of the present tubes (N·m²).
    pub ei: f64,
    /// Runge–Kutta steps.
    pub steps: usize,
    /// Steps on the coarse grid.
    pub coarse_steps: usize,
    /// Force per unit length f (N/m) at full load: n' = −μ f.
    pub line_force: Vector3<f64>,
    /// Point force applied at s0 (N, full load): n(s0⁺) = n(s0⁻) − μ F.
    pub jump: Vector3<f64>,
}

/// A configuration's loaded problem, ready to integrate from the base to the tip.
#[derive(Debug, Clone)]
pub(crate) struct LoadedProblem {
    /// The torsion model's problem: compact order, stiffness, precurvatures, inputs.
    pub base: Problem,
    /// Segments in increasing s.
    pub segs: Vec<LSeg>,
    /// Tip force (N) at full load, point forces at s = L included.
    pub tip_force: Vector3<f64>,
    /// Tip moment (N·m) at full load.
    pub tip_moment: Vector3<f64>,
    /// Compact index of the tube carrying the tip moment about its axis (innermost at L).
    pub tip_carrier: usize,
    /// Scale of the force unknowns and residuals: L²/EI(0).
    pub scale_f: f64,
    /// Scale of the moment unknowns and residuals: L/EI(0).
    pub scale_m: f64,
    /// Scale of the torsional strain unknowns and residuals: L.
    pub scale_w: f64,
    /// Whether the rotation input is `actuator_rotation` (straight transmissions held).
    pub actuator: bool,
    /// Uniform distributed force (N/m) at full load.
    pub distributed: Vector3<f64>,
    /// Weight per unit length ρ_i A_i g (N/m) of each tube of the robot at full load.
    pub weight: Vec<Vector3<f64>>,
    /// A bound on the load's dimensionless size, Σ |F| L²/EI + |M| L/EI + |f| L³/EI.
    pub load_size: f64,
    /// Per torsion segment and compact tube (`tseg * n + j`, as `base.seg_k`):
    /// E_jI_j κ_j(s) / G_jJ_j, the coupling of the torsion equation.
    pub seg_kt: Vec<f64>,
    /// Whether the torsion problem is classic (every body one tube of the constant form's
    /// shape, [`Problem::is_classic`]): then every segment is integrated, and every
    /// derivative formed, by the arithmetic of the constant form alone.
    pub classic: bool,
    /// Per torsion segment, the tubes present on it with their precurvature; empty for a
    /// classic problem.
    pub members: Vec<Vec<Member>>,
    /// Per general segment of the torsion problem (as `Problem::general`), what the loaded
    /// model adds.
    pub general: Vec<LoadedGeneral>,
    /// Per compact body, under `actuator_rotation`: u*_z of its tube just behind s = 0 (at
    /// σ = d⁻, the held part's distal end), by which the held part's twist ∫u*_z changes as
    /// the tube grows; 0 for `rotation`.
    pub held_rate: Vec<f64>,
}

/// Offsets into the state vector y = [p, B (row-major), n, m, ψ (n), w (n)].
pub(crate) const P: usize = 0;
/// See [`P`].
pub(crate) const BF: usize = 3;
/// See [`P`].
pub(crate) const NF: usize = 12;
/// See [`P`].
pub(crate) const MM: usize = 15;
/// See [`P`].
pub(crate) const PSI: usize = 18;

/// A tube present on a torsion segment, with its precurvature there (the loaded model's
/// own copy of what the torsion model's general coefficients sum, kept for every segment of
/// a robot that is not classic: the jumps of the actuation Jacobian's extension columns
/// are formed from it, [`super::sensitivity`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Member {
    /// The tube (robot index).
    pub tube: usize,
    /// Its compact body.
    pub body: usize,
    /// ψ of the tube less its body's angle (its key offset).
    pub offset: f64,
    /// E_iI_i (N·m²).
    pub ei: f64,
    /// G_iJ_i (N·m²).
    pub gj: f64,
    /// u* at the segment's lower end (1/m, material frame).
    pub u0: Vector3<f64>,
    /// du*/ds on the segment (1/m²).
    pub du: Vector3<f64>,
}

impl Member {
    /// u* at arc length `s` of a segment starting at `s0`.
    pub fn u_at(&self, s0: f64, s: f64) -> Vector3<f64> {
        if self.du == Vector3::zeros() {
            self.u0
        } else {
            self.u0 + self.du * (s - s0)
        }
    }
}

/// How one tube's precurvature changes along a general segment: its share of its body's
/// dK_b/ds and dτ_b/ds. Moving the tube by δe shifts its precurvature distally, u*(s) →
/// u*(s − δe), which changes the body's coefficients by −δe times these: the forcing of
/// its extension's variational column on the segment ([`super::general`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Slope {
    /// The tube (robot index).
    pub tube: usize,
    /// Its compact body.
    pub body: usize,
    /// Re, Im of E_iI_i e^{i·offset} d(u*_x + i u*_y)/ds.
    pub dk: [f64; 2],
    /// G_iJ_i (du*_z/ds) / Σ_m G_mJ_m over the body's members present.
    pub dtau: f64,
}

/// What the loaded model adds to a general segment of the torsion problem (whose
/// coefficients, `Problem::general`, it integrates as they are).
#[derive(Debug, Clone, Default)]
pub(crate) struct LoadedGeneral {
    /// Per compact body: 1/G_0J_0 where present, else 0: w_b' = (u_x b_b − u_y a_b)/G_0J_0.
    pub inv_gj: Vec<f64>,
    /// The tubes whose precurvature varies on the segment.
    pub slopes: Vec<Slope>,
}

impl LoadedProblem {
    /// Builds the problem; `robot`, `config` and `loads` validated together. Point forces
    /// beyond the tip are ignored (the caller checks them where they are an error). Fails
    /// where the torsion problem it extends does ([`SolveError::TooMuchWork`]).
    pub fn new(
        robot: &Robot,
        config: &Configuration,
        loads: &Loads,
        max_step: f64,
        max_step_angle: f64,
    ) -> Result<Self, SolveError> {
        let base = Problem::new(robot, config, max_step, max_step_angle)?;
        let l = base.length;
        let tubes = robot.tubes();
        let (tip_force, cuts) = point_forces(loads, l);
        let line_forces: Vec<Vector3<f64>> = (0..base.segments.len())
            .map(|ti| loads.line_force(present_tubes(&base, ti).map(|i| &tubes[i])))
            .collect();
        let ei0 = base.segments.first().map_or(1.0, |s| s.ei);
        let f_line_max = line_forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let point_sum: f64 = cuts.iter().map(|c| c.1.norm()).sum();
        let m_bound =
            loads.tip_moment.norm() + l * (tip_force.norm() + point_sum) + 0.5 * l * l * f_line_max;
        let grid = StepSizes {
            m_bound,
            max_step_angle,
        };
        let mut segs = Vec::with_capacity(base.segments.len() + cuts.len());
        for (ti, lf) in line_forces.iter().enumerate() {
            grid.cut(&base, ti, *lf, &cuts, &mut segs);
        }
        let tip_carrier = segs.last().map_or(0, |s| s.frame);
        let load_size = (l * l * (tip_force.norm() + point_sum)
            + l * loads.tip_moment.norm()
            + l * l * l * f_line_max)
            / ei0;
        let weight = tubes
            .iter()
            .map(|t| loads.line_force(std::iter::once(t)) - loads.distributed_force)
            .collect();
        let n = base.n();
        let seg_kt = base
            .seg_k
            .iter()
            .enumerate()
            .map(|(i, k)| k / base.tors[i % n.max(1)])
            .collect();
        let classic = base.is_classic();
        let members = match classic {
            true => Vec::new(),
            false => (0..base.segments.len())
                .map(|ti| members_on(&base, tubes, ti))
                .collect(),
        };
        let general = loaded_general(&base, &members);
        let held_rate = held_rates(&base, tubes);
        Ok(LoadedProblem {
            seg_kt,
            actuator: matches!(config.rotation, crate::model::Rotation::Actuator(_)),
            distributed: loads.distributed_force,
            weight,
            base,
            segs,
            tip_force,
            tip_moment: loads.tip_moment,
            tip_carrier,
            scale_f: l * l / ei0,
            scale_m: l / ei0,
            scale_w: l,
            load_size,
            classic,
            members,
            general,
            held_rate,
        })
    }

    /// Body `j`'s torsional state w_b(0) = M_b(0)/G_0J_0 in the unloaded (torsion model)
    /// solution `unloaded` of the same configuration: the tube's torsional strain for a
    /// body of one tube, Σ_m G_mJ_m (u_z − u*_mz)(0)/G_0J_0 over a keyed chain's members.
    pub fn body_strain(&self, robot: &Robot, j: usize, unloaded: &Solution) -> f64 {
        let members = &self.base.bodies[j].members;
        let strain = |i: usize| unloaded.torsional_strain(i, 0.0).unwrap_or(0.0);
        if let [(tube, _)] = members[..] {
            return strain(tube);
        }
        let moment: f64 = members
            .iter()
            .map(|&(i, _)| robot.tubes()[i].torsional_stiffness * strain(i))
            .sum();
        moment / self.base.tors[j]
    }

    /// Number of present bodies.
    pub fn n(&self) -> usize {
        self.base.n()
    }

    /// Number of unknowns: n(0) (3), the bending moment m_x, m_y at s = 0 (2) and every
    /// present tube's torsional strain w_j(0) (n); none when no tube is present.
    pub fn unknowns(&self) -> usize {
        if self.n() == 0 {
            0
        } else {
            5 + self.n()
        }
    }

    /// The base force n(0) at full load, in closed form: the dead loads beyond s = 0,
    /// n(0) = F + Σ point forces + ∫₀ᴸ f ds (n′ = −f, n(L) = F), summed as the shooting
    /// subtracts them.
    pub fn base_force(&self) -> Vector3<f64> {
        self.segs.iter().fold(self.tip_force, |acc, s| {
            acc + s.jump + s.line_force * (s.s1 - s.s0)
        })
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        PSI + 2 * self.n()
    }

    /// Total fine Runge–Kutta steps.
    pub fn total_steps(&self) -> usize {
        self.segs.iter().map(|s| s.steps).sum()
    }

    /// Whether the coarse grid is cheaper than the fine one.
    pub fn has_coarse_grid(&self) -> bool {
        self.segs.iter().any(|s| s.coarse_steps < s.steps)
    }
}

/// The tip force with the point forces at the tip added, and the point forces inside
/// (0, L), sorted by s.
fn point_forces(loads: &Loads, l: f64) -> (Vector3<f64>, Vec<(f64, Vector3<f64>)>) {
    let mut tip_force = loads.tip_force;
    let mut cuts: Vec<(f64, Vector3<f64>)> = Vec::new();
    for pf in &loads.point_forces {
        if pf.s >= l * (1.0 - 1e-12) && pf.s <= l * (1.0 + 1e-12) {
            tip_force += pf.force;
        } else if pf.s > 0.0 && pf.s < l {
            cuts.push((pf.s, pf.force));
        }
    }
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    (tip_force, cuts)
}

/// The tubes present on torsion segment `ti` (those reaching its upper end), in compact
/// body order, each body's members innermost first.
fn present_tubes(base: &Problem, ti: usize) -> impl Iterator<Item = usize> + '_ {
    let seg = &base.segments[ti];
    base.bodies[..seg.np]
        .iter()
        .flat_map(|b| b.members.iter().map(|m| m.0))
        .filter(move |&i| base.tube_ext[i] >= seg.s1)
}

/// The step sizes of the loaded problem's segments: the torsion model's, and fine enough
/// that the load's moment turns the frame by at most the step angle.
struct StepSizes {
    /// A bound on the internal moment (N·m).
    m_bound: f64,
    /// The fine grid's step angle (rad).
    max_step_angle: f64,
}

impl StepSizes {
    /// Cuts torsion segment `ti` at the point forces inside it and pushes the pieces, with
    /// the segment's line force `line_force`, onto `segs`.
    fn cut(
        &self,
        base: &Problem,
        ti: usize,
        line_force: Vector3<f64>,
        cuts: &[(f64, Vector3<f64>)],
        segs: &mut Vec<LSeg>,
    ) {
        let ts = &base.segments[ti];
        let mut edges = vec![(ts.s0, Vector3::zeros())];
        for c in cuts {
            if c.0 == ts.s0 {
                edges[0].1 += c.1;
            } else if c.0 > ts.s0 && c.0 < ts.s1 {
                match edges.last_mut() {
                    Some(e) if e.0 == c.0 => e.1 += c.1,
                    _ => edges.push(*c),
                }
            }
        }
        let len_t = ts.s1 - ts.s0;
        let rate_load = self.m_bound / ts.ei;
        let h = 1.0 / (ts.steps as f64 / len_t + rate_load / self.max_step_angle);
        let hc = 1.0 / (ts.coarse_steps as f64 / len_t + rate_load / COARSE_STEP_ANGLE);
        for (k, &(s0, jump)) in edges.iter().enumerate() {
            let s1 = edges.get(k + 1).map_or(ts.s1, |e| e.0);
            let steps = ((s1 - s0) / h * (1.0 - 1e-12)).ceil().max(1.0) as usize;
            let coarse = ((s1 - s0) / hc * (1.0 - 1e-12)).ceil().max(1.0) as usize;
            segs.push(LSeg {
                s0,
                s1,
                tseg: ti,
                general: ts.general,
                t0: s0 - ts.s0,
                np: ts.np,
                frame: ts.frame,
                ei: ts.ei,
                steps,
                coarse_steps: coarse.min(steps),
                line_force,
                jump,
            });
        }
    }
}

/// The tubes present on torsion segment `ti` with their precurvature piece there, as the
/// torsion model finds them (the piece holding the segment's middle).
fn members_on(base: &Problem, tubes: &[Tube], ti: usize) -> Vec<Member> {
    let seg = &base.segments[ti];
    let mid = 0.5 * (seg.s0 + seg.s1);
    let mut out = Vec::new();
    for (body, b) in base.bodies.iter().enumerate().take(seg.np) {
        for &(tube, offset) in &b.members {
            let e = base.tube_ext[tube];
            if e < seg.s1 {
                continue;
            }
            let t = &tubes[tube];
            let piece = t
                .precurvature
                .pieces(t.length)
                .into_iter()
                .find(|p| e - mid >= p.near && e - mid <= p.far);
            let (u0, du) = piece.map_or((Vector3::zeros(), Vector3::zeros()), |p| {
                (p.at(e - seg.s0), -p.slope())
            });
            out.push(Member {
                tube,
                body,
                offset,
                ei: t.bending_stiffness,
                gj: t.torsional_stiffness,
                u0,
                du,
            });
        }
    }
    out
}

/// The loaded model's part of every general segment: 1/G_0J_0 of the bodies present and
/// the slopes of the tubes whose precurvature varies there.
fn loaded_general(base: &Problem, members: &[Vec<Member>]) -> Vec<LoadedGeneral> {
    let mut out = vec![LoadedGeneral::default(); base.general.len()];
    for (ti, seg) in base.segments.iter().enumerate() {
        let Some(gi) = seg.general else { continue };
        let g = &base.general[gi];
        let lg = &mut out[gi];
        lg.inv_gj = (0..base.n())
            .map(|j| match g.ratio[j] > 0.0 {
                true => 1.0 / base.tors[j],
                false => 0.0,
            })
            .collect();
        for m in members.get(ti).into_iter().flatten() {
            if m.du == Vector3::zeros() {
                continue;
            }
            let (so, co) = m.offset.sin_cos();
            let (x, y) = (m.du.x, m.du.y);
            lg.slopes.push(Slope {
                tube: m.tube,
                body: m.body,
                dk: [m.ei * (co * x - so * y), m.ei * (so * x + co * y)],
                dtau: m.gj * m.du.z * g.ratio[m.body] / base.tors[m.body],
            });
        }
    }
    out
}

/// Per compact body under `actuator_rotation`: u*_z of its (root) tube at σ = d⁻, just
/// behind s = 0 (the piece at distance e⁺ from the distal end); zeros for `rotation`.
fn held_rates(base: &Problem, tubes: &[Tube]) -> Vec<f64> {
    base.active
        .iter()
        .enumerate()
        .map(|(j, &i)| {
            if base.held[j] == 0.0 {
                return 0.0;
            }
            let (t, e) = (&tubes[i], base.tube_ext[i]);
            t.precurvature
                .pieces(t.length)
                .iter()
                .find(|p| e >= p.near && e < p.far)
                .map_or(0.0, |p| p.at(e).z)
        })
        .collect()
}
