//! The whole follow-the-leader analysis of one deployment.

use crate::analysis::ftl::exact::{exact_conditions, ExactVerdict};
use crate::analysis::ftl::metric::{ftl_error, FtlMetric};
use crate::analysis::ftl::run::{run_deployment, DeploymentError, DeploymentRun};
use crate::mechanics::torsion::SolverOptions;
use crate::model::Deployment;
use crate::model::Robot;

/// Everything `cannula ftl` reports about a deployment.
#[derive(Debug, Clone)]
pub struct FtlReport {
    /// The solved steps.
    pub run: DeploymentRun,
    /// E of eq. 14, where it happens, and the profile d(t_k).
    pub error: FtlMetric,
    /// The exact-FTL verdict (Sec. IV–V).
    pub exact: ExactVerdict,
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
    Ok(FtlReport { run, error, exact })
}
