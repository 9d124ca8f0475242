//! Elastic stability beyond one equilibrium (docs/stability.md): the Jacobi test itself runs
//! in every solve ([`crate::mechanics::Stability`], [`crate::Solution::stability`]); here are
//! the analyses built on it, which walk the equilibria by their tip angles (single-valued:
//! every set of tip angles ends exactly one equilibrium):
//!
//! - [`branches`]: the whole equilibrium curve as one tube's rotation input runs over a turn,
//!   labelled stable or not, with its folds and where the robot snaps to past them;
//! - [`snap_free`]: whether any rotation of the tubes can make the robot snap, with the margin.

mod branches;
mod snap_free;

pub use crate::mechanics::torsion::{equilibrium_at_tip_angles, stability_at_tip_angles};
pub use crate::mechanics::Stability;
pub use branches::{branches, BranchPoint, Branches, Fold, SnapThrough, StabilityError};
pub use snap_free::{critical_bifurcation_parameter, snap_free, SnapFree, Worst};
