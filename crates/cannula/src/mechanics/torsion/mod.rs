//! The torsion-only model (no external load): the multi-point boundary value problem of
//! eq. 7–8 solved by shooting, the bending curvature of eq. 9 and the kinematics of eq. 1.

mod jacobi;
pub(crate) mod problem;
mod shooting;
mod solution;
mod solver;
mod tip;

pub use solution::Solution;
pub(crate) use solver::{default_start, warm_start};
pub use solver::{integration_steps, solve, Solver};
pub use tip::{equilibrium_at_tip_angles, stability_at_tip_angles};
