//! The frictional torsion model (docs/friction.md): eq. 7–9 with Coulomb friction between
//! adjacent tubes — a friction torque per length bounded by τ along their common length and a
//! point friction torque bounded by μ_c times the jump of the bending moment where it jumps —
//! solved quasi-statically: each step is the minimiser of elastic energy plus the step's
//! friction work, on a spectral-element grid, by a proximal Newton method whose subproblems a
//! primal–dual active-set method solves exactly.
//!
//! Without friction (τ = μ_c = 0) every solve is the torsion model's, bit for bit.

mod active_set;
mod band;
mod banded;
mod contacts;
mod energy;
mod gll;
mod grid;
mod hysteresis;
mod interior;
mod kinematics;
mod saturated;
mod solution;
mod solver;
mod step;

pub use active_set::Slip;
pub use band::{friction_band, relative_tip_angle, FrictionBand};
pub use hysteresis::{
    hysteresis, rotation_inputs, run_rotation, HysteresisError, HysteresisLoop, HysteresisPoint,
    HysteresisSpec, DEAD_BAND_THRESHOLD,
};
pub use saturated::SaturatedShape;
pub use solution::{ContactState, FrictionSolution, FrictionState, GridShape};
pub use solver::{FrictionOptions, FrictionSolver};
