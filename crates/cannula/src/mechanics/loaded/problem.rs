//! The loaded boundary value problem of one configuration: the torsion model's segments
//! (compact tube order, precurvature coefficients) cut further at point forces, with the
//! line force (distributed force and weight) of each segment.

use nalgebra::Vector3;

use crate::mechanics::torsion::problem::Problem;
use crate::mechanics::SolveError;
use crate::model::{Configuration, Loads, Robot};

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
    /// Present tubes: compact `0..np`.
    pub np: usize,
    /// Compact index of the backbone tube (innermost present).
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
    /// Weight per unit length ρ_j A_j g (N/m) of each compact tube at full load.
    pub weight: Vec<Vector3<f64>>,
    /// A bound on the load's dimensionless size, Σ |F| L²/EI + |M| L/EI + |f| L³/EI.
    pub load_size: f64,
    /// Per torsion segment and compact tube (`tseg * n + j`, as `base.seg_k`):
    /// E_jI_j κ_j(s) / G_jJ_j, the coupling of the torsion equation.
    pub seg_kt: Vec<f64>,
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

/// What makes a robot's problem not classic, in words: its first keyed tube or tube of
/// another form.
fn non_classic(robot: &Robot) -> String {
    for (i, t) in robot.tubes().iter().enumerate() {
        if t.key.is_some() {
            return format!("keyed tubes (tubes[{}] is keyed)", i + 1);
        }
        if !t.precurvature.is_constant_form(t.length) {
            return format!(
                "tubes[{}] with its precurvature given as `{}`",
                i + 1,
                t.precurvature.key()
            );
        }
    }
    "tubes with non-planar precurvature".into()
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
        if !base.is_classic() {
            return Err(SolveError::Unsupported {
                model: "the loaded model (Cosserat rods)",
                problem: format!(
                    "takes tubes of the constant form (`curvature`, `curved_length`, `torsion`), \
                     unkeyed, so far; this robot has {}",
                    non_classic(robot)
                ),
            });
        }
        let l = base.length;
        let tubes = robot.tubes();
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
        let ei0 = base.segments.first().map_or(1.0, |s| s.ei);
        let f_line_max = base
            .segments
            .iter()
            .map(|s| {
                loads
                    .line_force(base.active[..s.np].iter().map(|&i| &tubes[i]))
                    .norm()
            })
            .fold(0.0, f64::max);
        let point_sum: f64 = cuts.iter().map(|c| c.1.norm()).sum();
        let m_bound =
            loads.tip_moment.norm() + l * (tip_force.norm() + point_sum) + 0.5 * l * l * f_line_max;
        let mut segs = Vec::with_capacity(base.segments.len() + cuts.len());
        for (ti, ts) in base.segments.iter().enumerate() {
            let line_force = loads.line_force(base.active[..ts.np].iter().map(|&i| &tubes[i]));
            let mut edges = vec![(ts.s0, Vector3::zeros())];
            for c in &cuts {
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
            let rate_load = m_bound / ts.ei;
            let h = 1.0 / (ts.steps as f64 / len_t + rate_load / max_step_angle);
            let hc = 1.0 / (ts.coarse_steps as f64 / len_t + rate_load / COARSE_STEP_ANGLE);
            for (k, &(s0, jump)) in edges.iter().enumerate() {
                let s1 = edges.get(k + 1).map_or(ts.s1, |e| e.0);
                let steps = ((s1 - s0) / h * (1.0 - 1e-12)).ceil().max(1.0) as usize;
                let coarse = ((s1 - s0) / hc * (1.0 - 1e-12)).ceil().max(1.0) as usize;
                segs.push(LSeg {
                    s0,
                    s1,
                    tseg: ti,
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
        let tip_carrier = segs.last().map_or(0, |s| s.frame);
        let load_size = (l * l * (tip_force.norm() + point_sum)
            + l * loads.tip_moment.norm()
            + l * l * l * f_line_max)
            / ei0;
        let weight = base
            .active
            .iter()
            .map(|&i| loads.line_force(std::iter::once(&tubes[i])) - loads.distributed_force)
            .collect();
        let n = base.n();
        let seg_kt = base
            .seg_k
            .iter()
            .enumerate()
            .map(|(i, k)| k / base.tors[i % n.max(1)])
            .collect();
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
        })
    }

    /// Number of present tubes.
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
