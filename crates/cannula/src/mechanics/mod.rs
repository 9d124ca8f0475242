//! Mechanics: the models that turn a robot and its joint values into an equilibrium shape.
//!
//! Every model implements [`Mechanics`] (solve a configuration, cold or warm-started) and its
//! solutions implement [`Equilibrium`] (a dense curve with frames and tube angles). The
//! deployment runner and the follow-the-leader analysis ([`crate::analysis::ftl`]) work on
//! these traits, so adding a model (external loads, say) means implementing them, not editing
//! the solver or the analyses. Today's model is [`torsion`]: no external load, eq. 7–9.

mod error;
pub mod friction;
pub mod loaded;
mod stability;
mod stats;
pub mod torsion;

use nalgebra::Matrix3;

pub use error::SolveError;
pub use stability::Stability;
pub use stats::Stats;

use crate::geometry::DenseCurve;
use crate::model::{Configuration, Robot};

/// A solved equilibrium shape: a dense, arc-length parametrised backbone (eq. 1) with its
/// frames and the tubes' angles.
pub trait Equilibrium: DenseCurve + Clone + Send + Sync {
    /// Number of tubes of the robot (present or not).
    fn tube_count(&self) -> usize;

    /// The backbone frame R(s) (base frame), s ∈ [0, L].
    fn frame(&self, s: f64) -> Matrix3<f64>;

    /// Tube `tube`'s angle ψ_i(s) (rad) about the backbone's z axis, `None` where the tube is
    /// absent.
    fn psi(&self, tube: usize, s: f64) -> Option<f64>;

    /// Every tube's angle at its end, ψ_i(e_i) (`None` for a retracted tube).
    fn tip_angles(&self) -> Vec<Option<f64>>;

    /// The solve's counters.
    fn stats(&self) -> &Stats;

    /// The equilibrium's stability (Jacobi test, docs/stability.md), where the model has one.
    fn stability(&self) -> Option<&Stability> {
        None
    }
}

/// A model of the robot's mechanics: solves configurations of a robot for equilibria.
///
/// Implementations keep scratch space between solves, so one value solves many
/// configurations (a deployment) without allocating.
pub trait Mechanics {
    /// The solution of one configuration.
    type Shape: Equilibrium;

    /// Solves `config` from the model's default start.
    fn solve(&mut self, robot: &Robot, config: &Configuration) -> Result<Self::Shape, SolveError>;

    /// Solves `config` starting from `previous` (a solution of the same robot at a nearby
    /// configuration), keeping to its branch of equilibria where it can.
    fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &Self::Shape,
    ) -> Result<Self::Shape, SolveError>;
}
