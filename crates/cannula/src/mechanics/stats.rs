//! Counters of one solve, shared by every model.

/// Counters of one solve, for diagnostics and regression tests.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Newton iterations (Jacobian solves), over all attempts and continuation stages.
    pub iterations: usize,
    /// Integrations of the shooting equations, line-search trials included.
    pub integrations: usize,
    /// Runge–Kutta steps of one integration over [0, L].
    #[serde(rename = "rk_steps")]
    pub steps: usize,
    /// Largest residual of the returned solution (for the torsion model: base-angle residual, rad).
    pub residual: f64,
    /// Continuation stages used (0 when Newton converged from its first start).
    pub continuation_stages: usize,
    /// Whether the solve started from a previous solution.
    pub warm_started: bool,
    /// det(∂r/∂x) of the reduced shooting Jacobian at the solution (the last one computed,
    /// on the coarse grid when the fine grid needed no new one) (∂ base-angle differences /
    /// ∂ tip-angle differences); it passes through zero where the solution loses stability.
    /// `None` for a single tube.
    pub jacobian_determinant: Option<f64>,
    /// Restarts from other tip angles made to find a stable equilibrium
    /// (see the torsion solver's `SolverOptions::prefer_stable`).
    pub restarts: usize,
}
