//! The model: tubes, the robot they make, joint values (configurations) and deployments.
//!
//! Validated data only; nothing here solves anything.

mod configuration;
mod deployment;
mod error;
mod friction;
pub mod limits;
mod loads;
mod robot;
mod tube;

pub use configuration::{Configuration, Rotation};
pub use deployment::{Deployment, Waypoint};
pub use error::ModelError;
pub use friction::{Friction, FrictionInitial};
pub use loads::{Loads, PointForce};
pub use robot::{bifurcation_parameter, Robot};
pub use tube::{shear_modulus, Tube, TubeField};
