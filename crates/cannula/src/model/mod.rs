//! The model: tubes, the robot they make, joint values (configurations) and deployments.
//!
//! Validated data only; nothing here solves anything.

mod configuration;
mod deployment;
mod error;
mod friction;
pub mod limits;
mod loads;
mod precurvature;
mod robot;
mod stiffness;
mod tube;

pub use configuration::{Configuration, Rotation, KEY_TOLERANCE};
pub use deployment::{Deployment, Waypoint};
pub use error::ModelError;
pub use friction::{Friction, FrictionInitial};
pub use loads::{Loads, PointForce};
pub use precurvature::{ConstantCurvature, Piece, Precurvature, Profile, Segment};
pub use robot::{bifurcation_parameter, Robot};
pub use stiffness::{Stiffness, StiffnessError, StiffnessKeys};
pub use tube::{annulus_second_moment, shear_modulus, Tube, TubeField};
