//! Analyses of solved shapes and deployments: follow-the-leader, elastic stability.

pub mod ftl;
pub mod stability;
