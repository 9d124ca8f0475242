//! Solving a deployment: one warm-started solve per step, with snaps detected.

use crate::geometry::wrap;
use crate::mechanics::torsion::Solution;
use crate::mechanics::torsion::{Solver, SolverOptions};
use crate::model::Configuration;
use crate::model::Deployment;
use crate::model::Robot;
use crate::{mechanics::SolveError, model::ModelError};

/// Why a deployment could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeploymentError {
    /// The deployment is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The solve of one step failed.
    #[error("deployment step {step} of {steps} (t = {t:.4}): {source}")]
    Step {
        /// 1-based step index k.
        step: usize,
        /// Number of steps.
        steps: usize,
        /// t_k.
        t: f64,
        /// The solver's error.
        source: SolveError,
    },
}

/// A jump of the solution between two consecutive steps: the tubes snapped to another
/// equilibrium branch (through a bifurcation) instead of moving continuously.
#[derive(Debug, Clone, PartialEq)]
pub struct Snap {
    /// 1-based index of the step after the jump.
    pub step: usize,
    /// Its time t_k.
    pub t: f64,
    /// The largest change of a tube's twist angle ψ_i(e_i) − ψ_i(0) over the step (rad).
    pub jump: f64,
    /// Whether det(∂r/∂x) changed sign over the step (the solution crossed a stability limit).
    pub determinant_sign_change: bool,
}

/// The solved steps of a deployment.
#[derive(Debug, Clone)]
pub struct DeploymentRun {
    /// t_k = k/steps, k = 1..steps.
    pub times: Vec<f64>,
    /// The joint values at each t_k.
    pub configurations: Vec<Configuration>,
    /// The solution at each t_k.
    pub solutions: Vec<Solution>,
    /// Snaps found between consecutive steps.
    pub snaps: Vec<Snap>,
}

/// A step whose twist changes by more than this (rad) and by more than [`SNAP_RATIO`] times
/// the typical change of the other steps is a snap.
pub const SNAP_ANGLE: f64 = 0.25;
/// See [`SNAP_ANGLE`].
pub const SNAP_RATIO: f64 = 8.0;

/// Solves every step t_k of `deployment` (validated against `robot`), each warm-started from
/// the previous one, and looks for snaps.
pub fn run_deployment(
    robot: &Robot,
    deployment: &Deployment,
    options: &SolverOptions,
) -> Result<DeploymentRun, DeploymentError> {
    deployment.validate(robot, "deployment.")?;
    let mut solver = Solver::new(options.clone()).map_err(|e| DeploymentError::Step {
        step: 0,
        steps: deployment.steps,
        t: 0.0,
        source: e,
    })?;
    let times = deployment.times();
    let mut configurations = Vec::with_capacity(times.len());
    let mut solutions: Vec<Solution> = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        let config = deployment.configuration_at(t);
        let result = match solutions.last() {
            Some(prev) => solver.solve_warm(robot, &config, prev),
            None => solver.solve(robot, &config),
        };
        let sol = result.map_err(|source| DeploymentError::Step {
            step: k + 1,
            steps: times.len(),
            t,
            source,
        })?;
        configurations.push(config);
        solutions.push(sol);
    }
    let snaps = find_snaps(&times, &solutions);
    Ok(DeploymentRun {
        times,
        configurations,
        solutions,
        snaps,
    })
}

/// Twist angle of every tube, ψ_i(e_i) − ψ_i(0) (`None` where the tube is absent).
fn twist_angles(sol: &Solution) -> Vec<Option<f64>> {
    sol.tip_angles()
        .iter()
        .enumerate()
        .map(|(i, tip)| Some(tip.as_ref()? - sol.psi(i, 0.0)?))
        .collect()
}

fn find_snaps(times: &[f64], solutions: &[Solution]) -> Vec<Snap> {
    let twists: Vec<Vec<Option<f64>>> = solutions.iter().map(twist_angles).collect();
    let changes: Vec<f64> = (1..solutions.len())
        .map(|k| {
            twists[k]
                .iter()
                .zip(&twists[k - 1])
                .filter_map(|(a, b)| Some(wrap(a.as_ref()? - b.as_ref()?).abs()))
                .fold(0.0, f64::max)
        })
        .collect();
    let mut sorted = changes.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let typical = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let mut snaps = Vec::new();
    for (i, &jump) in changes.iter().enumerate() {
        let k = i + 1;
        let det = |s: &Solution| s.stats().jacobian_determinant;
        let sign_change = match (det(&solutions[k - 1]), det(&solutions[k])) {
            (Some(a), Some(b)) => a * b < 0.0,
            _ => false,
        };
        let big = jump > SNAP_ANGLE && jump > SNAP_RATIO * typical;
        if big || sign_change {
            snaps.push(Snap {
                step: k + 1,
                t: times[k],
                jump,
                determinant_sign_change: sign_change,
            });
        }
    }
    snaps
}
