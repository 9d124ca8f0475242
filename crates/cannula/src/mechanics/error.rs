//! Errors of the mechanics layer.

use thiserror::Error;

use crate::model::ModelError;

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolveError {
    /// The input is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Newton's method (with continuation) did not reach the tolerance.
    #[error("the torsional boundary value problem did not converge: {iterations} Newton iterations, residual {residual:.3e} rad{}", lambda_note(*.lambda))]
    NotConverged {
        /// Newton iterations taken, over all continuation stages.
        iterations: usize,
        /// Largest base-angle residual reached at the end (rad).
        residual: f64,
        /// For two tubes, the bifurcation parameter λ of eq. 13 (no bifurcation below π²/4).
        lambda: Option<f64>,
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

fn lambda_note(lambda: Option<f64>) -> String {
    match lambda {
        Some(l) => format!(
            "; bifurcation parameter λ = {l:.4} (eq. 13; bifurcations may occur at λ ≥ π²/4 = {:.4})",
            std::f64::consts::PI.powi(2) / 4.0
        ),
        None => String::new(),
    }
}
