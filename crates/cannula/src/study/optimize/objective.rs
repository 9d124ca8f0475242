//! The objective: E of eq. 14 of the deployment of a point, at a given resolution.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::analysis::ftl::metric::ftl_error_within;
use crate::analysis::ftl::run::run_deployment_unprobed;
use crate::mechanics::{Model, SolverOptions};
use crate::model::Robot;

use super::parametrisation::Parametrisation;

/// The value given to an infeasible trial (m): far above any E, finite, so that the search
/// ranks it last (a NaN would end it).
pub const INFEASIBLE: f64 = 1.0e3;

/// Relative refinement tolerance of the search's E ([`ftl_error_within`]): the search only
/// ranks trial points, and a deployment near its optimum has many nearly tied pairs, whose
/// refinement to the 10⁻⁹ of `cannula ftl` would cost most of an evaluation. The reported E
/// is recomputed by `analyze` with the standard tolerance.
pub const SEARCH_TOLERANCE: f64 = 1.0e-4;

/// E of the deployment of x at `steps` × `samples`, by the code of `cannula ftl`
/// ([`run_deployment_unprobed`], then [`ftl_error_within`] to the relative [`SEARCH_TOLERANCE`]);
/// counts evaluations and infeasible trials.
pub(crate) struct Objective<'a> {
    pub robot: &'a Robot,
    pub param: &'a Parametrisation,
    pub model: &'a Model,
    pub options: &'a SolverOptions,
    pub steps: usize,
    pub samples: usize,
    pub evaluations: AtomicUsize,
    pub infeasible: AtomicUsize,
}

impl<'a> Objective<'a> {
    pub fn new(
        robot: &'a Robot,
        param: &'a Parametrisation,
        model: &'a Model,
        options: &'a SolverOptions,
        steps: usize,
        samples: usize,
    ) -> Self {
        Objective {
            robot,
            param,
            model,
            options,
            steps,
            samples,
            evaluations: AtomicUsize::new(0),
            infeasible: AtomicUsize::new(0),
        }
    }

    /// E (m), or `None` when the trial is infeasible: a step does not converge, the tubes
    /// snap (a jump of the twist, or a sign change of the shooting Jacobian's determinant:
    /// an equilibrium crossing a stability limit), or E is not finite.
    pub fn value(&self, x: &[f64]) -> Option<f64> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let d = self.param.deployment(x, self.steps, self.samples);
        let e = match run_deployment_unprobed(self.robot, &d, self.model, self.options) {
            Ok(run) if run.snaps.is_empty() => Some(
                ftl_error_within(&run.solutions, &run.times, self.samples, SEARCH_TOLERANCE).value,
            ),
            _ => None,
        }
        .filter(|e| e.is_finite());
        if e.is_none() {
            self.infeasible.fetch_add(1, Ordering::Relaxed);
        }
        e
    }

    /// [`value`](Self::value), with [`INFEASIBLE`] for an infeasible trial.
    pub fn penalised(&self, x: &[f64]) -> f64 {
        self.value(x).unwrap_or(INFEASIBLE)
    }

    /// Evaluations so far.
    pub fn count(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }
}
