//! The loaded model: the Cosserat-rod model of concentric tubes under external loads
//! (Rucker, Jones & Webster 2010; Dupont et al. 2010), docs/loads.md "External loads".
//!
//! A shared centreline bends under the total internal moment and the tubes' precurvatures;
//! each tube twists as in eq. 7; force and moment balance n' = −f, m' = −p' × n. The state
//! (see [`shooting`](self) for the equations, `general` for tubes of any precurvature and
//! keyed chains) is integrated from the base to the tip; the unknowns at s = 0 are n(0), the
//! bending moment (m_x, m_y)(0) and every body's torsional state w_b(0) (a body is a tube or
//! a keyed chain turning as one, as in the torsion model; m_z(0) = Σ G_0J_0 w_b(0)); the
//! conditions are n(L) = F, the bending part of m(L) = M, zero torsional moment at every
//! body's end except the innermost tube's body at the tip, which carries M·t. Carrying m as
//! state keeps it continuous where tubes end. Point forces are jumps of n; the problem is
//! cut there. The loads are dead, so n(0) = F + Σ point forces + ∫f ds is known in closed
//! form and Newton's method solves for the other 2 + N unknowns, on the scaled residuals,
//! with the exact Jacobian of the variational equations (kept across iterates,
//! Broyden-corrected); it is started from the unloaded (torsion model) equilibrium, applying
//! large loads by continuation (`Stats::load_steps`). With zero load it reproduces the
//! torsion model. [`sensitivity`] gives the tip compliance and the actuation Jacobian by the
//! implicit-function theorem.

mod general;
mod moving;
mod problem;
pub mod sensitivity;
mod shooting;
mod solution;
mod solver;
pub mod stability;

pub use solution::LoadedSolution;
pub use solver::LoadedSolver;
