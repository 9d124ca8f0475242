//! Solving a deployment: one warm-started solve per step, with snaps detected.

use crate::geometry::wrap;
use crate::mechanics::torsion::{Solution, Solver, SolverOptions};
use crate::mechanics::{Equilibrium, Mechanics};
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
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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

/// The solved steps of a deployment, with the shapes of any model (the torsion model's
/// [`Solution`] by default).
#[derive(Debug, Clone)]
pub struct DeploymentRun<S = Solution> {
    /// t_k = k/steps, k = 1..steps.
    pub times: Vec<f64>,
    /// The joint values at each t_k.
    pub configurations: Vec<Configuration>,
    /// The solution at each t_k.
    pub solutions: Vec<S>,
    /// Snaps found between consecutive steps.
    pub snaps: Vec<Snap>,
}

/// A step whose twist changes by more than this (rad) and by more than [`SNAP_RATIO`] times
/// the typical change of the other steps is a snap.
pub const SNAP_ANGLE: f64 = 0.25;
/// See [`SNAP_ANGLE`].
pub const SNAP_RATIO: f64 = 8.0;

/// Solves every step t_k of `deployment` (validated against `robot`) with the torsion model,
/// each warm-started from the previous one, and looks for snaps.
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
    run_deployment_with(&mut solver, robot, deployment)
}

/// Solves every step t_k of `deployment` with the model `mechanics`, each warm-started from
/// the previous one, and looks for snaps.
pub fn run_deployment_with<M: Mechanics>(
    mechanics: &mut M,
    robot: &Robot,
    deployment: &Deployment,
) -> Result<DeploymentRun<M::Shape>, DeploymentError> {
    deployment.validate(robot, "deployment.")?;
    let times = deployment.times();
    let mut configurations = Vec::with_capacity(times.len());
    let mut solutions: Vec<M::Shape> = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        let config = deployment.configuration_at(t);
        let result = match solutions.last() {
            Some(prev) => mechanics.solve_warm(robot, &config, prev),
            None => mechanics.solve(robot, &config),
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
fn twist_angles<S: Equilibrium>(sol: &S) -> Vec<Option<f64>> {
    sol.tip_angles()
        .iter()
        .enumerate()
        .map(|(i, tip)| Some(tip.as_ref()? - sol.psi(i, 0.0)?))
        .collect()
}

fn find_snaps<S: Equilibrium>(times: &[f64], solutions: &[S]) -> Vec<Snap> {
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
        let det = |s: &S| s.stats().jacobian_determinant;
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
