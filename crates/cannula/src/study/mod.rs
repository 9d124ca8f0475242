//! Studies over parameters of the model: plans, sweeps, the paper's study and tube-set design.

pub mod design;
pub mod paper;
pub mod plan;
pub mod sweep;

pub use plan::{plan, Plan, Strategy};
