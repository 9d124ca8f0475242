//! Options every model's solver shares: Newton's tolerance and iteration limit, the
//! integrator's step limits, and the fall-backs of a cold start.

use crate::mechanics::SolveError;

/// Solver options shared by every model (the torsion model reads them all; the loaded model
/// applies the tolerance to its scaled residuals and uses the step limits and continuation).
/// Every field has a documented default (`SolverOptions::default()`).
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// Newton stops when every base-angle residual is at most this (rad). Default 1e-11.
    pub tolerance: f64,
    /// Newton iterations allowed per attempt (and per continuation stage). Default 30.
    pub max_iterations: usize,
    /// Longest Runge–Kutta step (m). Default 0.02 m.
    pub max_step: f64,
    /// Steps are also limited so that the frame turns (bending) and the tube angles oscillate
    /// (torsion) by about this much per step (rad). Default 0.3 rad, which with the
    /// 8th-order scheme keeps positions within about 1e-12 m of closed forms on 10-cm robots.
    pub max_step_angle: f64,
    /// Whether to fall back on continuation in the torsional coupling (from the untwisted
    /// solution at zero coupling to the physical problem) when Newton fails, and then on
    /// Newton from the most promising points of a scan of the tip-angle torus. Default true.
    pub continuation: bool,
    /// Whether a solve from the default start that lands on an unstable equilibrium (a
    /// conjugate point, by the Jacobi test of docs/stability.md: beyond a bifurcation, λ ≥ π²/4
    /// for two tubes) searches the tip-angle torus for a stable one (Newton from many starts, in
    /// parallel), returning the stable equilibrium of least elastic energy; only if none
    /// exists is the unstable one returned, flagged in [`crate::Solution::stability`]. Warm starts
    /// keep their branch (a deployment follows its equilibrium and reports where it loses
    /// stability). Default true.
    pub prefer_stable: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tolerance: 1e-11,
            max_iterations: 30,
            max_step: 0.02,
            max_step_angle: 0.3,
            continuation: true,
            prefer_stable: true,
        }
    }
}

impl SolverOptions {
    /// Rejects options that cannot work.
    pub fn validate(&self) -> Result<(), SolveError> {
        let bad = |option, problem: String| Err(SolveError::Options { option, problem });
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad(
                "tolerance",
                format!("must be a positive number, got {}", self.tolerance),
            );
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be at least 1".into());
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad(
                "max_step",
                format!("must be positive, got {}", self.max_step),
            );
        }
        if !(self.max_step_angle > 0.0 && self.max_step_angle.is_finite()) {
            return bad(
                "max_step_angle",
                format!("must be a positive number, got {}", self.max_step_angle),
            );
        }
        Ok(())
    }
}
