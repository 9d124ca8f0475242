//! The whole follow-the-leader analysis of one deployment, under any model.

use crate::analysis::ftl::exact::{exact_conditions, ExactVerdict};
use crate::analysis::ftl::metric::{ftl_error, FtlMetric};
use crate::analysis::ftl::run::{run_deployment, DeploymentError, DeploymentRun};
use crate::mechanics::{Model, ModelShape, SolverOptions};
use crate::model::{Deployment, Robot};

/// Everything `cannula ftl` reports about a deployment, with the shapes of the model used.
#[derive(Debug, Clone)]
pub struct FtlReport<S = ModelShape> {
    /// The solved steps.
    pub run: DeploymentRun<S>,
    /// E of eq. 14, where it happens, and the profile d(t_k).
    pub error: FtlMetric,
    /// The exact-FTL verdict (Sec. IV–V). The conditions are those of the torsion model:
    /// under another model (loads) they say whether the deployment would be exact without
    /// its extra effects.
    pub exact: ExactVerdict,
    /// Under a model other than the torsion model, the same deployment's analysis under the
    /// torsion model (its E is the `unloaded_ftl_error` of `cannula ftl --json`; how much
    /// exactness the loads cost is `error.value − baseline.error.value`); `None` for the
    /// torsion model itself.
    pub baseline: Option<Box<FtlReport<S>>>,
}

impl<S> FtlReport<S> {
    /// E of the [`baseline`](FtlReport::baseline) analysis (without the model's extra
    /// effects), when there is one.
    pub fn unloaded_error(&self) -> Option<&FtlMetric> {
        self.baseline.as_ref().map(|b| &b.error)
    }

    /// The step where the profile d(t) differs most from the baseline's (the first of the
    /// largest |d − d₀|), and the baseline's d there; `None` without a baseline.
    pub fn largest_difference(&self) -> Option<(usize, f64)> {
        let base = &self.unloaded_error()?.profile;
        let gaps = self
            .error
            .profile
            .iter()
            .zip(base)
            .map(|(d, d0)| (d - d0).abs());
        let (k, _) =
            gaps.enumerate()
                .fold(None, |best: Option<(usize, f64)>, (k, g)| match best {
                    Some((_, b)) if b >= g => best,
                    _ => Some((k, g)),
                })?;
        Some((k, base[k]))
    }
}

/// Solves `deployment` under `model` (each step warm-started from the previous one; under
/// loads, the loads act at every step: docs/loads.md), computes E (eq. 14) and checks the
/// exact-FTL conditions. Under a model other than the torsion model the torsion model's
/// analysis of the same deployment comes with it, as the [`FtlReport::baseline`], and gives
/// the exact-FTL verdict.
pub fn analyze(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<FtlReport, DeploymentError> {
    let baseline = match model.is_torsion() {
        true => None,
        false => Some(Box::new(analyze(
            robot,
            deployment,
            &Model::Torsion,
            options,
        )?)),
    };
    let run = run_deployment(robot, deployment, model, options)?;
    let error = ftl_error(&run.solutions, &run.times, deployment.samples);
    let exact = match &baseline {
        Some(b) => b.exact.clone(),
        None => exact_conditions(robot, deployment, &run),
    };
    Ok(FtlReport {
        run,
        error,
        exact,
        baseline,
    })
}
