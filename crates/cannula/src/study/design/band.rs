//! Designs under friction (docs/design.md, "Under friction"): the band of reachable shapes
//! (docs/friction.md, section 5) at every step of a design's deployment, and the clearance it
//! keeps.
//!
//! Without friction an exact design's shapes are parts of its final curve, so the clearance
//! of the final curve holds for the whole deployment. With friction between the tubes, the
//! shape at a step depends on its history; but every history ends between the two sides of
//! the band, the equilibria with the friction torque saturated one way, f_i = ±τ along every
//! common length (and ±μ_c |Δm| at every moment jump). A design under friction is feasible
//! only if **both sides of the band at every step** keep the task's clearance: the least
//! clearance over them is [`BandCheck::clearance`].

use crate::analysis::ftl::DeploymentRun;
use crate::mechanics::friction::{
    relative_tip_angle, FrictionOptions, FrictionSolution, FrictionSolver,
};
use crate::mechanics::{SolveError, SolverOptions};
use crate::model::Robot;
use crate::numerics::parallel;
use crate::study::design::evaluate::{Clearance, Design};
use crate::study::design::task::DesignTask;

/// The band of a design's deployment: what its shapes do at every step.
#[derive(Debug, Clone, PartialEq)]
pub struct BandCheck {
    /// The least clearance of the band's sampled shapes ([`BAND_SAMPLES`] and the
    /// frictionless shape) over every step (with obstacles or a lumen).
    pub clearance: Option<Clearance>,
    /// The deployment time t of the step where [`BandCheck::clearance`] is least.
    pub clearance_t: Option<f64>,
    /// The tip's distance from the target (m) at the final step on the band's `low` and
    /// `high` sides (docs/friction.md: `low` has the smaller ψ_N − ψ_1 at the tip).
    pub tip_error: [f64; 2],
    /// The steps whose band was solved (every step where a tube is out), each at every σ of
    /// [`BAND_SAMPLES`].
    pub steps: usize,
}

/// A band solve failed at a step of the deployment.
#[derive(Debug, Clone, thiserror::Error)]
#[error("the band of reachable shapes under friction cannot be solved at step {step} (t = {t:.4}) of its deployment: {source}")]
pub struct BandFailure {
    /// The step (1-based, as `cannula ftl` counts them).
    pub step: usize,
    /// Its time.
    pub t: f64,
    /// Why.
    #[source]
    pub source: SolveError,
}

/// The fractions σ of the friction bound at which the band is sampled at every step: its two
/// sides (σ = ±1) and halfway to the frictionless shape (σ = 0, the design's own curve).
pub const BAND_SAMPLES: [f64; 4] = [-1.0, -0.5, 0.5, 1.0];

/// The band at every step of `run` (the design's deployment solved without friction) where a
/// tube is out, solved in parallel at each σ of [`BAND_SAMPLES`], with the least clearance of
/// those shapes and of the frictionless ones (`design.clearance`, which holds for every step
/// of an exact design), and the final step's tip errors on the two sides (see the module
/// documentation).
pub fn band_check(
    task: &DesignTask,
    design: &Design,
    robot: &Robot,
    run: &DeploymentRun,
    options: &SolverOptions,
) -> Result<BandCheck, BandFailure> {
    let steps: Vec<usize> = (0..run.configurations.len())
        .filter(|&k| run.configurations[k].extension.iter().any(|&e| e > 0.0))
        .collect();
    let options = FrictionOptions {
        frictionless: options.clone(),
        ..FrictionOptions::default()
    };
    let shapes = parallel::map_each(&steps, |&k| {
        let fail = |source| BandFailure {
            step: k + 1,
            t: run.times[k],
            source,
        };
        let mut solver = FrictionSolver::new(task.friction, options.clone()).map_err(fail)?;
        BAND_SAMPLES
            .iter()
            .map(|&sigma| solver.saturated(robot, &run.configurations[k], sigma))
            .collect::<Result<Vec<_>, _>>()
            .map_err(fail)
    });
    let mut check = BandCheck {
        clearance: design.clearance,
        clearance_t: design.clearance.map(|_| 1.0),
        tip_error: [0.0; 2],
        steps: steps.len(),
    };
    for (&k, sides) in steps.iter().zip(shapes) {
        let sides = sides?;
        let config = &run.configurations[k];
        for side in &sides {
            let Some(c) = super::check::exposed_clearance(task, design, &config.extension, side)
            else {
                continue;
            };
            if check.clearance.map_or(true, |least| c.value < least.value) {
                check.clearance = Some(c);
                check.clearance_t = Some(run.times[k]);
            }
        }
        if let (Some(first), Some(last)) = (sides.first(), sides.last()) {
            check.tip_error = tip_errors(task, first, last);
        }
    }
    Ok(check)
}

/// The distances from the target of the tips of the band's two sides, `low` (the smaller
/// ψ_N − ψ_1 at the tip) first.
fn tip_errors(task: &DesignTask, a: &FrictionSolution, b: &FrictionSolution) -> [f64; 2] {
    let (low, high) = if relative_tip_angle(&a.tip_angles()) <= relative_tip_angle(&b.tip_angles())
    {
        (a, b)
    } else {
        (b, a)
    };
    [low, high].map(|side| (side.tip_position() - task.target.point).norm())
}
