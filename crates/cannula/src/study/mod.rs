//! Studies over parameters of the model: plans, sweeps, the paper's study, tube-set design
//! and the fit of a measured tube's precurvature.

pub mod design;
pub mod fit;
pub mod optimize;
pub mod paper;
pub mod plan;
mod scenario;
pub mod sweep;

pub use scenario::Scenario;

pub use optimize::{optimize, OptimizeSettings, Optimized};
pub use plan::{plan, Plan, Strategy};
