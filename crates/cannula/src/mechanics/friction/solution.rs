//! The shape of a frictional equilibrium and its friction state (docs/friction.md).

use std::sync::Arc;

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::active_set::Slip;
use super::contacts::Contact;
use super::grid::Grid;
use super::kinematics::Kinematics;
use super::saturated::SaturatedShape;
use super::step::{slip_of, Law};
use crate::geometry::Backbone;
use crate::geometry::{sample_arc_length, PolynomialPiece};
use crate::mechanics::torsion::Solution;
use crate::mechanics::{Equilibrium, Stats};

/// An equilibrium of the frictional model.
///
/// Without friction (τ = 0 and μ_c = 0) it is the torsion model's [`Solution`], unchanged, so
/// every result is the frictionless one bit for bit; with friction it is the grid solution of
/// the step that reached it, with its friction state.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum FrictionSolution {
    /// No friction: the torsion model's solution.
    Frictionless(Solution),
    /// The spectral-element solution of a frictional step.
    Grid(GridShape),
    /// A side of the band (friction saturated one way at every contact), solved by shooting:
    /// no history, no stick–slip state.
    Saturated(SaturatedShape),
}

/// The spectral-element solution of one frictional step: the angles ψ_j at the grid's nodes,
/// the friction torque and stick/slip state of every contact, the step's dissipation, and the
/// backbone (eq. 1) integrated from the angles.
#[derive(Debug, Clone)]
pub struct GridShape {
    pub(crate) grid: Arc<Grid>,
    pub(crate) psi: Vec<f64>,
    pub(crate) contacts: Arc<Vec<Contact>>,
    pub(crate) law: Law,
    pub(crate) state: Vec<Slip>,
    pub(crate) force: Vec<f64>,
    /// The distributed part of each contact's bound (τ × its length).
    pub(crate) distributed: Vec<f64>,
    pub(crate) dissipation: f64,
    pub(crate) base_torque: Vec<Option<f64>>,
    pub(crate) offsets: Vec<Option<f64>>,
    pub(crate) kinematics: Kinematics,
    pub(crate) stats: Stats,
}

/// One contact of the friction state: a pair of adjacent tubes at one node of the grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContactState {
    /// Arc length of the node (m).
    pub s: f64,
    /// The inner tube (0-based, innermost first).
    pub inner: usize,
    /// The outer tube (the next one out present there).
    pub outer: usize,
    /// Stick or slip in the step that reached this state.
    pub slip: Slip,
    /// The friction torque f (N·m) the outer tube exerts on the inner one at this node: the
    /// torque per length times the length the node stands for, plus any point torque.
    pub torque: f64,
    /// Its bound b (N·m): τ × length + μ_c × the contact couple at a point.
    pub bound: f64,
    /// The length the node stands for in the quadrature (m).
    pub length: f64,
    /// The distributed friction torque per length (N·m/m), |·| ≤ τ: f's share of the
    /// distributed bound divided by `length` (0 where `length` is 0).
    pub torque_per_length: f64,
    /// The point friction torque (N·m), |·| ≤ μ_c × couple: f's share of the point bound.
    pub point_torque: f64,
    /// The step's relative slip Δφ = φ − φ̄ of the material points now at the node (rad).
    pub relative_slip: f64,
}

/// The friction state of a frictional equilibrium.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrictionState {
    /// Every contact, by node then by inner tube.
    pub contacts: Vec<ContactState>,
    /// Per tube, the material coordinate at s = 0: σ = s + offset, offset = length − e_i (m),
    /// σ measured from the tube's proximal end (`None` for a retracted tube).
    pub material_offset: Vec<Option<f64>>,
}

impl GridShape {
    fn compact(&self, tube: usize, s: f64) -> Option<usize> {
        let p = &self.grid.problem;
        let j = p.active.iter().position(|&i| i == tube)?;
        (s >= 0.0 && s <= p.ext[j]).then_some(j)
    }

    /// ψ of compact tube j at s (present there).
    fn angle(&self, j: usize, s: f64) -> Option<f64> {
        let e = self.grid.element_of(s, Some(j))?;
        let mut basis = vec![0.0; self.grid.per_element()];
        Some(self.grid.interpolate(&self.psi, e, j, s, &mut basis))
    }

    /// dψ/ds of compact tube j at s.
    fn angle_rate(&self, j: usize, s: f64) -> Option<f64> {
        let e = self.grid.element_of(s, Some(j))?;
        let mut basis = vec![0.0; self.grid.per_element()];
        Some(self.grid.derivative(&self.psi, e, j, s, &mut basis))
    }

    /// The friction state: every contact's torque, bound, state and slip.
    pub fn friction_state(&self) -> FrictionState {
        let active = &self.grid.problem.active;
        let contacts = self
            .contacts
            .iter()
            .enumerate()
            .map(|(c, ct)| {
                let (b, f, bd) = (self.law.bound[c], self.force[c], self.distributed[c]);
                let share = if b > 0.0 { bd / b } else { 1.0 };
                ContactState {
                    s: self.grid.node_s[ct.node],
                    inner: active[ct.a],
                    outer: active[ct.b],
                    slip: self.state[c],
                    torque: f,
                    bound: b,
                    length: ct.weight,
                    torque_per_length: if ct.weight > 0.0 {
                        f * share / ct.weight
                    } else {
                        0.0
                    },
                    point_torque: f * (1.0 - share),
                    relative_slip: slip_of(ct, &self.psi, self.law.phi_bar[c]),
                }
            })
            .collect();
        FrictionState {
            contacts,
            material_offset: self.offsets.clone(),
        }
    }

    /// The friction torque per length on tube `tube` (N·m/m) at every node where it has a
    /// neighbour: Σ ±f_c over its contacts there (+ from the tube outside it, − from the one
    /// inside), the distributed parts divided by the node's length. Pairs (s, value).
    pub fn friction_torque(&self, tube: usize) -> Vec<(f64, f64)> {
        let st = self.friction_state();
        let mut out: Vec<(f64, f64)> = Vec::new();
        for c in &st.contacts {
            let sign = if c.inner == tube {
                1.0
            } else if c.outer == tube {
                -1.0
            } else {
                continue;
            };
            match out.last_mut() {
                Some(last) if last.0 == c.s => last.1 += sign * c.torque_per_length,
                _ => out.push((c.s, sign * c.torque_per_length)),
            }
        }
        out
    }
}

impl FrictionSolution {
    /// The robot's length L (m).
    pub fn length(&self) -> f64 {
        match self {
            FrictionSolution::Frictionless(s) => s.length(),
            FrictionSolution::Grid(g) => g.grid.problem.length,
            FrictionSolution::Saturated(t) => t.solution.length(),
        }
    }

    /// Number of tubes of the robot.
    pub fn tube_count(&self) -> usize {
        match self {
            FrictionSolution::Frictionless(s) => s.tube_count(),
            FrictionSolution::Grid(g) => g.grid.problem.n_tubes,
            FrictionSolution::Saturated(t) => t.solution.tube_count(),
        }
    }

    /// The torsion model's solution, when there is no friction.
    pub fn frictionless(&self) -> Option<&Solution> {
        match self {
            FrictionSolution::Frictionless(s) => Some(s),
            FrictionSolution::Grid(_) | FrictionSolution::Saturated(_) => None,
        }
    }

    /// A side of the band solved by shooting ([`super::FrictionSolver::band`]).
    pub fn saturated(&self) -> Option<&SaturatedShape> {
        match self {
            FrictionSolution::Saturated(t) => Some(t),
            _ => None,
        }
    }

    /// The grid solution of a frictional step.
    pub fn grid(&self) -> Option<&GridShape> {
        match self {
            FrictionSolution::Frictionless(_) | FrictionSolution::Saturated(_) => None,
            FrictionSolution::Grid(g) => Some(g),
        }
    }

    /// Backbone position p(s) (m), eq. 1; s clamped to [0, L].
    pub fn position(&self, s: f64) -> Vector3<f64> {
        match self {
            FrictionSolution::Frictionless(sol) => sol.position(s),
            FrictionSolution::Grid(g) => g.kinematics.position(s),
            FrictionSolution::Saturated(t) => t.solution.position(s),
        }
    }

    /// Backbone frame R(s): the material frame of the innermost tube present at s.
    pub fn frame(&self, s: f64) -> Matrix3<f64> {
        match self {
            FrictionSolution::Frictionless(sol) => sol.frame(s),
            FrictionSolution::Saturated(t) => t.solution.frame(s),
            FrictionSolution::Grid(g) => {
                let s = s.clamp(0.0, g.grid.problem.length);
                let Some((b, e)) = g.kinematics.bishop(&g.grid, &g.psi, s) else {
                    return Matrix3::identity();
                };
                let j = g.grid.problem.segments[g.grid.elements[e].seg].frame;
                let mut basis = vec![0.0; g.grid.per_element()];
                let psi = g.grid.interpolate(&g.psi, e, j, s, &mut basis);
                b * Rotation3::from_axis_angle(&Vector3::z_axis(), psi).into_inner()
            }
        }
    }

    /// ψ_i(s) of tube `tube` (0-based), `None` where it is absent.
    pub fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        match self {
            FrictionSolution::Frictionless(sol) => sol.psi(tube, s),
            FrictionSolution::Grid(g) => g.angle(g.compact(tube, s)?, s),
            FrictionSolution::Saturated(t) => t.solution.psi(tube, s),
        }
    }

    /// u_iz(s) = dψ_i/ds of tube `tube`, `None` where it is absent.
    pub fn twist(&self, tube: usize, s: f64) -> Option<f64> {
        match self {
            FrictionSolution::Frictionless(sol) => sol.twist(tube, s),
            FrictionSolution::Grid(g) => g.angle_rate(g.compact(tube, s)?, s),
            FrictionSolution::Saturated(t) => t.solution.twist(tube, s),
        }
    }

    /// ψ_i at each tube's own end (`None` for a retracted tube).
    pub fn tip_angles(&self) -> Vec<Option<f64>> {
        match self {
            FrictionSolution::Frictionless(sol) => sol.tip_angles(),
            FrictionSolution::Saturated(t) => t.solution.tip_angles(),
            FrictionSolution::Grid(g) => {
                let p = &g.grid.problem;
                let mut out = vec![None; p.n_tubes];
                for (j, &tube) in p.active.iter().enumerate() {
                    out[tube] = g.angle(j, p.ext[j]);
                }
                out
            }
        }
    }

    /// Tip position p(L).
    pub fn tip_position(&self) -> Vector3<f64> {
        self.position(self.length())
    }

    /// Tip frame R(L).
    pub fn tip_rotation(&self) -> Matrix3<f64> {
        self.frame(self.length())
    }

    /// `count` evenly spaced backbone samples from 0 to L, ends included.
    pub fn sample(&self, count: usize) -> Backbone {
        match self {
            FrictionSolution::Frictionless(sol) => return sol.sample(count),
            FrictionSolution::Saturated(t) => return t.solution.sample(count),
            FrictionSolution::Grid(_) => {}
        }
        let l = self.length();
        let s: Vec<f64> = (0..count).map(|k| sample_arc_length(l, k, count)).collect();
        let position = s.iter().map(|&x| self.position(x)).collect();
        Backbone { s, position }
    }

    /// The friction work of the step that reached this state (J); 0 without friction and
    /// for a side of the band (no step reaches it).
    pub fn dissipation(&self) -> f64 {
        match self {
            FrictionSolution::Frictionless(_) | FrictionSolution::Saturated(_) => 0.0,
            FrictionSolution::Grid(g) => g.dissipation,
        }
    }

    /// The friction state of a frictional step (`None` without friction, and for a side of
    /// the band, where every contact is at σ times its bound).
    pub fn friction_state(&self) -> Option<FrictionState> {
        self.grid().map(GridShape::friction_state)
    }

    /// Per tube, the torque its actuator applies about the base axis (N·m): the reaction
    /// ∂Π/∂ψ_i(0) that holds ψ_i(0) under `rotation`, or the transmission's torque
    /// −k_i (ψ_i(0) − α_i − ∫u*_iz) under `actuator_rotation`; its product with the change of
    /// the input is the work put in. `None` for a retracted tube, and for the frictionless
    /// model (which does not compute it).
    pub fn base_torques(&self) -> Vec<Option<f64>> {
        match self {
            FrictionSolution::Frictionless(s) => vec![None; s.tube_count()],
            FrictionSolution::Grid(g) => g.base_torque.clone(),
            FrictionSolution::Saturated(t) => t.base_torque.clone(),
        }
    }

    /// The solve's counters.
    pub fn stats(&self) -> &Stats {
        match self {
            FrictionSolution::Frictionless(s) => s.stats(),
            FrictionSolution::Grid(g) => &g.stats,
            FrictionSolution::Saturated(t) => t.solution.stats(),
        }
    }

    /// The elastic energy (J) of eq. 7–9's strains (torsion and bending of every tube, and the
    /// held transmissions).
    pub fn elastic_energy(&self) -> f64 {
        match self {
            FrictionSolution::Frictionless(s) => s.elastic_energy(),
            FrictionSolution::Saturated(t) => t.elastic_energy(),
            FrictionSolution::Grid(g) => {
                let mut scratch = super::energy::Scratch::default();
                super::energy::elastic_energy(&g.grid, &g.psi, &mut scratch)
            }
        }
    }
}

impl crate::geometry::DenseCurve for FrictionSolution {
    fn length(&self) -> f64 {
        FrictionSolution::length(self)
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        FrictionSolution::position(self, s)
    }

    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        match self {
            FrictionSolution::Frictionless(sol) => sol.sample_positions_into(count, out),
            FrictionSolution::Saturated(t) => t.solution.sample_positions_into(count, out),
            FrictionSolution::Grid(_) => {
                out.clear();
                let l = self.length();
                out.extend((0..count).map(|m| self.position(sample_arc_length(l, m, count))));
            }
        }
    }

    fn polynomial_pieces(&self, out: &mut Vec<PolynomialPiece>) -> bool {
        match self {
            FrictionSolution::Frictionless(sol) => sol.polynomial_pieces(out),
            FrictionSolution::Saturated(t) => t.solution.polynomial_pieces(out),
            FrictionSolution::Grid(g) => {
                out.clear();
                out.extend(g.kinematics.intervals.iter().map(|iv| PolynomialPiece {
                    s0: iv.s0,
                    s1: iv.s1,
                    coef: std::array::from_fn(|k| {
                        Vector3::new(iv.coef[k][0], iv.coef[k][1], iv.coef[k][2])
                    }),
                }));
                !out.is_empty()
            }
        }
    }
}

impl Equilibrium for FrictionSolution {
    fn tube_count(&self) -> usize {
        FrictionSolution::tube_count(self)
    }

    fn frame(&self, s: f64) -> Matrix3<f64> {
        FrictionSolution::frame(self, s)
    }

    fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        FrictionSolution::psi(self, tube, s)
    }

    fn tip_angles(&self) -> Vec<Option<f64>> {
        FrictionSolution::tip_angles(self)
    }

    fn stats(&self) -> &Stats {
        FrictionSolution::stats(self)
    }

    fn tip_position(&self) -> Vector3<f64> {
        FrictionSolution::tip_position(self)
    }

    fn tip_rotation(&self) -> Matrix3<f64> {
        FrictionSolution::tip_rotation(self)
    }

    fn base_twist(&self) -> Vec<Option<f64>> {
        (0..FrictionSolution::tube_count(self))
            .map(|i| self.twist(i, 0.0))
            .collect()
    }

    fn stability(&self) -> Option<&crate::mechanics::Stability> {
        match self {
            FrictionSolution::Frictionless(s) => Some(s.stability()),
            FrictionSolution::Grid(_) | FrictionSolution::Saturated(_) => None,
        }
    }
}

/// The angles of a previous state, read at the material points of this step
/// (docs/friction.md, "History in material coordinates").
pub(crate) trait History {
    /// ψ of tube `tube` (robot index) at arc length s, extrapolated along the straight part
    /// behind the base for s < 0; `None` if the tube was not there.
    fn angle(&self, tube: usize, s: f64) -> Option<f64>;

    /// The nodal angles, when the state was solved on the same nodes with the same tubes (a
    /// step that only turns tubes): read without interpolating.
    fn nodal(&self, _grid: &Grid) -> Option<&[f64]> {
        None
    }
}

impl History for FrictionSolution {
    fn nodal(&self, grid: &Grid) -> Option<&[f64]> {
        let g = self.grid()?;
        let same = g.grid.node_s == grid.node_s
            && g.grid.node_np == grid.node_np
            && g.grid.problem.active == grid.problem.active;
        same.then_some(&g.psi[..])
    }

    fn angle(&self, tube: usize, s: f64) -> Option<f64> {
        let g = match self {
            FrictionSolution::Frictionless(sol) => return sol.angle(tube, s),
            FrictionSolution::Saturated(t) => return t.solution.angle(tube, s),
            FrictionSolution::Grid(g) => g,
        };
        if s >= 0.0 {
            let p = &g.grid.problem;
            let l = p.ext[p.active.iter().position(|&i| i == tube)?];
            return self.psi(tube, s.min(l));
        }
        Some(self.psi(tube, 0.0)? + s * self.twist(tube, 0.0)?)
    }
}

impl History for Solution {
    fn angle(&self, tube: usize, s: f64) -> Option<f64> {
        if s >= 0.0 {
            let l = self.extensions().get(tube).copied()?;
            return self.psi(tube, s.min(l));
        }
        Some(self.psi(tube, 0.0)? + s * self.twist(tube, 0.0)?)
    }
}
