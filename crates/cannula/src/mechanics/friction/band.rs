//! The band of reachable shapes (docs/friction.md, section 5; Ha, Fagogenis & Dupont 2019): the
//! two equilibria with friction saturated one way along every common length and at every point.

use super::grid::Grid;
use super::saturated::SaturatedShape;
use super::solution::FrictionSolution;
use super::solver::{supported, Begin, FrictionOptions, FrictionSolver, Guess};
use crate::mechanics::torsion::problem::Problem;
use crate::mechanics::torsion::{default_start, warm_start, Solution};
use crate::mechanics::SolveError;
use crate::model::{Configuration, Friction, Robot};

/// The two sides of the band: `low` has the smaller ψ_N − ψ_1 at the tip.
#[derive(Debug, Clone)]
pub struct FrictionBand {
    /// The side with the smaller ψ_N − ψ_1 at the tip.
    pub low: FrictionSolution,
    /// The side with the larger ψ_N − ψ_1 at the tip.
    pub high: FrictionSolution,
}

/// ψ_N(e_N) − ψ_1(e_1): the angle of the outermost present tube at its end less the innermost
/// present tube's at its end (0 with fewer than two tubes present) — the output of the band's
/// order and of the hysteresis loop.
pub fn relative_tip_angle(tip_angles: &[Option<f64>]) -> f64 {
    let present: Vec<f64> = tip_angles.iter().filter_map(|a| *a).collect();
    match (present.first(), present.last()) {
        (Some(first), Some(last)) if present.len() > 1 => last - first,
        _ => 0.0,
    }
}

impl FrictionSolver {
    /// The band at `config`: the equilibria with f = +b and f = −b at every contact (the
    /// torque the outer tube of each pair exerts on the inner one). They need no history:
    /// each is the torsion model's shooting problem with the friction's constant torques
    /// added (module `saturated`), solved by Newton's method to the torsion model's accuracy
    /// — the first side from the untwisted start, the second from the first. Where either is
    /// not found so, or the Jacobi test of its shooting problem calls it unstable, both are
    /// found from the frictionless equilibrium of [`crate::mechanics::torsion::Solver`]
    /// (which searches for a stable branch): the first from its tip angles, the second from
    /// the first one's reflection about them. Without friction both sides are the
    /// frictionless solution.
    pub fn band(
        &mut self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<FrictionBand, SolveError> {
        config.validate(robot, "")?;
        if self.frictionless() {
            let side = FrictionSolution::Frictionless(self.torsion.solve(robot, config)?);
            return Ok(FrictionBand {
                low: side.clone(),
                high: side,
            });
        }
        let p = self.shooting_problem(robot, config)?;
        let plus = self.quick_side(robot, &p, 1.0, default_start(&p));
        let minus = plus.as_ref().and_then(|plus| {
            let guess = warm_start(&p, &plus.solution)?;
            self.quick_side(robot, &p, -1.0, guess)
        });
        if let (Some(plus), Some(minus)) = (plus, minus) {
            return Ok(ordered(
                FrictionSolution::Saturated(plus),
                FrictionSolution::Saturated(minus),
            ));
        }
        let start = self.torsion.solve(robot, config)?;
        let plus = self.side_from(robot, &start, 1.0, None)?;
        // ψ(−b) = 2ψ(0) − ψ(b) + O(b²): the reflection of the first side about the
        // frictionless equilibrium starts the second.
        let q = start.problem();
        let guess = match (warm_start(q, &start), warm_start(q, &plus.solution)) {
            (Some(a), Some(b)) => Some(a.iter().zip(&b).map(|(a, b)| 2.0 * a - b).collect()),
            _ => None,
        };
        let minus = self.side_from(robot, &start, -1.0, guess)?;
        Ok(ordered(
            FrictionSolution::Saturated(plus),
            FrictionSolution::Saturated(minus),
        ))
    }

    /// The equilibrium at `config` with the friction torque at the fraction `sigma` of its
    /// bound, one way, at every contact: f = σb (σ = ±1 are the sides of [`FrictionSolver::band`],
    /// σ = 0 the frictionless equilibrium, which is returned as the torsion model's solution),
    /// solved by shooting as the band is (from the untwisted start, else from the frictionless
    /// equilibrium). It needs no history; |σ| < 1 samples the band between its sides (as
    /// `cannula design` does under friction).
    pub fn saturated(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        sigma: f64,
    ) -> Result<FrictionSolution, SolveError> {
        config.validate(robot, "")?;
        check_sigma(sigma)?;
        if self.frictionless() || sigma == 0.0 {
            return Ok(FrictionSolution::Frictionless(
                self.torsion.solve(robot, config)?,
            ));
        }
        let p = self.shooting_problem(robot, config)?;
        if let Some(side) = self.quick_side(robot, &p, sigma, default_start(&p)) {
            return Ok(FrictionSolution::Saturated(side));
        }
        let start = self.torsion.solve(robot, config)?;
        let side = self.side_from(robot, &start, sigma, None)?;
        Ok(FrictionSolution::Saturated(side))
    }

    /// The torsion model's problem of `config` with its solver's steps, if friction has
    /// equations for it.
    fn shooting_problem(
        &self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<Problem, SolveError> {
        let o = self.torsion.options();
        let p = Problem::new(robot, config, o.max_step, o.max_step_angle)?;
        supported(robot, &p)?;
        Ok(p)
    }

    /// The side at `sigma` from the tip angles `x`, if Newton's method finds it and the Jacobi
    /// test of its shooting problem calls it stable.
    fn quick_side(
        &mut self,
        robot: &Robot,
        p: &Problem,
        sigma: f64,
        x: Vec<f64>,
    ) -> Option<SaturatedShape> {
        let (friction, rounds) = (*self.friction(), self.options().max_bound_rounds);
        let side = (self.torsion)
            .saturated_shape(robot, p, None, &friction, sigma, x, rounds)
            .ok()?;
        side.solution.stability().stable.then_some(side)
    }

    /// The side at `sigma` from the frictionless equilibrium `start` (its tip angles, or
    /// `guess`).
    fn side_from(
        &mut self,
        robot: &Robot,
        start: &Solution,
        sigma: f64,
        guess: Option<Vec<f64>>,
    ) -> Result<SaturatedShape, SolveError> {
        let (friction, rounds) = (*self.friction(), self.options().max_bound_rounds);
        let p = start.problem();
        let x = guess.unwrap_or_else(|| warm_start(p, start).unwrap_or_default());
        (self.torsion).saturated_shape(robot, p, Some(start), &friction, sigma, x, rounds)
    }

    /// [`FrictionSolver::band`] on the grid of a frictional step (docs/friction.md, section
    /// 3), each side one grid solve with the contacts saturated: within the grid's error of
    /// the band (O(h²)), and on the same discretisation as [`FrictionSolver::solve_step`], so a
    /// history solved on the grid lies between these sides to the solver's tolerance. Slower
    /// than `band` (about seven times on the paper's pair).
    pub fn band_on_grid(
        &mut self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<FrictionBand, SolveError> {
        config.validate(robot, "")?;
        let start = self.torsion.solve(robot, config)?;
        if self.frictionless() {
            let side = FrictionSolution::Frictionless(start);
            return Ok(FrictionBand {
                low: side.clone(),
                high: side,
            });
        }
        // One grid for both sides, and the frictionless angles on it once: the start of the
        // first side and the centre of the reflection that starts the second.
        let layout = self.layout(robot, config)?;
        let frictionless = sampled_angles(&layout.grid, &start);
        let plus = self.advance_on(
            robot,
            config,
            &layout,
            Begin::Saturated(1.0, Guess::Nodal(frictionless.clone())),
        )?;
        // The other side from this one less twice the first Newton step from the frictionless
        // angles (the response linear in the friction): ψ(−b) = ψ(b) − 2Ab + O(b³), where the
        // reflection 2ψ(0) − ψ(b) is off by 2Bb² (ψ(f) = ψ(0) + Af + Bf² + …).
        // (Only when one minimisation found it: with point friction its bounds are a fixed
        // point, and the last round's first step is not that response.)
        let one_round = plus.stats.continuation_stages == 0;
        let guess = if one_round && self.work.first_step.len() == plus.psi.len() {
            (plus.psi.iter().zip(&self.work.first_step))
                .map(|(p, d)| p - 2.0 * d)
                .collect()
        } else {
            frictionless
                .iter()
                .zip(&plus.psi)
                .map(|(a, b)| 2.0 * a - b)
                .collect()
        };
        let minus = self.advance_on(
            robot,
            config,
            &layout,
            Begin::Saturated(-1.0, Guess::Nodal(guess)),
        )?;
        Ok(ordered(
            FrictionSolution::Grid(plus),
            FrictionSolution::Grid(minus),
        ))
    }
}

/// The two sides in the band's order: `low` the one with the smaller ψ_N − ψ_1 at the tip.
fn ordered(plus: FrictionSolution, minus: FrictionSolution) -> FrictionBand {
    let (yp, ym) = (
        relative_tip_angle(&plus.tip_angles()),
        relative_tip_angle(&minus.tip_angles()),
    );
    if yp <= ym {
        FrictionBand {
            low: plus,
            high: minus,
        }
    } else {
        FrictionBand {
            low: minus,
            high: plus,
        }
    }
}

/// Refuses a fraction of the bound outside [−1, 1].
fn check_sigma(sigma: f64) -> Result<(), SolveError> {
    if sigma.is_finite() && sigma.abs() <= 1.0 {
        return Ok(());
    }
    Err(SolveError::Options {
        option: "sigma",
        problem: format!("must be in [-1, 1], got {sigma}"),
    })
}

/// The band of `robot` at `config` under `friction` (a convenience over [`FrictionSolver`]).
pub fn friction_band(
    robot: &Robot,
    config: &Configuration,
    friction: &Friction,
    options: &FrictionOptions,
) -> Result<FrictionBand, SolveError> {
    FrictionSolver::new(*friction, options.clone())?.band(robot, config)
}

/// Nodes between two samples of the frictionless angles in [`sampled_angles`].
const SAMPLE_STRIDE: usize = 4;

/// The torsion model's angles on the grid's nodes as a start for Newton's method: evaluated
/// (one Runge–Kutta step of the torsion model each) at every [`SAMPLE_STRIDE`]-th node and at
/// every segment's ends, and between them the cubic through the four nearest samples of the
/// segment (the angles are smooth within a segment). Their error, O(h⁴ψ⁗) with h the samples'
/// spacing, is far below the friction's effect on the shape, so Newton's method takes the same
/// steps as from the exact values.
fn sampled_angles(grid: &Grid, sol: &Solution) -> Vec<f64> {
    let p = &grid.problem;
    let mut psi = vec![0.0; grid.n_dof];
    let exact = |k: usize, psi: &mut [f64]| {
        let s = grid.node_s[k];
        let all = sol.psi_all(s.min(p.length));
        for j in 0..grid.node_np[k] {
            psi[grid.dof(k, j)] = all[p.active[j]]
                .or_else(|| sol.psi(p.active[j], p.ext[j]))
                .unwrap_or(0.0);
        }
    };
    let m = grid.per_element();
    let mut ends: Vec<usize> = (0..grid.elements.len())
        .filter(|&e| e == 0 || grid.elements[e].seg != grid.elements[e - 1].seg)
        .map(|e| grid.elements[e].first)
        .collect();
    if let Some(last) = grid.elements.last() {
        ends.push(last.first + m - 1);
    }
    let mut samples = Vec::new();
    for run in ends.windows(2) {
        let (k0, k1) = (run[0], run[1]);
        samples.clear();
        samples.extend((k0..k1).step_by(SAMPLE_STRIDE).chain([k1]));
        for &k in &samples {
            exact(k, &mut psi);
        }
        for (i, pair) in samples.windows(2).enumerate() {
            let w = i.saturating_sub(1).min(samples.len().saturating_sub(4));
            let window = &samples[w..(w + 4).min(samples.len())];
            for k in pair[0] + 1..pair[1] {
                for j in 0..grid.node_np[k] {
                    psi[grid.dof(k, j)] = lagrange(grid, &psi, window, j, grid.node_s[k]);
                }
            }
        }
    }
    psi
}

/// The value at s of the polynomial through tube j's angles at the nodes `window`.
fn lagrange(grid: &Grid, psi: &[f64], window: &[usize], j: usize, s: f64) -> f64 {
    window
        .iter()
        .map(|&a| {
            let sa = grid.node_s[a];
            let weight: f64 = window
                .iter()
                .filter(|&&b| b != a)
                .map(|&b| (s - grid.node_s[b]) / (sa - grid.node_s[b]))
                .product();
            weight * psi[grid.dof(a, j)]
        })
        .sum()
}
