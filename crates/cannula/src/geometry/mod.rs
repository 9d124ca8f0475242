//! Geometry shared by every model: angles, sample arc lengths, dense curves.

mod angle;
mod curve;
pub mod helix;
pub(crate) mod hermite;
pub mod polynomial;
pub(crate) mod trig;

pub use angle::wrap;
pub use curve::{sample_arc_length, serialize_points, Backbone, DenseCurve};
pub use polynomial::PolynomialPiece;
