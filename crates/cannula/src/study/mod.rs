//! Studies over parameters of the model: plans, sweeps, the paper's study and tube-set design.

pub mod design;
pub mod optimize;
pub mod paper;
pub mod plan;
mod scenario;
pub mod sweep;

pub use scenario::Scenario;

pub use optimize::{optimize, OptimizeSettings, Optimized};
pub use plan::{plan, Plan, Strategy};
