//! Mechanics: the models that turn a robot and its joint values into an equilibrium shape.
//!
//! Every model implements [`Mechanics`]; the deployment runner and the follow-the-leader
//! analysis work on that trait, so adding a model means implementing it.

mod error;
pub mod torsion;

pub use error::SolveError;
