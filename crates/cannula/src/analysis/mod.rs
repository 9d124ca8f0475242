//! Analyses of solved shapes and deployments: follow-the-leader.

pub mod ftl;
