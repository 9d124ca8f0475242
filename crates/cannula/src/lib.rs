//! # cannula
//!
//! Mechanics of concentric tube robots — nested, precurved, superelastic tubes rotated and
//! translated at their bases — and follow-the-leader deployment.
//!
//! The forward model is the torsional multi-point boundary value problem of N tubes
//! (eq. 7–8 of *Can Concentric Tube Robots Follow The Leader?*), the closed-form bending
//! curvature (eq. 9) and the backbone kinematics (eq. 1). See `docs/` for units, frames and
//! the file format, and `docs/architecture.md` for the layers:
//!
//! - [`model`]: tubes, robots, configurations and deployments (validated data);
//! - [`geometry`]: angles, dense curves and their samples, shared by every model;
//! - [`mechanics`]: the models that solve for the equilibrium shape ([`mechanics::torsion`]);
//! - [`analysis`]: what is computed from solved shapes ([`analysis::ftl`]);
//! - [`study`]: runs over parameters of the model (plans, sweeps, the paper's study);
//! - [`io`]: the input file format.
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

pub mod analysis;
pub mod geometry;
pub mod io;
pub mod mechanics;
pub mod model;
mod numerics;
pub mod study;
#[cfg(any(test, feature = "test-problems"))]
pub mod test_problems;

pub use analysis::ftl;
pub use geometry::Backbone;
pub use mechanics::torsion::{solve, Solution, Solver};
pub use mechanics::{
    Equilibrium, Mechanics, Model, ModelShape, ModelSolver, SolveError, SolverOptions, Stability,
    Stats,
};
pub use model::{Configuration, Deployment, ModelError, Robot, Rotation, Tube, Waypoint};
pub use numerics::simd::allow_avx2;
