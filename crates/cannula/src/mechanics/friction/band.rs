//! The band of reachable shapes (docs/friction.md, section 5; Ha, Fagogenis & Dupont 2019): the
//! two equilibria with friction saturated one way along every common length and at every point.

use super::solution::FrictionSolution;
use super::solver::{solution_angles, Begin, FrictionOptions, FrictionSolver, Guess};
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
    /// torque the outer tube of each pair exerts on the inner one), each found by Newton's
    /// method from the frictionless equilibrium; they need no history. Without friction both
    /// sides are the frictionless solution.
    pub fn band(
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
        let frictionless = solution_angles(&layout.grid, &start);
        let plus = self.advance_on(
            robot,
            config,
            &layout,
            Begin::Saturated(1.0, Guess::Nodal(frictionless.clone())),
        )?;
        // The other side from the reflection of this one in the frictionless solution (exact
        // where the response is linear in the friction).
        let guess = frictionless
            .iter()
            .zip(&plus.psi)
            .map(|(a, b)| 2.0 * a - b)
            .collect();
        let minus = self.advance_on(
            robot,
            config,
            &layout,
            Begin::Saturated(-1.0, Guess::Nodal(guess)),
        )?;
        let (plus, minus) = (FrictionSolution::Grid(plus), FrictionSolution::Grid(minus));
        let (yp, ym) = (
            relative_tip_angle(&plus.tip_angles()),
            relative_tip_angle(&minus.tip_angles()),
        );
        Ok(if yp <= ym {
            FrictionBand {
                low: plus,
                high: minus,
            }
        } else {
            FrictionBand {
                low: minus,
                high: plus,
            }
        })
    }
}

impl FrictionSolver {
    /// The equilibrium at `config` with the friction torque at the fraction `sigma` of its
    /// bound, one way, at every contact: f = σb (σ = ±1 are the sides of [`FrictionSolver::band`],
    /// σ = 0 the frictionless equilibrium, which is returned as the torsion model's solution).
    /// It needs no history; |σ| < 1 samples the band between its sides (as `cannula design`
    /// does under friction).
    pub fn saturated(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        sigma: f64,
    ) -> Result<FrictionSolution, SolveError> {
        config.validate(robot, "")?;
        if !(sigma.is_finite() && sigma.abs() <= 1.0) {
            return Err(SolveError::Options {
                option: "sigma",
                problem: format!("must be in [-1, 1], got {sigma}"),
            });
        }
        let start = self.torsion.solve(robot, config)?;
        if self.frictionless() || sigma == 0.0 {
            return Ok(FrictionSolution::Frictionless(start));
        }
        let side = self.advance(
            robot,
            config,
            Begin::Saturated(sigma, Guess::Solution(&start)),
        )?;
        Ok(FrictionSolution::Grid(side))
    }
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
