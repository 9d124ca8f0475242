//! Newton's method on the shooting residuals, with a line search, warm starts and
//! continuation in the torsional coupling.

use nalgebra::DMatrix;

use super::problem::Problem;
use super::shooting::{residual, shoot, Grid, Parts, Shot, Workspace};
use crate::mechanics::torsion::Solution;
use crate::mechanics::{SolveError, Stats};
use crate::model::Configuration;
use crate::model::Robot;
use crate::numerics::newton::{Newton, NewtonSystem, Output, Progress, Resolution};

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
        let newton = Newton {
            tolerance: o.tolerance,
            max_iterations: o.max_iterations,
        };
        let (continuation, prefer_stable) = (o.continuation, o.prefer_stable);
        let mut sys = System {
            p: &p,
            ws: &mut self.ws,
            shot: &mut self.shot,
            r: &mut self.r,
            jac: &mut self.jac,
            integrations: 0,
        };
        let mut progress = Progress::default();
        let mut warm_started = false;
        let default_x = default_start(&p);
        let mut x = default_x.clone();
        let mut converged = false;
        if let Some(xw) = previous.and_then(|prev| warm_start(&p, prev)) {
            warm_started = true;
            x = xw;
            converged = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
            if !converged {
                x = default_x.clone();
            }
        }
        if !converged {
            converged = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
        }
        if !converged && continuation && p.unknowns() > 0 {
            x = default_x;
            converged = newton.continuation(&mut sys, &mut x, &mut progress);
        }
        let not_converged = |progress: &Progress| SolveError::NotConverged {
            iterations: progress.iterations,
            residual: progress.residual,
            lambda: robot.bifurcation_parameter(p.length),
        };
        if !converged {
            return Err(not_converged(&progress));
        }
        let mut restarts = 0;
        if sys.determinant().is_some_and(|d| d <= 0.0) && prefer_stable && !warm_started {
            let found = x.clone();
            let stable =
                restart_for_stable(&newton, &mut sys, &found, &mut progress, &mut restarts);
            if stable.is_none() {
                // Back to the equilibrium first found (the workspace must hold it).
                x = found;
                if !newton.solve(&mut sys, &mut x, 1.0, &mut progress) {
                    return Err(not_converged(&progress));
                }
            }
        }
        let stats = Stats {
            iterations: progress.iterations,
            integrations: sys.integrations,
            steps: p.total_steps(),
            residual: progress.residual,
            continuation_stages: progress.stages,
            warm_started,
            jacobian_determinant: sys.determinant(),
            restarts,
        };
        Ok(Solution::new(p, &self.ws, &self.shot, stats))
    }
}

/// Newton from the equilibrium `found` with one tip angle at a time shifted by each of
/// [`RESTART_OFFSETS`], until an equilibrium with det(∂r/∂x) > 0 is found; `None` if none is.
fn restart_for_stable(
    newton: &Newton,
    sys: &mut System<'_>,
    found: &[f64],
    progress: &mut Progress,
    restarts: &mut usize,
) -> Option<Vec<f64>> {
    for offset in RESTART_OFFSETS {
        for c in 0..sys.p.unknowns() {
            let mut xr = found.to_vec();
            xr[c] += offset;
            *restarts += 1;
            if newton.solve(sys, &mut xr, 1.0, progress)
                && sys.determinant().is_some_and(|d| d > 0.0)
            {
                return Some(xr);
            }
        }
    }
    None
}

/// The shooting problem of one configuration as a [`NewtonSystem`]: unknowns are the tip
/// angles of compact tubes 1.. relative to compact tube 0, residuals the base-angle
/// differences (eq. 8), μ the torsional coupling of eq. 7.
struct System<'a> {
    p: &'a Problem,
    ws: &'a mut Workspace,
    shot: &'a mut Shot,
    r: &'a mut Vec<f64>,
    jac: &'a mut Vec<f64>,
    integrations: usize,
}

impl System<'_> {
    /// det of the last computed Jacobian; `None` without unknowns.
    fn determinant(&self) -> Option<f64> {
        let c = self.p.unknowns();
        (c > 0).then(|| DMatrix::from_row_slice(c, c, self.jac).determinant())
    }
}

impl NewtonSystem for System<'_> {
    fn unknowns(&self) -> usize {
        self.p.unknowns()
    }

    fn has_coarse(&self) -> bool {
        self.p.has_coarse_grid()
    }

    fn evaluate(&mut self, x: &[f64], mu: f64, resolution: Resolution, output: Output) -> f64 {
        let grid = match resolution {
            Resolution::Fine => Grid::Fine,
            Resolution::Coarse => Grid::Coarse,
        };
        let parts = Parts {
            variational: output == Output::Jacobian,
            kinematics: output == Output::Solution,
        };
        shoot(self.p, x, mu, parts, grid, self.ws, self.shot);
        self.integrations += 1;
        let jac = if parts.variational {
            Some(&mut *self.jac)
        } else {
            None
        };
        residual(self.p, self.shot, self.r, jac);
        let res = self.r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if res.is_nan() {
            f64::INFINITY
        } else {
            res
        }
    }

    fn residual(&self) -> &[f64] {
        self.r
    }

    fn jacobian(&self) -> &[f64] {
        self.jac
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
/// [0, L] with these options, saturating at `usize::MAX`: the cost of one shooting pass,
/// Σ_segments ⌈(s₁ − s₀)/h⌉ with h = min(`max_step`, `max_step_angle` / rate), known before
/// solving, so that a caller can refuse a configuration whose curvatures, torsions or stiffness
/// ratios (or a tiny `max_step`) would need an impractical number of steps.
pub fn integration_steps(robot: &Robot, config: &Configuration, options: &SolverOptions) -> usize {
    Problem::new(robot, config, options.max_step, options.max_step_angle).total_steps()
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

impl crate::mechanics::Mechanics for Solver {
    type Shape = Solution;

    fn solve(&mut self, robot: &Robot, config: &Configuration) -> Result<Solution, SolveError> {
        Solver::solve(self, robot, config)
    }

    fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &Solution,
    ) -> Result<Solution, SolveError> {
        Solver::solve_warm(self, robot, config, previous)
    }
}
