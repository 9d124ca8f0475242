//! One quasi-static step (docs/friction.md, section 4): the minimiser of the discrete
//! incremental energy Π(ψ) = E(ψ) + Σ_c b_c F_c(φ_c(ψ) − φ̄_c), F_c(x) = √(x² + ζ_c²)
//! (|x| when ζ_c = 0), by a proximal Newton method whose subproblems the active-set method
//! solves exactly, with a backtracking line search on Π.

use super::active_set::{ActiveSet, Outcome, Role, Slip, Subproblem};
use super::banded::Band;
use super::contacts::Contact;
use super::energy::{add_derivatives, elastic_energy, Scratch};
use super::grid::{BaseCondition, Grid};

/// Relative insertion below this angle Δz/r (rad) counts as none: the smooth friction term's
/// curvature b/ζ would otherwise make the Newton systems ill-conditioned for nothing.
pub(crate) const MIN_ZETA: f64 = 1e-9;

/// A Newton step below STALL·√tolerance that is more than half the one before has reached the
/// rounding floor (a quadratically converging step would be far smaller): the iteration stops.
const STALL: f64 = 0.1;

/// The friction law of one step, per contact.
#[derive(Debug, Clone, Default)]
pub(crate) struct Law {
    /// Bound b_c (N·m): τ × weight, plus μ_c × C at a point.
    pub bound: Vec<f64>,
    /// ζ_c = |Δz|/r: the step's relative insertion as an angle.
    pub zeta: Vec<f64>,
    /// φ̄_c: the relative angle at the step's start of the material points now at the node.
    pub phi_bar: Vec<f64>,
    /// For the band: friction saturated one way, f = σ b at every contact (σ = ±1), no history.
    pub saturate: Option<f64>,
}

impl Law {
    /// F_c(Δφ): the friction work of contact c per unit bound.
    #[inline]
    pub fn work(&self, c: usize, slip: f64) -> f64 {
        let z = self.zeta[c];
        if z > MIN_ZETA {
            slip.hypot(z)
        } else {
            slip.abs()
        }
    }
}

/// Scratch space of the step.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepWork {
    grad: Vec<f64>,
    hess: Band,
    d: Vec<f64>,
    trial: Vec<f64>,
    slip: Vec<f64>,
    role: Vec<Role>,
    held: Vec<bool>,
    active: ActiveSet,
    energy: Scratch,
    /// Π at the current iterate, when the line search has evaluated it.
    merit_here: Option<f64>,
    /// The first Newton step of the last minimisation (the band's second side starts from it).
    pub first_step: Vec<f64>,
}

/// How a step's minimisation went.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StepReport {
    /// Proximal Newton iterations.
    pub iterations: usize,
    /// Active-set iterations over all of them.
    pub active_iterations: usize,
    /// Largest component of the last Newton step (rad).
    pub residual: f64,
    /// Whether the last step was below the tolerance.
    pub converged: bool,
}

/// Relative angle of contact c less its history: Δφ_c = ψ_b − ψ_a − φ̄_c.
#[inline]
pub(crate) fn slip_of(c: &Contact, psi: &[f64], phi_bar: f64) -> f64 {
    psi[c.db] - psi[c.da] - phi_bar
}

impl StepWork {
    /// Sets every contact's role and every unknown's held flag for `law`.
    fn prepare(&mut self, grid: &Grid, contacts: &[Contact], law: &Law) {
        self.held.clear();
        self.held
            .extend((0..grid.n_dof).map(|i| grid.fixed_value(i).is_some()));
        self.role.clear();
        self.role.extend(contacts.iter().enumerate().map(|(c, ct)| {
            if law.bound[c] == 0.0 || (self.held[ct.da] && self.held[ct.db]) {
                Role::Off
            } else if law.saturate.is_some() {
                Role::Saturated
            } else if law.zeta[c] > MIN_ZETA {
                Role::Smooth
            } else {
                Role::Sharp
            }
        }));
        self.active.index(grid, contacts);
    }

    /// Π(ψ): elastic energy plus the friction work of every contact in play.
    fn merit(&mut self, grid: &Grid, contacts: &[Contact], law: &Law, psi: &[f64]) -> f64 {
        let mut total = elastic_energy(grid, psi, &mut self.energy);
        for (c, ct) in contacts.iter().enumerate() {
            let x = slip_of(ct, psi, law.phi_bar[c]);
            match self.role[c] {
                Role::Off => {}
                // The potential of a constant torque: Π = E + Σ σ b φ.
                Role::Saturated => total += law.saturate.unwrap_or(0.0) * law.bound[c] * x,
                _ => total += law.bound[c] * law.work(c, x),
            }
        }
        total
    }

    /// Gradient and Hessian of the smooth part G at ψ (E and the Smooth contacts), and every
    /// contact's Δφ.
    fn linearise(&mut self, grid: &Grid, contacts: &[Contact], law: &Law, psi: &[f64]) {
        let n = grid.n_dof;
        self.grad.clear();
        self.grad.resize(n, 0.0);
        self.hess.reset(n, grid.bandwidth);
        add_derivatives(grid, psi, &mut self.grad, &mut self.hess, &mut self.energy);
        self.slip.clear();
        for (c, ct) in contacts.iter().enumerate() {
            let x = slip_of(ct, psi, law.phi_bar[c]);
            self.slip.push(x);
            if self.role[c] == Role::Saturated {
                let f = law.saturate.unwrap_or(0.0) * law.bound[c];
                self.grad[ct.db] += f;
                self.grad[ct.da] -= f;
            } else if self.role[c] == Role::Smooth {
                let (b, z) = (law.bound[c], law.zeta[c]);
                let r = x.hypot(z);
                let (f, k) = (b * x / r, b * z * z / (r * r * r));
                self.grad[ct.db] += f;
                self.grad[ct.da] -= f;
                self.hess.add(ct.db, ct.db, k);
                self.hess.add(ct.da, ct.da, k);
                self.hess.add(ct.db, ct.da, -k);
            }
        }
    }

    /// The subproblem's solution (shifting the Hessian until the reduced systems are positive
    /// definite); returns the active-set outcome.
    fn direction(
        &mut self,
        grid: &Grid,
        contacts: &[Contact],
        law: &Law,
        state: &mut [Slip],
        force: &mut [f64],
    ) -> Outcome {
        let mut shift = 0.0;
        loop {
            let sp = Subproblem {
                grid,
                contacts,
                role: &self.role,
                bound: &law.bound,
                slip: &self.slip,
                held: &self.held,
                grad: &self.grad,
                hess: &self.hess,
            };
            let out = self.active.solve(&sp, state, &mut self.d, force);
            if !out.indefinite {
                return out;
            }
            let step = (1e-9 * self.hess.max_diagonal())
                .max(9.0 * shift)
                .max(1e-300);
            self.hess.shift(step);
            shift += step;
        }
    }

    /// Minimises Π from `psi` (held unknowns already at their values), updating `psi`, the
    /// contact sets `state` and the Sharp contacts' torques `force`.
    #[allow(clippy::too_many_arguments)]
    pub fn minimise(
        &mut self,
        grid: &Grid,
        contacts: &[Contact],
        law: &Law,
        psi: &mut [f64],
        state: &mut [Slip],
        force: &mut [f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> StepReport {
        self.prepare(grid, contacts, law);
        self.merit_here = None;
        let mut report = StepReport::default();
        let mut last = f64::INFINITY;
        for it in 1..=max_iterations {
            report.iterations = it;
            self.linearise(grid, contacts, law, psi);
            let out = self.direction(grid, contacts, law, state, force);
            report.active_iterations += out.iterations;
            if it == 1 {
                self.first_step.clone_from(&self.d);
            }
            let dmax = self.d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            report.residual = dmax;
            if !dmax.is_finite() {
                break;
            }
            // Converged: below the tolerance, or (on fine grids, whose Newton steps rounding
            // keeps above it) a settled step that no longer contracts near it.
            let stalled = out.settled && dmax <= STALL * tolerance.sqrt() && dmax > 0.5 * last;
            // Quadratic convergence: the next step would be about dmax³/last²; when that is
            // far below the tolerance, this step is the last one.
            let predicted =
                out.settled && dmax <= 1e-6 && dmax * dmax * dmax <= 1e-2 * tolerance * last * last;
            last = dmax;
            if dmax <= tolerance || stalled || predicted {
                psi.iter_mut().zip(&self.d).for_each(|(p, d)| *p += d);
                report.converged = true;
                break;
            }
            self.line_search(grid, contacts, law, psi);
        }
        report
    }

    /// ψ ← ψ + αd with the largest α = 2⁻ᵏ that decreases Π sufficiently:
    /// Π(ψ + αd) ≤ Π(ψ) + α/4 (gᵀd + h(ψ + d) − h(ψ)), h the Sharp terms.
    fn line_search(&mut self, grid: &Grid, contacts: &[Contact], law: &Law, psi: &mut [f64]) {
        let sharp = |s: &Self, x: &[f64]| -> f64 {
            contacts
                .iter()
                .enumerate()
                .filter(|(c, _)| s.role[*c] == Role::Sharp)
                .map(|(c, ct)| law.bound[c] * slip_of(ct, x, law.phi_bar[c]).abs())
                .sum()
        };
        let base = match self.merit_here {
            Some(v) => v,
            None => self.merit(grid, contacts, law, psi),
        };
        self.trial.clear();
        self.trial
            .extend(psi.iter().zip(&self.d).map(|(p, d)| p + d));
        let gd: f64 = self.grad.iter().zip(&self.d).map(|(g, d)| g * d).sum();
        let trial = std::mem::take(&mut self.trial);
        let decrease = gd + sharp(self, &trial) - sharp(self, psi);
        self.trial = trial;
        // Below this the merit's rounding hides the decrease: take the Newton step.
        let noise = 1e-14 * (base.abs() + law.bound.iter().sum::<f64>());
        let mut alpha = 1.0;
        for _ in 0..40 {
            for ((t, p), d) in self.trial.iter_mut().zip(psi.iter()).zip(&self.d) {
                *t = p + alpha * d;
            }
            let trial = std::mem::take(&mut self.trial);
            let value = self.merit(grid, contacts, law, &trial);
            self.trial = trial;
            if value <= base + 0.25 * alpha * decrease.min(0.0) + noise {
                self.merit_here = Some(value);
                break;
            }
            self.merit_here = None;
            alpha *= 0.5;
        }
        psi.copy_from_slice(&self.trial);
    }

    /// Per compact tube, the torque its actuator applies (N·m): ∂Π/∂ψ_j(0) = ∂E/∂ψ_j(0) plus
    /// the friction torques of the contacts at s = 0 (`force`, every contact) where ψ_j(0) is
    /// held; −k_j (ψ_j(0) − rest_j) through a transmission.
    pub fn base_torques(
        &mut self,
        grid: &Grid,
        contacts: &[Contact],
        psi: &[f64],
        force: &[f64],
    ) -> Vec<f64> {
        let mut out = super::energy::base_gradient(grid, psi);
        for (c, ct) in contacts.iter().enumerate().filter(|(_, ct)| ct.node == 0) {
            out[ct.b] += force[c];
            out[ct.a] -= force[c];
        }
        for (j, b) in grid.base.iter().enumerate() {
            if let BaseCondition::Spring { stiffness, rest } = *b {
                out[j] = -stiffness * (psi[j] - rest);
            }
        }
        out
    }
}
