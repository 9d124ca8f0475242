//! Newton's method on the shooting residuals, with a line search, warm starts and
//! continuation in the torsional coupling.

use nalgebra::{DMatrix, DVector};

use crate::configuration::Configuration;
use crate::error::SolveError;
use crate::problem::Problem;
use crate::robot::Robot;
use crate::shooting::{residual, shoot, Grid, Parts, Shot, Workspace};
use crate::solution::Solution;

/// Solver options. Every field has a documented default (`SolverOptions::default()`).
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
    /// solution at zero coupling to the physical problem) when Newton fails. Default true.
    pub continuation: bool,
    /// Whether a solve from the default start that lands on an equilibrium with
    /// det(∂r/∂x) ≤ 0 (unstable: beyond a bifurcation, λ ≥ π²/4 for two tubes) restarts from
    /// other tip angles to look for one with det > 0. Warm starts keep their branch (a
    /// deployment follows its equilibrium and reports a snap instead). Default true.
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

/// Counters of one solve, for diagnostics and regression tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Newton iterations (Jacobian solves), over all attempts and continuation stages.
    pub iterations: usize,
    /// Integrations of the shooting equations, line-search trials included.
    pub integrations: usize,
    /// Runge–Kutta steps of one integration over [0, L].
    pub steps: usize,
    /// Largest base-angle residual of the returned solution (rad).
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
    /// (see [`SolverOptions::prefer_stable`]).
    pub restarts: usize,
}

/// Coarse-grid Newton hands over to the fine grid below this residual (rad).
const COARSE_SWITCH: f64 = 1e-6;
/// A fine-grid step from a residual below this (rad) is expected to be the last.
const PREDICT_FINAL: f64 = 1e-5;
/// Newton iterations over all attempts are capped at this many times `max_iterations`.
const MAX_ATTEMPTS: usize = 8;
const VARIATIONAL: Parts = Parts {
    variational: true,
    kinematics: false,
};
const TORSION: Parts = Parts {
    variational: false,
    kinematics: false,
};
const KINEMATICS: Parts = Parts {
    variational: false,
    kinematics: true,
};

/// Offsets (rad) added to one tip angle at a time when looking for a stable equilibrium.
const RESTART_OFFSETS: [f64; 6] = [
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI,
    std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_4,
    2.0 * std::f64::consts::FRAC_PI_3,
];

/// A reusable solver; keeps its scratch space between solves.
#[derive(Debug, Clone)]
pub struct Solver {
    options: SolverOptions,
    ws: Workspace,
    shot: Shot,
    r: Vec<f64>,
    jac: Vec<f64>,
}

enum Outcome {
    Converged,
    Failed,
}

impl Solver {
    /// A solver with these options, which are checked.
    pub fn new(options: SolverOptions) -> Result<Self, SolveError> {
        options.validate()?;
        Ok(Solver {
            options,
            ws: Workspace::default(),
            shot: Shot::default(),
            r: Vec::new(),
            jac: Vec::new(),
        })
    }

    /// The options.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Solves from the default start (no tube twisted), with continuation if that fails.
    pub fn solve(&mut self, robot: &Robot, config: &Configuration) -> Result<Solution, SolveError> {
        self.solve_from(robot, config, None)
    }

    /// Solves starting from the tip angles of `previous` (a solution of the same robot at a
    /// nearby configuration); falls back on the default start and continuation.
    pub fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &Solution,
    ) -> Result<Solution, SolveError> {
        self.solve_from(robot, config, Some(previous))
    }

    fn solve_from(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: Option<&Solution>,
    ) -> Result<Solution, SolveError> {
        config.validate(robot, "")?;
        let o = &self.options;
        let p = Problem::new(robot, config, o.max_step, o.max_step_angle);
        let mut stats = Stats {
            steps: p.total_steps(),
            ..Stats::default()
        };
        let default_x = default_start(&p);
        let mut x = default_x.clone();
        let mut converged = false;
        if let Some(prev) = previous {
            if let Some(xw) = warm_start(&p, prev) {
                stats.warm_started = true;
                x = xw;
                converged = matches!(self.newton(&p, &mut x, 1.0, &mut stats), Outcome::Converged);
                if !converged {
                    x = default_x.clone();
                }
            }
        }
        if !converged {
            converged = matches!(self.newton(&p, &mut x, 1.0, &mut stats), Outcome::Converged);
        }
        if !converged && self.options.continuation && p.unknowns() > 0 {
            x = default_x;
            converged = self.continuation(&p, &mut x, &mut stats);
        }
        if !converged {
            return Err(SolveError::NotConverged {
                iterations: stats.iterations,
                residual: stats.residual,
                lambda: robot.bifurcation_parameter(p.length),
            });
        }
        stats.jacobian_determinant = self.determinant(&p);
        let unstable = stats.jacobian_determinant.is_some_and(|d| d <= 0.0);
        if unstable && self.options.prefer_stable && !stats.warm_started {
            let found = x.clone();
            let mut stable = false;
            'offsets: for offset in RESTART_OFFSETS {
                for c in 0..p.unknowns() {
                    let mut xr = found.clone();
                    xr[c] += offset;
                    stats.restarts += 1;
                    if matches!(
                        self.newton(&p, &mut xr, 1.0, &mut stats),
                        Outcome::Converged
                    ) && self.determinant(&p).is_some_and(|d| d > 0.0)
                    {
                        stable = true;
                        break 'offsets;
                    }
                }
            }
            if stable {
                stats.jacobian_determinant = self.determinant(&p);
            } else {
                // Back to the equilibrium first found (the workspace must hold it).
                x = found;
                if !matches!(self.newton(&p, &mut x, 1.0, &mut stats), Outcome::Converged) {
                    return Err(SolveError::NotConverged {
                        iterations: stats.iterations,
                        residual: stats.residual,
                        lambda: robot.bifurcation_parameter(p.length),
                    });
                }
                stats.jacobian_determinant = self.determinant(&p);
            }
        }
        Ok(Solution::new(p, &self.ws, &self.shot, stats))
    }

    /// det of the last computed Jacobian; `None` without unknowns.
    fn determinant(&self, p: &Problem) -> Option<f64> {
        let c = p.unknowns();
        (c > 0).then(|| DMatrix::from_row_slice(c, c, &self.jac).determinant())
    }

    /// One integration at `x`, filling the residual (and the Jacobian when the variational
    /// equations are integrated); returns max |r|, infinite if not finite.
    fn eval(
        &mut self,
        p: &Problem,
        x: &[f64],
        mu: f64,
        grid: Grid,
        parts: Parts,
        stats: &mut Stats,
    ) -> f64 {
        shoot(p, x, mu, parts, grid, &mut self.ws, &mut self.shot);
        stats.integrations += 1;
        let jac = if parts.variational {
            Some(&mut self.jac)
        } else {
            None
        };
        residual(p, &self.shot, &mut self.r, jac);
        let res = self.r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if res.is_nan() {
            f64::INFINITY
        } else {
            res
        }
    }

    /// Newton from `x`: first on the coarse grid down to [`COARSE_SWITCH`], then on the fine
    /// grid down to the tolerance. On success the workspace holds the fine integration of
    /// the returned `x` with the backbone recorded.
    fn newton(&mut self, p: &Problem, x: &mut Vec<f64>, mu: f64, stats: &mut Stats) -> Outcome {
        if p.unknowns() == 0 {
            stats.residual = self.eval(p, x, mu, Grid::Fine, KINEMATICS, stats);
            return Outcome::Converged;
        }
        let mut chord = false;
        if p.has_coarse_grid() {
            let mut xc = x.clone();
            if let Outcome::Converged =
                self.iterate(p, &mut xc, mu, Grid::Coarse, COARSE_SWITCH, false, stats)
            {
                *x = xc;
                chord = true;
            }
        }
        let tol = self.options.tolerance;
        self.iterate(p, x, mu, Grid::Fine, tol, chord, stats)
    }

    /// Damped Newton on one grid. On the fine grid, the integration expected to be the last
    /// one (the residual before the step is below [`PREDICT_FINAL`]) carries the backbone
    /// instead of the variational equations; if it is not the last after all, the Jacobian
    /// is recomputed. With `chord`, the first step reuses the Jacobian left by the coarse
    /// grid (a chord step: the coarse solution is within the discretisation error of the fine
    /// one, so one step with a Jacobian accurate to that error lands at the tolerance).
    #[allow(clippy::too_many_arguments)]
    fn iterate(
        &mut self,
        p: &Problem,
        x: &mut [f64],
        mu: f64,
        grid: Grid,
        tol: f64,
        chord: bool,
        stats: &mut Stats,
    ) -> Outcome {
        let fine = grid == Grid::Fine;
        let c = p.unknowns();
        let first = if chord { TORSION } else { VARIATIONAL };
        let mut res = self.eval(p, x, mu, grid, first, stats);
        let (mut has_jac, mut has_kin) = (true, false);
        stats.residual = res;
        let norm2 = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
        for _ in 0..=self.options.max_iterations {
            if res <= tol {
                if fine && !has_kin {
                    res = self.eval(p, x, mu, grid, KINEMATICS, stats);
                    stats.residual = res;
                }
                return Outcome::Converged;
            }
            if stats.iterations >= self.options.max_iterations * MAX_ATTEMPTS {
                break;
            }
            if !has_jac {
                res = self.eval(p, x, mu, grid, VARIATIONAL, stats);
            }
            stats.iterations += 1;
            let jac = DMatrix::from_row_slice(c, c, &self.jac);
            let rhs = DVector::from_iterator(c, self.r.iter().map(|v| -v));
            let Some(mut dx) = jac.lu().solve(&rhs) else {
                return Outcome::Failed;
            };
            if dx.iter().any(|v| !v.is_finite()) {
                return Outcome::Failed;
            }
            // Trust region: no tip angle moves by more than 1 rad in one step.
            let big = dx.amax();
            if big > 1.0 {
                dx /= big;
            }
            let parts = if fine && res <= PREDICT_FINAL {
                KINEMATICS
            } else {
                VARIATIONAL
            };
            let f0 = norm2(&self.r);
            let x0 = x.to_vec();
            let mut alpha = 1.0;
            loop {
                for i in 0..c {
                    x[i] = x0[i] + alpha * dx[i];
                }
                res = self.eval(p, x, mu, grid, parts, stats);
                if norm2(&self.r) <= (1.0 - 1e-4 * alpha) * f0 || res <= tol {
                    break;
                }
                alpha *= 0.5;
                if alpha < 1.0 / 1024.0 {
                    stats.residual = res;
                    return Outcome::Failed;
                }
            }
            has_jac = parts.variational;
            has_kin = parts.kinematics;
            stats.residual = res;
        }
        Outcome::Failed
    }

    /// Continuation in the coupling μ ∈ [0, 1]: at μ = 0 the default start is exact.
    fn continuation(&mut self, p: &Problem, x: &mut Vec<f64>, stats: &mut Stats) -> bool {
        let mut mu: f64 = 0.0;
        let mut dmu: f64 = 0.25;
        let mut prev_x = x.clone();
        let mut prev_mu = 0.0;
        while mu < 1.0 {
            let next = (mu + dmu).min(1.0);
            // Secant predictor from the last two accepted stages.
            let mut trial: Vec<f64> = x.clone();
            if mu > prev_mu {
                let f = (next - mu) / (mu - prev_mu);
                for i in 0..trial.len() {
                    trial[i] += f * (x[i] - prev_x[i]);
                }
            }
            stats.continuation_stages += 1;
            match self.newton(p, &mut trial, next, stats) {
                Outcome::Converged => {
                    prev_x.clone_from(x);
                    prev_mu = mu;
                    *x = trial;
                    mu = next;
                    dmu *= 1.5;
                }
                Outcome::Failed => {
                    dmu *= 0.5;
                    if dmu < 1e-3 {
                        return false;
                    }
                }
            }
        }
        // The last converged stage is at μ = 1, and the workspace holds its integration.
        true
    }
}

/// Solves one configuration with the given options (a convenience over [`Solver`]).
pub fn solve(
    robot: &Robot,
    config: &Configuration,
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    Solver::new(options.clone())?.solve(robot, config)
}

/// Runge–Kutta steps of one integration of `config` (validated against `robot`) over
/// [0, L] with these options (saturating): the cost of one shooting pass, known before
/// solving, so that a caller can refuse a configuration whose curvature, torsion or stiffness
/// ratios (or a tiny `max_step`) would need an impractical number of steps.
pub fn integration_steps(robot: &Robot, config: &Configuration, options: &SolverOptions) -> usize {
    let p = Problem::new(robot, config, options.max_step, options.max_step_angle);
    p.segments
        .iter()
        .fold(0usize, |total, s| total.saturating_add(s.steps))
}

/// Default start: every tube untwisted (u_z = u_z*), relative to compact tube 0.
fn default_start(p: &Problem) -> Vec<f64> {
    let n = p.n();
    if n == 0 {
        return Vec::new();
    }
    let g0 = p.untwisted_tip_angle(0);
    (1..n).map(|j| p.untwisted_tip_angle(j) - g0).collect()
}

/// Tip angles of a previous solution, relative to compact tube 0; `None` if it lacks a tube.
fn warm_start(p: &Problem, prev: &Solution) -> Option<Vec<f64>> {
    let tips = prev.tip_angles();
    if p.n() == 0 {
        return None;
    }
    let g0 = tips.get(p.active[0]).copied().flatten()?;
    let mut x = Vec::with_capacity(p.unknowns());
    for j in 1..p.n() {
        match tips.get(p.active[j]).copied().flatten() {
            Some(t) => x.push(t - g0),
            None => x.push(p.untwisted_tip_angle(j) - p.untwisted_tip_angle(0)),
        }
    }
    Some(x)
}
