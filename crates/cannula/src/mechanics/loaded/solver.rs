//! Newton's method on the loaded shooting residuals, started from the unloaded (torsion
//! model) equilibrium, with continuation in the load.

use super::problem::LoadedProblem;
use super::sensitivity::{sensitivity_in, Sensitivity};
use super::shooting::{residual, shoot, Grid, Pass, Workspace};
use super::solution::LoadedSolution;
use crate::mechanics::torsion::Solver;
use crate::mechanics::SolverOptions;
use crate::mechanics::{SolveError, Stats};
use crate::model::{Configuration, Loads, Robot};
use crate::numerics::newton::{Newton, NewtonSystem, Output, Progress, Resolution};

/// Loads whose dimensionless size ([`LoadedProblem`]'s Σ|F|L²/EI + |M|L/EI + |f|L³/EI)
/// is at most this are applied in one Newton solve from the unloaded equilibrium; larger
/// ones (or when that fails) by continuation in the load.
const DIRECT_LOAD: f64 = 1.0;

/// A reusable solver of the loaded model (the Cosserat rod model of concentric tubes).
#[derive(Debug, Clone)]
pub struct LoadedSolver {
    options: SolverOptions,
    loads: Loads,
    torsion: Solver,
    ws: Workspace,
    r: Vec<f64>,
    jac: Vec<f64>,
    deployment: bool,
}

impl LoadedSolver {
    /// A solver of `loads` with these options (the tolerance applies to the scaled residuals:
    /// forces × L²/EI, moments × L/EI, torsional strains × L).
    pub fn new(options: SolverOptions, loads: Loads) -> Result<Self, SolveError> {
        Ok(LoadedSolver {
            torsion: Solver::new(options.clone())?,
            options,
            loads,
            ws: Workspace::default(),
            r: Vec::new(),
            jac: Vec::new(),
            deployment: false,
        })
    }

    /// For deployments: a point force beyond the current tip is left out instead of being an
    /// error (docs/loads.md: it acts at the steps where s ≤ L(t)).
    pub fn for_deployment(mut self) -> Self {
        self.deployment = true;
        self
    }

    /// The loads.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    /// The options.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Solves from the unloaded equilibrium.
    pub fn solve(
        &mut self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<LoadedSolution, SolveError> {
        self.solve_from(robot, config, None)
    }

    /// Solves starting from `previous` (same robot and loads, nearby configuration); falls
    /// back on the cold start.
    pub fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &LoadedSolution,
    ) -> Result<LoadedSolution, SolveError> {
        self.solve_from(robot, config, Some(previous))
    }

    /// The tip compliance and actuation Jacobian of `sol`
    /// ([`super::sensitivity::sensitivity`]) in this solver's scratch space: what a loop
    /// over many equilibria should call.
    pub fn sensitivity(&mut self, sol: &LoadedSolution) -> Result<Sensitivity, SolveError> {
        sensitivity_in(sol, &mut self.ws)
    }

    fn solve_from(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: Option<&LoadedSolution>,
    ) -> Result<LoadedSolution, SolveError> {
        config.validate(robot, "")?;
        self.loads.validate(robot)?;
        if !self.deployment {
            self.loads.check_length(config.robot_length().max(0.0))?;
        }
        let o = &self.options;
        let p = LoadedProblem::new(robot, config, &self.loads, o.max_step, o.max_step_angle)?;
        let newton = Newton {
            tolerance: o.tolerance,
            max_iterations: o.max_iterations,
        };
        let mut progress = Progress::default();
        let mut stats = Stats::default();
        let mut x = Vec::new();
        let mut converged = false;
        let mut sys = System {
            p: &p,
            ws: &mut self.ws,
            r: &mut self.r,
            jac: &mut self.jac,
            integrations: 0,
            n0: (p.base_force() * p.scale_f).into(),
            full: Vec::new(),
            r_full: Vec::new(),
        };
        if let Some(xw) = previous.and_then(|prev| warm_start(&p, prev)) {
            stats.warm_started = true;
            x = xw;
            converged = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
        }
        if !converged {
            // Under a load the start need only be near (Newton follows); without one it is
            // the answer, so it is the torsion model's own.
            let unloaded = if p.load_size > 0.0 {
                self.torsion.solve_start(robot, config, &p.base)?
            } else {
                self.torsion.solve(robot, config)?
            };
            let ts = unloaded.stats();
            stats.continuation_stages = ts.continuation_stages;
            stats.restarts = ts.restarts;
            let x0: Vec<f64> = if p.unknowns() == 0 {
                Vec::new()
            } else {
                let mut x0 = vec![0.0; p.unknowns() - FIXED];
                for j in 0..p.n() {
                    x0[2 + j] = p.body_strain(robot, j, &unloaded) * p.scale_w;
                }
                x0
            };
            if p.load_size <= DIRECT_LOAD {
                x.clone_from(&x0);
                converged = newton.solve(&mut sys, &mut x, 1.0, &mut progress);
            }
            if !converged {
                x = x0;
                converged = newton.solve(&mut sys, &mut x, 0.0, &mut progress)
                    && newton.continuation(&mut sys, &mut x, &mut progress);
            }
        }
        if !converged {
            return Err(SolveError::LoadNotConverged {
                iterations: progress.iterations,
                residual: progress.residual,
                stages: progress.stages,
            });
        }
        let x = sys.full_unknowns(&x, 1.0);
        stats.iterations = progress.iterations;
        stats.integrations = sys.integrations;
        stats.steps = p.total_steps();
        stats.residual = progress.residual;
        stats.load_steps = progress.stages;
        let ws = &mut self.ws;
        let (nodes, node_s, node_seg) = (
            std::mem::take(&mut ws.nodes),
            std::mem::take(&mut ws.node_s),
            std::mem::take(&mut ws.node_seg),
        );
        Ok(LoadedSolution::new(p, nodes, node_s, node_seg, x, stats))
    }
}

/// Newton's unknowns of a previous solution (the bending moment and torsional strains at
/// s = 0), rescaled to this problem; `None` if it lacks a tube.
fn warm_start(p: &LoadedProblem, prev: &LoadedSolution) -> Option<Vec<f64>> {
    if p.unknowns() == 0 {
        return None;
    }
    let (_, m0, w) = prev.base_unknowns();
    let mut x = vec![0.0; p.unknowns() - FIXED];
    x[0] = m0[0] * p.scale_m;
    x[1] = m0[1] * p.scale_m;
    for (j, &tube) in p.base.active.iter().enumerate() {
        x[2 + j] = (*w.get(tube)?)? * p.scale_w;
    }
    Some(x)
}

/// The leading unknowns Newton's method does not solve for: the base force n(0), known in
/// closed form under dead loads ([`LoadedProblem::base_force`]); its residual n(L) = F holds
/// by construction (up to rounding).
const FIXED: usize = 3;

/// The loaded shooting problem as a [`NewtonSystem`]; μ scales every load. Its unknowns are
/// the bending moment and the torsional strains at s = 0 (n(0) = μ·`n0` is held), its
/// residuals the tip and tube-end conditions but n(L) = F.
struct System<'a> {
    p: &'a LoadedProblem,
    ws: &'a mut Workspace,
    r: &'a mut Vec<f64>,
    jac: &'a mut Vec<f64>,
    integrations: usize,
    /// The scaled base force at full load.
    n0: [f64; 3],
    /// Scratch: every unknown of the shooting.
    full: Vec<f64>,
    /// Scratch: every residual of the shooting.
    r_full: Vec<f64>,
}

impl System<'_> {
    /// Every shooting unknown (see [`LoadedProblem::unknowns`]) from Newton's at load `mu`.
    fn full_unknowns(&self, x: &[f64], mu: f64) -> Vec<f64> {
        if self.p.unknowns() == 0 {
            return Vec::new();
        }
        self.n0
            .iter()
            .map(|v| mu * v)
            .chain(x.iter().copied())
            .collect()
    }
}

impl NewtonSystem for System<'_> {
    fn unknowns(&self) -> usize {
        self.p.unknowns().saturating_sub(FIXED)
    }

    fn has_coarse(&self) -> bool {
        self.p.has_coarse_grid()
    }

    /// A residual integrates the state alone; a Jacobian 5 + N variational columns more.
    fn reuse_jacobian(&self) -> bool {
        true
    }

    fn evaluate(&mut self, x: &[f64], mu: f64, resolution: Resolution, output: Output) -> f64 {
        let grid = match resolution {
            Resolution::Fine => Grid::Fine,
            Resolution::Coarse => Grid::Coarse,
        };
        let jacobian = output == Output::Jacobian;
        let record = output == Output::Solution;
        let pass = Pass {
            grid,
            jacobian,
            extra: &[],
            record,
            cuts: false,
            positions: false,
            fixed: FIXED,
            waiting: 0,
            slides: &[],
        };
        self.full = self.full_unknowns(x, mu);
        shoot(self.p, &self.full, mu, pass, self.ws, None);
        self.integrations += 1;
        let cols = self.unknowns();
        let jac = jacobian.then_some((&mut *self.jac, cols));
        residual(self.p, self.ws, mu, &mut self.r_full, jac);
        let res = self.r_full.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let fixed = FIXED.min(self.r_full.len());
        self.r.clear();
        self.r.extend_from_slice(&self.r_full[fixed..]);
        if jacobian {
            self.jac.drain(..fixed * cols);
        }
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

impl crate::mechanics::Mechanics for LoadedSolver {
    type Shape = LoadedSolution;

    fn solve(
        &mut self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<LoadedSolution, SolveError> {
        LoadedSolver::solve(self, robot, config)
    }

    fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &LoadedSolution,
        _previous_config: &Configuration,
    ) -> Result<LoadedSolution, SolveError> {
        LoadedSolver::solve_warm(self, robot, config, previous)
    }
}
