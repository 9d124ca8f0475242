//! Newton's method on the shooting residuals, with a line search, warm starts and
//! continuation in the torsional coupling.

use std::sync::Arc;

use nalgebra::DMatrix;

use super::problem::Problem;
use super::shooting::{residual, shoot, Grid, Parts, Shot, Workspace};
use crate::mechanics::torsion::Solution;
use crate::mechanics::{SolveError, SolverOptions, Stats};
use crate::model::Configuration;
use crate::model::Robot;
use crate::numerics::newton::{Newton, NewtonSystem, Output, Progress, Resolution, COARSE_SWITCH};
use crate::numerics::parallel;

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

    /// Newton's method with this solver's tolerance and iteration limit.
    fn newton(&self) -> Newton {
        Newton {
            tolerance: self.options.tolerance,
            max_iterations: self.options.max_iterations,
        }
    }

    /// The shooting system of `p` on this solver's reusable workspace.
    fn system<'a>(&'a mut self, p: &'a Problem) -> System<'a> {
        System {
            p,
            ws: &mut self.ws,
            shot: &mut self.shot,
            r: &mut self.r,
            jac: &mut self.jac,
            integrations: 0,
        }
    }

    fn solve_from(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: Option<&Solution>,
    ) -> Result<Solution, SolveError> {
        config.validate(robot, "")?;
        let o = &self.options;
        let p = Arc::new(Problem::new(robot, config, o.max_step, o.max_step_angle)?);
        let newton = self.newton();
        let (continuation, prefer_stable) = (o.continuation, o.prefer_stable);
        let mut sys = self.system(&p);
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
            x = default_x.clone();
            converged = newton.continuation(&mut sys, &mut x, &mut progress);
        }
        let integrations = sys.integrations;
        let first = converged.then(|| {
            let stats = make_stats(&p, &progress, integrations, warm_started, sys.determinant());
            Solution::new(Arc::clone(&p), sys.ws, sys.shot, stats)
        });
        let search_wanted = match &first {
            Some(sol) => !sol.stability().stable && prefer_stable && !warm_started,
            None => continuation,
        };
        if !search_wanted {
            return first.ok_or(SolveError::NotConverged {
                iterations: progress.iterations,
                residual: progress.residual,
                lambda: robot.bifurcation_parameter(p.length),
            });
        }
        // Unstable, or no convergence: Newton from every promising point of the tip-angle
        // torus (in parallel); the stable equilibrium of least energy wins.
        let center = if converged { x } else { default_x };
        let (found, tries, iterations, integrations_search) = search(&newton, &p, &center);
        let chosen = pick(found, first);
        match chosen {
            Some(mut sol) => {
                let mut st = sol.stats().clone();
                st.iterations = progress.iterations + iterations;
                st.integrations = integrations + integrations_search;
                st.continuation_stages = progress.stages;
                st.warm_started = warm_started;
                st.restarts = tries;
                sol.set_stats(st);
                Ok(sol)
            }
            None => Err(SolveError::NotConverged {
                iterations: progress.iterations + iterations,
                residual: progress.residual,
                lambda: robot.bifurcation_parameter(p.length),
            }),
        }
    }
}

impl Solver {
    /// Newton's method on the shooting residuals of `p` (a problem built for this solver's
    /// options, whose coefficients a caller may have changed: the friction model's saturated
    /// equilibria, docs/friction.md section 5) from the relative tip angles `start`, with
    /// continuation in the coupling from `start` if that fails; no search for a stable
    /// branch. `robot` only names λ in the error.
    pub(crate) fn solve_problem(
        &mut self,
        robot: &Robot,
        p: Arc<Problem>,
        start: &[f64],
    ) -> Result<Solution, SolveError> {
        let newton = self.newton();
        let continuation = self.options.continuation;
        let mut sys = self.system(&p);
        let mut progress = Progress::default();
        let mut x = start.to_vec();
        let mut converged = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
        if !converged && continuation && p.unknowns() > 0 {
            x = start.to_vec();
            converged = newton.continuation(&mut sys, &mut x, &mut progress);
        }
        if !converged {
            return Err(SolveError::NotConverged {
                iterations: progress.iterations,
                residual: progress.residual,
                lambda: robot.bifurcation_parameter(p.length),
            });
        }
        let integrations = sys.integrations;
        let stats = make_stats(&p, &progress, integrations, true, sys.determinant());
        Ok(Solution::new(Arc::clone(&p), sys.ws, sys.shot, stats))
    }
}

impl Solver {
    /// The unloaded equilibrium as a start for the loaded model's Newton method, cheaply:
    /// Newton from the default start on the coarse grid alone (down to
    /// [`COARSE_SWITCH`]), the solution and its Jacobi test recorded on that grid. It is
    /// within the coarse grid's discretisation error of [`Solver::solve`]'s; where that
    /// Newton does not converge, or converges to an equilibrium the Jacobi test calls
    /// unstable (which `solve` would replace by a search for a stable one), or the problem
    /// has no coarser grid, this is [`Solver::solve`]. `p` is the problem of `robot` at
    /// `config` (validated) with this solver's options, built by the caller.
    pub(crate) fn solve_start(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        p: &Problem,
    ) -> Result<Solution, SolveError> {
        let o = &self.options;
        if p.unknowns() == 0 || !p.has_coarse_grid() {
            return self.solve(robot, config);
        }
        let newton = self.newton();
        let prefer_stable = o.prefer_stable;
        let mut sys = self.system(p);
        let mut progress = Progress::default();
        let mut x = default_start(p);
        let coarse = Resolution::Coarse;
        if newton.solve_on(&mut sys, &mut x, 1.0, coarse, COARSE_SWITCH, &mut progress) {
            progress.residual = sys.evaluate(&x, 1.0, coarse, Output::Solution);
            let (integrations, det) = (sys.integrations, sys.determinant());
            let stats = make_stats(p, &progress, integrations, false, det);
            let sol = Solution::new(Arc::new(p.clone()), sys.ws, sys.shot, stats);
            if sol.stability().stable || !prefer_stable {
                return Ok(sol);
            }
        }
        self.solve(robot, config)
    }
}

fn make_stats(
    p: &Problem,
    progress: &Progress,
    integrations: usize,
    warm_started: bool,
    det: Option<f64>,
) -> Stats {
    Stats {
        iterations: progress.iterations,
        integrations,
        steps: p.total_steps(),
        residual: progress.residual,
        continuation_stages: progress.stages,
        warm_started,
        jacobian_determinant: det,
        restarts: 0,
        load_steps: 0,
    }
}

/// Integrating ψ and m alone.
const TORSION: Parts = Parts {
    variational: false,
    kinematics: false,
};

/// Grid points per unknown of the tip-angle scan behind [`search`], by number of unknowns.
fn scan_points(unknowns: usize) -> usize {
    match unknowns {
        1 => 64,
        2 => 24,
        3 => 16,
        _ => 6,
    }
}

/// Most Newton starts taken from the scan.
const MAX_STARTS: usize = 48;

/// Most grid points of the finer scan [`search`] makes when the first finds no stable
/// equilibrium.
const MAX_FINE_SCAN: usize = 20_000;

/// How much finer (per dimension) the second scan of [`search`] is than the first, at most.
const FINE_FACTOR: usize = 16;

/// The search for a stable equilibrium: [`search_on`] the grid of [`scan_points`], then,
/// where that finds no stable equilibrium, on a grid up to [`FINE_FACTOR`] times as fine in
/// each dimension, of at most [`MAX_FINE_SCAN`] points (1 024 points for two tubes, 141² for
/// three, 27³ for four, 11⁴ for five, 7⁵ for six): the equilibria of a long or
/// much-twisted robot can lie closer together in the tip angles than the first grid's
/// spacing. Returns what both found (in order), the starts tried, and the Newton iterations
/// and integrations spent.
fn search(
    newton: &Newton,
    p: &Arc<Problem>,
    center: &[f64],
) -> (Vec<Solution>, usize, usize, usize) {
    let c = p.unknowns();
    if c == 0 {
        return (Vec::new(), 0, 0, 0);
    }
    let m = scan_points(c);
    let first = search_on(newton, p, center, m);
    let mut fine = FINE_FACTOR * m;
    while fine > m && fine.pow(c as u32) > MAX_FINE_SCAN {
        fine -= 1;
    }
    if fine <= m || first.0.iter().any(|s| s.stability().stable) {
        return first;
    }
    let (mut found, tries, iterations, integrations) = first;
    let second = search_on(newton, p, center, fine);
    found.extend(second.0);
    (
        found,
        tries + second.1,
        iterations + second.2,
        integrations + second.3,
    )
}

/// Scans the torus of relative tip angles around `center` on a grid of `m` points per unknown
/// (one coarse integration per grid point), takes the local minima of |r|² as starts, and
/// runs Newton from each in parallel. Returns the converged solutions (in start order), the
/// starts tried, and the Newton iterations and integrations spent.
fn search_on(
    newton: &Newton,
    p: &Arc<Problem>,
    center: &[f64],
    m: usize,
) -> (Vec<Solution>, usize, usize, usize) {
    let c = p.unknowns();
    let total = m.pow(c as u32);
    let point = |idx: usize| -> Vec<f64> {
        let mut k = idx;
        (0..c)
            .map(|d| {
                let i = k % m;
                k /= m;
                center[d] + std::f64::consts::TAU * i as f64 / m as f64
            })
            .collect()
    };
    let grid = if p.has_coarse_grid() {
        Grid::Coarse
    } else {
        Grid::Fine
    };
    let f: Vec<f64> = parallel::map_range(0..total, |idx| {
        let (mut ws, mut shot, mut r) = (Workspace::default(), Shot::default(), Vec::new());
        shoot(p, &point(idx), 1.0, TORSION, grid, &mut ws, &mut shot);
        residual(p, &shot, &mut r, None);
        let v: f64 = r.iter().map(|v| v * v).sum();
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    });
    let mut minima: Vec<usize> = (0..total)
        .filter(|&idx| f[idx].is_finite() && is_local_min(&f, idx, m, c))
        .collect();
    minima.sort_by(|&a, &b| f[a].total_cmp(&f[b]).then(a.cmp(&b)));
    minima.truncate(MAX_STARTS);
    let starts: Vec<Vec<f64>> = minima.iter().map(|&i| point(i)).collect();
    let results = parallel::map_each(&starts, |x0| {
        let (mut ws, mut shot, mut r, mut jac) = (
            Workspace::default(),
            Shot::default(),
            Vec::new(),
            Vec::new(),
        );
        let mut sys = System {
            p,
            ws: &mut ws,
            shot: &mut shot,
            r: &mut r,
            jac: &mut jac,
            integrations: 0,
        };
        let mut progress = Progress::default();
        let mut x = x0.clone();
        let ok = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
        let integrations = sys.integrations;
        let sol = ok.then(|| {
            let stats = make_stats(p, &progress, integrations, false, sys.determinant());
            Solution::new(Arc::clone(p), sys.ws, sys.shot, stats)
        });
        (sol, progress.iterations, integrations)
    });
    let iterations = results.iter().map(|r| r.1).sum();
    let integrations = results.iter().map(|r| r.2).sum::<usize>() + total;
    let found = results.into_iter().filter_map(|r| r.0).collect();
    (found, starts.len(), iterations, integrations)
}

/// Whether grid point `idx` of an `m`^`c` periodic grid is at most every neighbour's value.
fn is_local_min(f: &[f64], idx: usize, m: usize, c: usize) -> bool {
    let coords: Vec<usize> = (0..c).map(|d| (idx / m.pow(d as u32)) % m).collect();
    let neighbours = 3usize.pow(c as u32);
    (0..neighbours).all(|code| {
        let mut k = code;
        let mut j = 0;
        for (d, &x) in coords.iter().enumerate() {
            let step = k % 3;
            k /= 3;
            let xd = (x + m + step - 1) % m;
            j += xd * m.pow(d as u32);
        }
        j == idx || f[idx] <= f[j]
    })
}

/// The stable solution of least elastic energy among `found` and `first`; if none is stable,
/// `first` (the equilibrium the solve reached, flagged unstable), else the found one of least
/// energy.
fn pick(found: Vec<Solution>, first: Option<Solution>) -> Option<Solution> {
    let least = |sols: Vec<Solution>| {
        sols.into_iter()
            .map(|s| (s.elastic_energy(), s))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, s)| s)
    };
    let (stable, unstable): (Vec<Solution>, Vec<Solution>) =
        found.into_iter().partition(|s| s.stability().stable);
    if let Some(s) = least(stable) {
        return Some(s);
    }
    first.or_else(|| least(unstable))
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
        // The solution's integration carries the variational equations too: the Jacobi test
        // (docs/stability.md) reads det Z(s) at every node.
        let parts = Parts {
            variational: output != Output::Residual,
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
/// ratios (or a tiny `max_step`) would need an impractical number of steps. `usize::MAX` when
/// the problem is refused outright (more than the library's own bound,
/// [`SolveError::TooMuchWork`]).
pub fn integration_steps(robot: &Robot, config: &Configuration, options: &SolverOptions) -> usize {
    Problem::new(robot, config, options.max_step, options.max_step_angle)
        .map_or(usize::MAX, |p| p.total_steps())
}

/// Default start: every tube untwisted (u_z = u_z*), relative to compact tube 0.
pub(crate) fn default_start(p: &Problem) -> Vec<f64> {
    let n = p.n();
    if n == 0 {
        return Vec::new();
    }
    let g0 = p.untwisted_tip_angle(0);
    (1..n).map(|j| p.untwisted_tip_angle(j) - g0).collect()
}

/// Tip angles of a previous solution, relative to compact tube 0; `None` if it lacks a tube.
pub(crate) fn warm_start(p: &Problem, prev: &Solution) -> Option<Vec<f64>> {
    let tips = prev.tip_angles();
    if p.n() == 0 {
        return None;
    }
    let g0 = p.body_tip_angle(0, &tips)?;
    let mut x = Vec::with_capacity(p.unknowns());
    for j in 1..p.n() {
        match p.body_tip_angle(j, &tips) {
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
        _previous_config: &Configuration,
    ) -> Result<Solution, SolveError> {
        Solver::solve_warm(self, robot, config, previous)
    }
}
