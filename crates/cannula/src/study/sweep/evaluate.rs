//! What is computed for one variant of a sweep: E of its deployment or its tip position.

use nalgebra::Vector3;

use super::error::{missing_table, EvaluateError, SweepError};
use super::path::ParamPath;
use crate::analysis::ftl::{ftl_error, run_deployment, FtlMetric};
use crate::mechanics::SolverOptions;
use crate::study::Scenario;

/// What is computed for each variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// E of eq. 14 over the file's `[deployment]`.
    FtlError,
    /// The tip position of the file's `[configuration]`.
    TipPosition,
}

impl Measure {
    /// The measure for `path` in `file`: E for a deployment path, the tip for a configuration
    /// path; for a tube path, E if the file has a `[deployment]`, else the tip. An error if the
    /// file lacks the table the measure needs.
    pub fn for_path(file: &Scenario, path: &ParamPath) -> Result<Measure, SweepError> {
        let err = |problem: String| SweepError::Path {
            path: path.to_string(),
            problem,
        };
        match path {
            ParamPath::Waypoint { .. } | ParamPath::WaypointTime { .. } => {
                if file.deployment.is_some() {
                    Ok(Measure::FtlError)
                } else {
                    Err(err(missing_table("deployment")))
                }
            }
            ParamPath::Configuration { .. } => {
                if file.configuration.is_some() {
                    Ok(Measure::TipPosition)
                } else {
                    Err(err(missing_table("configuration")))
                }
            }
            ParamPath::Tube { .. }
            | ParamPath::Shape { .. }
            | ParamPath::KeyAngle { .. }
            | ParamPath::Load { .. }
            | ParamPath::Friction { .. } => match (&file.deployment, &file.configuration) {
                (Some(_), _) => Ok(Measure::FtlError),
                (None, Some(_)) => Ok(Measure::TipPosition),
                (None, None) => Err(err(
                    "the file has neither a [configuration] nor a [deployment] table, so there \
                     is nothing to evaluate"
                        .into(),
                )),
            },
        }
    }
}

/// The result of evaluating one variant.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// E of the deployment, with where it is reached and the profile d(t_k).
    Ftl(FtlMetric),
    /// The tip position p(L) (m).
    Tip(Vector3<f64>),
}

impl Outcome {
    /// E (m), for [`Outcome::Ftl`].
    pub fn ftl_error(&self) -> Option<f64> {
        match self {
            Outcome::Ftl(e) => Some(e.value),
            Outcome::Tip(_) => None,
        }
    }

    /// The tip position, for [`Outcome::Tip`].
    pub fn tip(&self) -> Option<Vector3<f64>> {
        match self {
            Outcome::Tip(p) => Some(*p),
            Outcome::Ftl(_) => None,
        }
    }
}

/// One evaluated variant.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The parameter's value.
    pub value: f64,
    /// What was computed.
    pub outcome: Outcome,
    /// Snaps (jumps to another equilibrium branch) found along the deployment; 0 for a tip.
    pub snaps: usize,
    /// Whether the shape (every step's shape, for a deployment) is stable by the Jacobi test
    /// (docs/stability.md); `None` for a model without the test (the friction model's stuck
    /// states).
    pub stable: Option<bool>,
}

/// Evaluates `file` for `measure` under its model: solves every step of the deployment (each
/// warm-started from the previous one, [`run_deployment`]) and computes E ([`ftl_error`]),
/// or solves the configuration and takes its tip. Returns the point for `value`.
pub fn evaluate(
    file: &Scenario,
    measure: Measure,
    value: f64,
    options: &SolverOptions,
) -> Result<SweepPoint, EvaluateError> {
    let (outcome, snaps, stable) = match measure {
        Measure::FtlError => {
            let d = file
                .deployment
                .as_ref()
                .ok_or(EvaluateError::MissingTable("deployment"))?;
            let run = run_deployment(&file.robot, d, &file.model, options)?;
            let error = ftl_error(&run.solutions, &run.times, d.samples);
            let stable = run.stability.map(|st| st.unstable_steps.is_empty());
            (Outcome::Ftl(error), run.snaps.len(), stable)
        }
        Measure::TipPosition => {
            let c = file
                .configuration
                .as_ref()
                .ok_or(EvaluateError::MissingTable("configuration"))?;
            let sol = file.model.solve(&file.robot, c, options)?;
            let stable = sol.stability().map(|st| st.stable);
            (Outcome::Tip(sol.tip_position()), 0, stable)
        }
    };
    Ok(SweepPoint {
        value,
        outcome,
        snaps,
        stable,
    })
}
