//! # cannula
//!
//! Mechanics of concentric tube robots — nested, precurved, superelastic tubes rotated and
//! translated at their bases — and follow-the-leader deployment.
//!
//! The forward model is the torsional multi-point boundary value problem of N tubes
//! (eq. 7–8 of *Can Concentric Tube Robots Follow The Leader?*), the closed-form bending
//! curvature (eq. 9) and the backbone kinematics (eq. 1). See `docs/` for units, frames and
//! the file format.
//!
//! ```
//! use cannula::{Configuration, Robot, SolverOptions, Tube, solve};
//! let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
//! let robot = Robot::new(vec![tube.clone(), tube]).unwrap();
//! let config = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 2.7925]);
//! let sol = solve(&robot, &config, &SolverOptions::default()).unwrap();
//! assert!((sol.length() - 0.1).abs() < 1e-15);
//! println!("tip at {:?}", sol.tip_position());
//! ```
#![warn(missing_docs)]

pub mod configuration;
pub mod deployment;
pub mod error;
pub mod ftl;
pub mod input;
pub mod paper;
mod problem;
pub mod robot;
mod shooting;
pub mod solution;
pub mod solver;
pub mod sweep;
mod tableau;
pub mod test_problems;
pub mod trig;
pub mod tube;

pub use configuration::{Configuration, Rotation};
pub use deployment::{Deployment, Waypoint};
pub use error::{ModelError, SolveError};
pub use robot::Robot;
pub use solution::{Backbone, Solution};
pub use solver::{solve, Solver, SolverOptions, Stats};
pub use tube::Tube;
