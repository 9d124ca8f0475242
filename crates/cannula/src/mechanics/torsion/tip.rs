//! Equilibria parametrised by their tip angles: every set of tip angles is the end of exactly
//! one equilibrium (integrate eq. 7 from the free ends), whose inputs follow. The branches and
//! snap-free analyses (docs/stability.md) walk this single-valued parametrisation instead of
//! solving for inputs.

use super::problem::Problem;
use super::shooting::{shoot, Grid, Parts, Shot, Workspace};
use crate::mechanics::torsion::Solution;
use crate::mechanics::SolverOptions;
use crate::mechanics::{SolveError, Stability, Stats};
use crate::model::{Configuration, Robot};

/// The equilibrium of `robot` at `config`'s extensions whose tubes end at the angles
/// `tip_angles` (rad, one per tube; entries of retracted tubes are ignored). The inputs of
/// `config` are not met: the solution carries its own (see [`Solution::input_rotations`]),
/// of the same kind as `config`'s, turned so that the longest tube's input is `config`'s.
/// Steps as in `options` (`max_step`, `max_step_angle`).
pub fn equilibrium_at_tip_angles(
    robot: &Robot,
    config: &Configuration,
    tip_angles: &[f64],
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    options.validate()?;
    config.validate(robot, "")?;
    let mut p = Problem::new(robot, config, options.max_step, options.max_step_angle)?;
    let x = relative_tip_angles(&p, tip_angles);
    let mut ws = Workspace::default();
    let mut shot = Shot::default();
    let parts = Parts {
        variational: true,
        kinematics: true,
    };
    shoot(&p, &x, 1.0, parts, Grid::Fine, &mut ws, &mut shot);
    // The inputs this equilibrium has: φ relative to compact tube 0, which keeps its target.
    if let Some(&phi0) = shot.phi.first() {
        let t0 = p.target[0];
        for j in 1..p.n() {
            p.target[j] = t0 + shot.phi[j] - phi0;
        }
    }
    let stats = Stats {
        integrations: 1,
        steps: p.total_steps(),
        ..Stats::default()
    };
    Ok(Solution::new(std::sync::Arc::new(p), &ws, &shot, stats))
}

/// The stability and the rotation inputs (NaN for retracted tubes) of the equilibrium ending
/// at `tip_angles` (see [`equilibrium_at_tip_angles`]).
pub fn stability_at_tip_angles(
    robot: &Robot,
    config: &Configuration,
    tip_angles: &[f64],
    options: &SolverOptions,
) -> Result<(Stability, Vec<f64>), SolveError> {
    let sol = equilibrium_at_tip_angles(robot, config, tip_angles, options)?;
    let inputs = sol
        .input_rotations()
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    Ok((sol.stability().clone(), inputs))
}

/// Tip angles of compact tubes 1.. relative to compact tube 0.
fn relative_tip_angles(p: &Problem, tip_angles: &[f64]) -> Vec<f64> {
    if p.n() == 0 {
        return Vec::new();
    }
    let tips: Vec<Option<f64>> = tip_angles.iter().copied().map(Some).collect();
    let at = |j: usize| p.body_tip_angle(j, &tips).unwrap_or(0.0);
    (1..p.n()).map(|j| at(j) - at(0)).collect()
}
