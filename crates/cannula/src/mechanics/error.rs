//! Errors of the mechanics layer.

use thiserror::Error;

use crate::model::ModelError;

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The input is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Newton's method (with continuation) did not reach the tolerance.
    #[error("the torsional boundary value problem did not converge: {iterations} Newton iterations, residual {residual:.3e} rad{}; more Newton iterations per attempt may help (solver option max_iterations, `--max-iterations` on the command line; default 30)", lambda_note(*.lambda))]
    NotConverged {
        /// Newton iterations taken, over all continuation stages.
        iterations: usize,
        /// Largest base-angle residual reached at the end (rad).
        residual: f64,
        /// For two tubes, the bifurcation parameter λ of eq. 13 (no bifurcation below π²/4).
        lambda: Option<f64>,
    },
    /// One integration over [0, L] would need more Runge–Kutta steps than
    /// [`crate::model::limits::MAX_INTEGRATION_STEPS`]: the work (and the dense output's
    /// memory) would be unbounded. Refused before anything is integrated.
    #[error("tubes[{}].{key}: this configuration would need {steps:.3e} Runge–Kutta steps per integration over its {length} m, more than the maximum of {limit} (docs/limits.md); the tube's `{key}` sets how fine the grid must be", .tube + 1)]
    TooMuchWork {
        /// 0-based index of the tube that makes the finest segment's grid fine.
        tube: usize,
        /// Its key: `curvature`, `torsion`, `torsional_stiffness` (the coupling κ√(EI/GJ)) or
        /// `length` (steps of at most `max_step`).
        key: &'static str,
        /// Steps one integration would need.
        steps: f64,
        /// The maximum.
        limit: usize,
        /// The robot's length L (m).
        length: f64,
    },
    /// The loaded model's Newton's method (with continuation in the load) did not converge.
    #[error("the loaded boundary value problem did not converge: {iterations} Newton iterations, scaled residual {residual:.3e}, {stages} load-continuation stages")]
    LoadNotConverged {
        /// Newton iterations taken, over all stages.
        iterations: usize,
        /// Largest scaled residual at the end (forces × L²/EI, moments × L/EI, strains × L).
        residual: f64,
        /// Stages of the continuation in the load tried.
        stages: usize,
    },
    /// The loaded model's grid, refined where the loads bend the robot, would need more
    /// Runge–Kutta steps per integration than [`crate::model::limits::MAX_INTEGRATION_STEPS`]
    /// (a large load on a soft part of the robot). Refused before anything is integrated.
    #[error("{key}: under its loads this configuration would need {steps:.3e} Runge–Kutta steps per integration over its {length} m, more than the maximum of {limit} (docs/limits.md); the loads bend a soft part of the robot too sharply")]
    LoadTooMuchWork {
        /// The load with the largest bending number, e.g. `loads.tip_force`.
        key: String,
        /// Steps one integration would need.
        steps: f64,
        /// The maximum.
        limit: usize,
        /// The robot's length L (m).
        length: f64,
    },
    /// The continuation in the load stopped before the full load: Newton converged at a
    /// fraction `reached` of every load, and no further stage converged within the bounds
    /// of docs/limits.md ("Loads").
    #[error("the loaded boundary value problem did not converge: the continuation in the load reached {:.1} % of the loads (μ = {reached:.4}) in {stages} stages and {iterations} Newton iterations, scaled residual {residual:.3e} at the last stage tried; {stop}", 100.0 * .reached)]
    LoadRampStopped {
        /// The fraction μ ∈ [0, 1) of every load at which the last stage converged.
        reached: f64,
        /// Largest scaled residual of the last stage tried (forces × L²/EI, moments × L/EI,
        /// strains × L).
        residual: f64,
        /// Stages of the continuation tried.
        stages: usize,
        /// Newton iterations taken, over all stages.
        iterations: usize,
        /// Why it stopped.
        stop: LoadStop,
    },
    /// The equilibrium's shooting Jacobian is singular (a fold of the equilibria), so the
    /// implicit-function theorem gives no derivative there.
    #[error("the shooting Jacobian is singular at this equilibrium (a fold): no {what} there")]
    Singular {
        /// What could not be computed ("tip compliance and actuation Jacobian").
        what: &'static str,
    },
    /// The model cannot take this robot yet (a tube form or keys it has no equations for).
    #[error("{model} {problem}")]
    Unsupported {
        /// The model's description.
        model: &'static str,
        /// What it cannot take, naming the tubes.
        problem: String,
    },
    /// The solver options are invalid.
    #[error("solver option {option}: {problem}")]
    Options {
        /// The offending option.
        option: &'static str,
        /// What is wrong.
        problem: String,
    },
}

/// Why the continuation in the load stopped ([`SolveError::LoadRampStopped`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum LoadStop {
    /// Every stage tried failed, down to a stage of 0.1 % of the load.
    #[error("stages down to 0.1 % of the load failed (the equilibrium may end at a fold here, or the loads are beyond what the shooting resolves)")]
    StageTooShort,
    /// The continuation took the most stages it may.
    #[error("{limit} stages are the most it may take (docs/limits.md)")]
    Stages {
        /// The maximum ([`crate::model::limits::MAX_LOAD_STAGES`]).
        limit: usize,
    },
    /// The solve integrated the most Runge–Kutta steps it may.
    #[error(
        "the {limit} Runge–Kutta steps a loaded solve may integrate are spent (docs/limits.md)"
    )]
    Work {
        /// The maximum ([`crate::model::limits::MAX_LOAD_WORK`]).
        limit: usize,
    },
    /// The solve spent the Newton iterations it may take.
    #[error("the {limit} Newton iterations of a solve are spent (8 × the solver option max_iterations; docs/limits.md)")]
    Iterations {
        /// The maximum.
        limit: usize,
    },
}

fn lambda_note(lambda: Option<f64>) -> String {
    match lambda {
        Some(l) => format!(
            "; bifurcation parameter λ = {l:.4} (eq. 13; bifurcations may occur at λ ≥ π²/4 = {:.4})",
            std::f64::consts::PI.powi(2) / 4.0
        ),
        None => String::new(),
    }
}
