//! Mechanics: the models that turn a robot and its joint values into an equilibrium shape.
//!
//! Every model implements [`Mechanics`] (solve a configuration, cold or warm-started) and its
//! solutions implement [`Equilibrium`] (a dense curve with frames and tube angles). The
//! deployment runner and the follow-the-leader analysis ([`crate::analysis::ftl`]) work on
//! these traits. Which model a file or a caller describes is data, a [`Model`]; the one file
//! `model.rs` turns it into a solver ([`ModelSolver`]) and its shapes ([`ModelShape`]), and
//! every command, study and the Python package go through it. The models: [`torsion`] (no
//! external load, eq. 7–9) and [`loaded`] (Cosserat rods under external loads).

mod error;
pub mod friction;
pub mod loaded;
mod model;
mod options;
mod stability;
mod stats;
pub mod torsion;

use nalgebra::{Matrix3, Vector3};

pub use error::{LoadStop, SolveError};
pub use model::{Model, ModelShape, ModelSolver};
pub use options::SolverOptions;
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

    /// Every tube's angle ψ_i(s) (`None` where a tube is absent); models may override this
    /// with one evaluation of the state for all tubes.
    fn psi_all(&self, s: f64) -> Vec<Option<f64>> {
        (0..self.tube_count()).map(|i| self.psi(i, s)).collect()
    }

    /// Every tube's angle at its end, ψ_i(e_i) (`None` for a retracted tube).
    fn tip_angles(&self) -> Vec<Option<f64>>;

    /// The solve's counters.
    fn stats(&self) -> &Stats;

    /// Tip position p(L) (m, base frame).
    fn tip_position(&self) -> Vector3<f64>;

    /// Tip frame R(L).
    fn tip_rotation(&self) -> Matrix3<f64>;

    /// u_iz(0) per tube (rad/m), `None` for a tube not present at s = 0 (the `base_twist` of
    /// `cannula solve --json`).
    fn base_twist(&self) -> Vec<Option<f64>>;

    /// The internal force n(0) at the base (N, base frame): what the robot transmits to its
    /// base. Zero for a model without external loads.
    fn base_force(&self) -> Vector3<f64> {
        Vector3::zeros()
    }

    /// The internal moment m(0) at the base (N·m, base frame). Zero for a model without
    /// external loads.
    fn base_moment(&self) -> Vector3<f64> {
        Vector3::zeros()
    }

    /// The equilibrium's stability (Jacobi test, docs/stability.md), where the model has one.
    fn stability(&self) -> Option<&Stability> {
        None
    }
}

/// A model of the robot's mechanics: solves configurations of a robot for equilibria.
///
/// Implementations keep scratch space between solves, so one value solves many
/// configurations (a deployment) without allocating. A warm start sees the previous
/// configuration as well as its shape, so a model with memory (friction: the state reached
/// depends on the path) can tell the direction of motion.
pub trait Mechanics {
    /// The solution of one configuration.
    type Shape: Equilibrium;

    /// Solves `config` from the model's default start.
    fn solve(&mut self, robot: &Robot, config: &Configuration) -> Result<Self::Shape, SolveError>;

    /// Solves `config` starting from `previous` (the solution of the same robot at the nearby
    /// configuration `previous_config`), keeping to its branch of equilibria where it can;
    /// for a path-dependent model, the equilibrium reached by moving quasi-statically from
    /// `previous_config` to `config`.
    fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &Self::Shape,
        previous_config: &Configuration,
    ) -> Result<Self::Shape, SolveError>;
}
