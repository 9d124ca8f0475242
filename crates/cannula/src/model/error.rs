//! Errors of the model layer: a tube set or joint values the model cannot take.

use thiserror::Error;

/// A tube set or a configuration that the model cannot take.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A robot needs at least one tube.
    #[error("tubes: a robot needs at least one tube")]
    NoTubes,
    /// A tube's number is missing, non-finite or out of range.
    #[error("tubes[{}].{key}: {problem}", .index + 1)]
    Tube {
        /// 0-based tube index (innermost first); messages print it 1-based, as tubes are numbered.
        index: usize,
        /// The offending key (`curvature`, `segments[2].length`).
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// Two neighbouring tubes cannot nest.
    #[error("tubes[{}].outer_diameter: {inner_od} is not below the inner diameter {outer_id} of tubes[{}]; the tubes cannot nest", .inner + 1, .outer + 1)]
    CannotNest {
        /// 0-based index of the inner tube.
        inner: usize,
        /// 0-based index of the next tube out.
        outer: usize,
        /// Outer diameter of the inner tube (m).
        inner_od: f64,
        /// Inner diameter of the outer tube (m).
        outer_id: f64,
    },
    /// A joint-value array has the wrong length.
    #[error("{key}: has {got} values but there are {tubes} tubes")]
    JointCount {
        /// The offending key.
        key: String,
        /// Its length.
        got: usize,
        /// The number of tubes.
        tubes: usize,
    },
    /// A deployment's steps, samples or waypoint times are invalid.
    #[error("{key}: {problem}")]
    Deployment {
        /// The offending key.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// A joint value is out of range or not finite.
    #[error("{key}[{}]: {problem}", .index + 1)]
    JointValue {
        /// The offending key.
        key: String,
        /// 0-based tube index.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// More tubes than [`crate::model::limits::MAX_TUBES`]: the work of the search for a
    /// stable equilibrium (6^(N − 1) scanned tip angles) and of every step (about N³) would
    /// be unbounded.
    #[error("tubes: {count} tubes are more than the maximum of {limit} (the search for a stable equilibrium scans 6^(N − 1) tip angles and each step costs about N³: docs/limits.md)")]
    TooManyTubes {
        /// The number of tubes given.
        count: usize,
        /// The maximum.
        limit: usize,
    },
    /// The loads are so large for this configuration that the problem means nothing: their
    /// bending number Θ (the turn of the tip in linear theory,
    /// [`crate::model::Loads::bending_numbers`]) is above
    /// [`crate::model::limits::max_load_angle`].
    #[error("{key}: this load's bending number is Θ = {number:.3e} rad (of {total:.3e} rad for all the loads; Θ = ∫₀ᴸ m(s)/EI(s) ds, the turn of the tip in linear theory: F L²/2EI for a tip force on one tube, M L/EI for a tip moment), more than the maximum of {limit:.1} rad ({} turns), beyond which no tube can be loaded and the shooting cannot resolve the shape (docs/limits.md)", crate::model::limits::MAX_LOAD_TURNS)]
    LoadTooLarge {
        /// The load with the largest bending number, e.g. `loads.tip_force`.
        key: String,
        /// Its bending number Θ (rad).
        number: f64,
        /// The bending number of all the loads together (rad).
        total: f64,
        /// The maximum (rad).
        limit: f64,
    },
    /// Rotation inputs of keyed tubes that disagree with their key, or an input keyed tubes
    /// cannot take.
    #[error("{key}: {problem}")]
    Key {
        /// The offending key (`configuration.rotation`).
        key: String,
        /// What is wrong, naming the tubes.
        problem: String,
    },
    /// An external load (`[loads]`) is invalid.
    #[error("{key}: {problem}")]
    Load {
        /// The offending key, e.g. `loads.tip_force` or `loads.point_forces[2].s`.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// Friction between tubes (`[friction]`) is invalid.
    #[error("{key}: {problem}")]
    Friction {
        /// The offending key, e.g. `friction.torque_per_length`.
        key: String,
        /// What is wrong.
        problem: String,
    },
}
