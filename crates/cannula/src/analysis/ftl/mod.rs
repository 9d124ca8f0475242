//! Follow-the-leader analysis: the error metric of eq. 14, deployments and the exact-FTL
//! conditions of Sec. IV–V.

pub mod analysis;
pub mod deviation;
pub mod exact;
pub mod metric;
pub mod run;
pub mod violation;

pub use analysis::{analyze, FtlReport};
pub use deviation::{deviation_along, deviation_at};
pub use exact::{exact_conditions, ExactCase, ExactVerdict};
pub use metric::{ftl_error, ftl_error_brute_force, ftl_error_within, FtlMetric, WorstPair};
pub use run::{
    run_deployment, run_deployment_with, DeploymentError, DeploymentRun, RunStability, Snap,
    REFINE_BUDGET, REFINE_DEPTH, RESOLVED_MOTION, SNAP_ANGLE, SUSPECT_ANGLE,
};
pub use violation::{TubeRef, Violation};
