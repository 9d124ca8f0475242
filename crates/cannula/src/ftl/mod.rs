//! Follow-the-leader analysis: the error metric of eq. 14, deployments and the exact-FTL
//! conditions of Sec. IV–V.

pub mod analysis;
pub mod deviation;
pub mod exact;
pub mod metric;
pub mod plan;
pub mod run;

pub use analysis::{analyze, FtlReport};
pub use deviation::{deviation_along, deviation_at};
pub use exact::{exact_conditions, ExactCase, ExactVerdict};
pub use metric::{ftl_error, DenseCurve, FtlError, WorstPair};
pub use plan::{plan, Plan, Strategy};
pub use run::{run_deployment, DeploymentError, DeploymentRun, Snap};
