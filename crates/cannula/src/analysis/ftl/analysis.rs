//! The whole follow-the-leader analysis of one deployment.

use crate::analysis::ftl::exact::{exact_conditions, ExactVerdict};
use crate::analysis::ftl::metric::{ftl_error, FtlMetric};
use crate::analysis::ftl::run::{
    run_deployment, run_deployment_with, DeploymentError, DeploymentRun,
};
use crate::mechanics::loaded::{LoadedSolution, LoadedSolver};
use crate::mechanics::torsion::{Solution, SolverOptions};
use crate::model::Deployment;
use crate::model::{Loads, Robot};

/// Everything `cannula ftl` reports about a deployment, with the shapes of the model used
/// (the torsion model's [`Solution`] by default, [`LoadedSolution`] under loads).
#[derive(Debug, Clone)]
pub struct FtlReport<S = Solution> {
    /// The solved steps.
    pub run: DeploymentRun<S>,
    /// E of eq. 14, where it happens, and the profile d(t_k).
    pub error: FtlMetric,
    /// The exact-FTL verdict (Sec. IV–V). The conditions are those of the unloaded model:
    /// under loads they say whether the deployment would be exact without them.
    pub exact: ExactVerdict,
    /// Under loads, E of the same deployment without them (how much exactness the loads
    /// cost is `error.value − unloaded_error.value`); `None` for an unloaded analysis.
    pub unloaded_error: Option<FtlMetric>,
}

/// Solves `deployment`, computes E (eq. 14) and checks the exact-FTL conditions.
pub fn analyze(
    robot: &Robot,
    deployment: &Deployment,
    options: &SolverOptions,
) -> Result<FtlReport, DeploymentError> {
    let run = run_deployment(robot, deployment, options)?;
    let error = ftl_error(&run.solutions, &run.times, deployment.samples);
    let exact = exact_conditions(robot, deployment, &run);
    Ok(FtlReport {
        run,
        error,
        exact,
        unloaded_error: None,
    })
}

/// [`analyze`] under `loads`, acting at every step (docs/loads.md: the tip force and moment
/// follow the tip, the distributed force covers [0, L(t)], a point force acts at the steps
/// where its s ≤ L(t)): the deployment solved with the loaded model ([`LoadedSolver`], each
/// step warm-started from the previous one), E of its shapes, and the unloaded analysis's
/// exact-FTL verdict and E for comparison.
pub fn analyze_loaded(
    robot: &Robot,
    deployment: &Deployment,
    options: &SolverOptions,
    loads: &Loads,
) -> Result<FtlReport<LoadedSolution>, DeploymentError> {
    let unloaded = analyze(robot, deployment, options)?;
    let mut solver = LoadedSolver::new(options.clone(), loads.clone())
        .map_err(|source| DeploymentError::Step {
            step: 0,
            steps: deployment.steps,
            t: 0.0,
            source,
        })?
        .for_deployment();
    let run = run_deployment_with(&mut solver, robot, deployment)?;
    let error = ftl_error(&run.solutions, &run.times, deployment.samples);
    Ok(FtlReport {
        run,
        error,
        exact: unloaded.exact,
        unloaded_error: Some(unloaded.error),
    })
}
