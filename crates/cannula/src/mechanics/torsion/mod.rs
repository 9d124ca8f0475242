//! The torsion-only model (no external load): the multi-point boundary value problem of
//! eq. 7–8 solved by shooting, the bending curvature of eq. 9 and the kinematics of eq. 1.

mod problem;
mod shooting;
mod solution;
mod solver;

pub use solution::{Backbone, Solution};
pub use solver::{integration_steps, solve, Solver, SolverOptions};
