//! Newton's method on the loaded shooting residuals, started from the unloaded (torsion
//! model) equilibrium, with continuation in the load.

use super::problem::LoadedProblem;
use super::sensitivity::{sensitivity_in, Sensitivity};
use super::shooting::{residual, shoot, Grid, Pass, Workspace};
use super::solution::LoadedSolution;
use crate::mechanics::torsion::Solver;
use crate::mechanics::SolverOptions;
use crate::mechanics::{LoadStop, SolveError, Stats};
use crate::model::{limits, Configuration, Loads, Robot};
use crate::numerics::newton::{
    Budget, Newton, NewtonSystem, Output, Progress, RampEnd, Resolution,
};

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

    /// The loaded solve (docs/loads.md): the input checked, the loads' size and the grid's
    /// work bounded (docs/limits.md "Loads"), then Newton from `previous` if given, else (or
    /// if that fails) from the unloaded equilibrium, directly or by continuation in the load.
    fn solve_from(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: Option<&LoadedSolution>,
    ) -> Result<LoadedSolution, SolveError> {
        let p = self.problem(robot, config)?;
        let o = &self.options;
        let newton = Newton {
            tolerance: o.tolerance,
            max_iterations: o.max_iterations,
        };
        let mut progress = Progress::default();
        let mut stats = Stats::default();
        let mut sys = System {
            p: &p,
            ws: &mut self.ws,
            r: &mut self.r,
            jac: &mut self.jac,
            integrations: 0,
            n0: (p.base_force() * p.scale_f).into(),
            full: Vec::new(),
            r_full: Vec::new(),
            work: 0,
            stage_start: 0,
        };
        let mut warm = None;
        if let Some(mut xw) = previous.and_then(|prev| warm_start(&p, prev)) {
            stats.warm_started = true;
            sys.begin_stage();
            if newton.solve(&mut sys, &mut xw, 1.0, &mut progress) {
                warm = Some(xw);
            }
        }
        let x = match warm {
            Some(x) => x,
            None => {
                let x0 = unloaded_start(&mut self.torsion, robot, config, &p, &mut stats)?;
                ramp(&newton, &mut sys, &p, x0, &mut progress)?
            }
        };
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

    /// Whether `config` can be solved within the bounds checked before anything is
    /// integrated (docs/limits.md "Loads"): the configuration, the loads (finite, point forces
    /// on the robot unless in a deployment), their bending number ([`limits::check_loads`])
    /// and the Runge–Kutta steps of one integration ([`limits::MAX_INTEGRATION_STEPS`]). A
    /// deployment checks every step with this before it solves the first.
    pub fn check_configuration(
        &self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<(), SolveError> {
        self.problem(robot, config).map(drop)
    }

    /// The loaded problem of `config`, after the checks of
    /// [`LoadedSolver::check_configuration`].
    fn problem(&self, robot: &Robot, config: &Configuration) -> Result<LoadedProblem, SolveError> {
        config.validate(robot, "")?;
        self.loads.validate(robot)?;
        if !self.deployment {
            self.loads.check_length(config.robot_length().max(0.0))?;
        }
        limits::check_loads(robot, config, &self.loads)?;
        let o = &self.options;
        let p = LoadedProblem::new(robot, config, &self.loads, o.max_step, o.max_step_angle)?;
        check_work(&p, &self.loads, robot, config)?;
        Ok(p)
    }
}

/// Refuses a problem whose grid (refined where the loads bend the robot, as well as where
/// the tubes do) needs more than [`limits::MAX_INTEGRATION_STEPS`] Runge–Kutta steps per
/// integration, naming the load with the largest bending number.
fn check_work(
    p: &LoadedProblem,
    loads: &Loads,
    robot: &Robot,
    config: &Configuration,
) -> Result<(), SolveError> {
    let steps = p.total_steps();
    if steps <= limits::MAX_INTEGRATION_STEPS {
        return Ok(());
    }
    let key = loads
        .bending_numbers(robot, &config.extension)
        .into_iter()
        .reduce(|a, b| if b.1 > a.1 { b } else { a })
        .map_or_else(|| "loads".to_owned(), |n| n.0);
    Err(SolveError::LoadTooMuchWork {
        key,
        steps: steps as f64,
        limit: limits::MAX_INTEGRATION_STEPS,
        length: p.base.length,
    })
}

/// Newton's start from the unloaded equilibrium: the torsion model's (cheaply, on its coarse
/// grid, under a load, where Newton only needs to start near; exactly without one), its
/// continuation stages and restarts recorded in `stats`.
fn unloaded_start(
    torsion: &mut Solver,
    robot: &Robot,
    config: &Configuration,
    p: &LoadedProblem,
    stats: &mut Stats,
) -> Result<Vec<f64>, SolveError> {
    let unloaded = if p.load_size > 0.0 {
        torsion.solve_start(robot, config, &p.base)?
    } else {
        torsion.solve(robot, config)?
    };
    let ts = unloaded.stats();
    stats.continuation_stages = ts.continuation_stages;
    stats.restarts = ts.restarts;
    if p.unknowns() == 0 {
        return Ok(Vec::new());
    }
    let mut x0 = vec![0.0; p.unknowns() - FIXED];
    for j in 0..p.n() {
        x0[2 + j] = p.body_strain(robot, j, &unloaded) * p.scale_w;
    }
    Ok(x0)
}

/// The loads applied from `x0` (the unloaded equilibrium's unknowns): in one Newton solve
/// when they are small ([`DIRECT_LOAD`]), else (or when that fails) Newton at zero load and
/// continuation in the load, in at most [`limits::MAX_LOAD_STAGES`] stages, each (as each
/// of the solves before them) within [`limits::MAX_LOAD_STAGE_WORK`] Runge–Kutta steps and
/// all within [`limits::MAX_LOAD_WORK`]. Fails with the load fraction reached.
fn ramp(
    newton: &Newton,
    sys: &mut System,
    p: &LoadedProblem,
    x0: Vec<f64>,
    progress: &mut Progress,
) -> Result<Vec<f64>, SolveError> {
    if p.load_size <= DIRECT_LOAD {
        let mut x = x0.clone();
        sys.begin_stage();
        if newton.solve(sys, &mut x, 1.0, progress) {
            return Ok(x);
        }
    }
    let mut x = x0;
    sys.begin_stage();
    if !newton.solve(sys, &mut x, 0.0, progress) {
        return Err(SolveError::LoadNotConverged {
            iterations: progress.iterations,
            residual: progress.residual,
            stages: progress.stages,
        });
    }
    let stages = Some(limits::MAX_LOAD_STAGES);
    let stop = match newton.continuation_within(sys, &mut x, progress, stages) {
        RampEnd::Reached => return Ok(x),
        RampEnd::StageTooShort => LoadStop::StageTooShort,
        RampEnd::Stages => LoadStop::Stages {
            limit: limits::MAX_LOAD_STAGES,
        },
        RampEnd::Iterations => LoadStop::Iterations {
            limit: newton.total_iterations(),
        },
        RampEnd::Work => LoadStop::Work {
            limit: limits::MAX_LOAD_WORK,
        },
    };
    Err(SolveError::LoadRampStopped {
        reached: progress.reached,
        residual: progress.residual,
        stages: progress.stages,
        iterations: progress.iterations,
        stop,
    })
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
    /// Runge–Kutta steps integrated so far, on either grid.
    work: usize,
    /// `work` when the current stage (or solve) began ([`NewtonSystem::begin_stage`]).
    stage_start: usize,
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
        self.work += match resolution {
            Resolution::Fine => self.p.total_steps(),
            Resolution::Coarse => self.p.segs.iter().map(|s| s.coarse_steps).sum(),
        };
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

    /// The loaded solve's work bounds: [`limits::MAX_LOAD_WORK`] Runge–Kutta steps in all,
    /// [`limits::MAX_LOAD_STAGE_WORK`] in one stage of the continuation (or one solve before
    /// it).
    fn budget(&self) -> Budget {
        if self.work >= limits::MAX_LOAD_WORK {
            Budget::Spent
        } else if self.work - self.stage_start >= limits::MAX_LOAD_STAGE_WORK {
            Budget::StageSpent
        } else {
            Budget::Left
        }
    }

    fn begin_stage(&mut self) {
        self.stage_start = self.work;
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
