//! Studies over parameters of the model: plans, sweeps and the paper's study.

pub mod paper;
pub mod plan;
pub mod sweep;

pub use plan::{plan, Plan, Strategy};
