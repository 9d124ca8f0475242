//! Solving a deployment: one warm-started solve per step, with snaps detected.

use crate::geometry::wrap;
use crate::mechanics::{Equilibrium, Mechanics, Model, ModelShape, SolverOptions};
use crate::model::Configuration;
use crate::model::Deployment;
use crate::model::Robot;
use crate::{mechanics::SolveError, model::ModelError};

/// Why a deployment could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DeploymentError {
    /// The deployment is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The solve of one step failed.
    #[error("deployment step {step} of {steps} (t = {t:.4}): {source}")]
    Step {
        /// 1-based step index k.
        step: usize,
        /// Number of steps.
        steps: usize,
        /// t_k.
        t: f64,
        /// The solver's error.
        source: SolveError,
    },
}

/// A jump of the solution between two consecutive steps that a refinement of the step does
/// not remove: the tubes snapped to another equilibrium branch (past a fold) instead of moving
/// continuously.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Snap {
    /// 1-based index of the step after the jump.
    pub step: usize,
    /// Its time t_k.
    pub t: f64,
    /// The largest change of a tube's twist angle ψ_i(e_i) − ψ_i(0) over the step (rad).
    pub jump: f64,
    /// Whether det(∂r/∂x) changed sign over the step.
    pub determinant_sign_change: bool,
    /// The times between which the jump was located by bisection of the step, [t_a, t_b]
    /// (b − a at most (t_k − t_{k−1}) / 2^[`REFINE_DEPTH`] when `resolved`).
    pub between: [f64; 2],
    /// The jump over that interval (rad): the snap itself.
    pub located_jump: f64,
    /// Whether the bisection located the jump to its full depth; `false` when the refinement
    /// budget ran out or a refined solve failed (the steps are too coarse to tell).
    pub resolved: bool,
}

/// Stability along a deployment (docs/stability.md), for models with the Jacobi test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunStability {
    /// The smallest stability measure over the steps (≤ 0: some step is unstable).
    pub least_measure: f64,
    /// 1-based step where it is reached.
    pub least_measure_step: usize,
    /// 1-based steps whose equilibrium is unstable (the deployment is on an unstable branch
    /// there: a real robot would not hold these shapes).
    pub unstable_steps: Vec<usize>,
}

/// The solved steps of a deployment, with the shapes of any model ([`ModelShape`] by
/// default).
#[derive(Debug, Clone)]
pub struct DeploymentRun<S = ModelShape> {
    /// t_k = k/steps, k = 1..steps.
    pub times: Vec<f64>,
    /// The joint values at each t_k.
    pub configurations: Vec<Configuration>,
    /// The solution at each t_k.
    pub solutions: Vec<S>,
    /// Snaps found between consecutive steps.
    pub snaps: Vec<Snap>,
    /// Steps whose twist changed by more than [`SNAP_ANGLE`] and that the refinement showed
    /// to move continuously (no snap), 1-based.
    pub refined_steps: Vec<usize>,
    /// The stability along the run, `None` when the model has no stability test.
    pub stability: Option<RunStability>,
}

/// A step whose twist changes by more than this (rad) is refined by bisection; a jump larger
/// than this over a sub-step of width (t_k − t_{k−1}) / 2^[`REFINE_DEPTH`] is a snap.
pub const SNAP_ANGLE: f64 = 0.25;
/// Bisection depth of the refinement of a step.
pub const REFINE_DEPTH: usize = 12;
/// Most extra solves the refinement may spend on one step; past it the step is reported as
/// too coarse to tell.
pub const REFINE_BUDGET: usize = 400;

/// Solves every step t_k of `deployment` (validated against `robot`) under `model`, each
/// warm-started from the previous one, and looks for snaps.
pub fn run_deployment(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<DeploymentRun, DeploymentError> {
    deployment.validate(robot, "deployment.")?;
    let mut solver = model
        .deployment_solver(options)
        .map_err(|e| DeploymentError::Step {
            step: 0,
            steps: deployment.steps,
            t: 0.0,
            source: e,
        })?;
    run_deployment_with(&mut solver, robot, deployment)
}

/// Solves every step t_k of `deployment` with the model `mechanics`, each warm-started from
/// the previous one, and looks for snaps.
pub fn run_deployment_with<M: Mechanics>(
    mechanics: &mut M,
    robot: &Robot,
    deployment: &Deployment,
) -> Result<DeploymentRun<M::Shape>, DeploymentError> {
    deployment.validate(robot, "deployment.")?;
    let times = deployment.times();
    let mut configurations = Vec::with_capacity(times.len());
    let mut solutions: Vec<M::Shape> = Vec::with_capacity(times.len());
    let mut snaps = Vec::new();
    let mut refined_steps = Vec::new();
    for (k, &t) in times.iter().enumerate() {
        let config = deployment.configuration_at(t);
        let result = match (solutions.last(), configurations.last()) {
            (Some(prev), Some(prev_config)) => {
                mechanics.solve_warm(robot, &config, prev, prev_config)
            }
            _ => mechanics.solve(robot, &config),
        };
        let step_error = |source| DeploymentError::Step {
            step: k + 1,
            steps: times.len(),
            t,
            source,
        };
        let mut sol = result.map_err(step_error)?;
        if let Some(prev) = solutions.last() {
            let jump = twist_change(prev, &sol);
            if jump > SNAP_ANGLE {
                let t0 = if k == 0 { 0.0 } else { times[k - 1] };
                let mut refine = Refine {
                    mechanics: &mut *mechanics,
                    robot,
                    deployment,
                    budget: REFINE_BUDGET,
                    worst: None,
                    failed: false,
                };
                let end = refine.path(prev, t0, t, 0);
                let (worst, failed) = (refine.worst, refine.failed);
                if let Some(end) = end {
                    sol = end;
                }
                let det = |s: &M::Shape| s.stats().jacobian_determinant;
                let sign_change = match (det(prev), det(&sol)) {
                    (Some(a), Some(b)) => a * b < 0.0,
                    _ => false,
                };
                match worst {
                    Some((ta, tb, located)) => snaps.push(Snap {
                        step: k + 1,
                        t,
                        jump: twist_change(prev, &sol),
                        determinant_sign_change: sign_change,
                        between: [ta, tb],
                        located_jump: located,
                        resolved: !failed,
                    }),
                    None if failed => snaps.push(Snap {
                        step: k + 1,
                        t,
                        jump,
                        determinant_sign_change: sign_change,
                        between: [t0, t],
                        located_jump: jump,
                        resolved: false,
                    }),
                    None => refined_steps.push(k + 1),
                }
            }
        }
        configurations.push(config);
        solutions.push(sol);
    }
    let stability = run_stability(&solutions);
    Ok(DeploymentRun {
        times,
        configurations,
        solutions,
        snaps,
        refined_steps,
        stability,
    })
}

/// The stability summary of the solved steps, when the model has a stability test.
fn run_stability<S: Equilibrium>(solutions: &[S]) -> Option<RunStability> {
    let mut out: Option<RunStability> = None;
    for (k, sol) in solutions.iter().enumerate() {
        let st = sol.stability()?;
        let o = out.get_or_insert(RunStability {
            least_measure: f64::INFINITY,
            least_measure_step: k + 1,
            unstable_steps: Vec::new(),
        });
        if st.measure < o.least_measure {
            o.least_measure = st.measure;
            o.least_measure_step = k + 1;
        }
        if !st.stable {
            o.unstable_steps.push(k + 1);
        }
    }
    out
}

/// The bisection of one step (docs/stability.md, "Snaps along a deployment"): warm-started solves at the midpoints of
/// every sub-step whose twist changes by more than [`SNAP_ANGLE`], down to
/// [`REFINE_DEPTH`] levels; a jump that survives to the last level is a snap.
struct Refine<'a, M: Mechanics> {
    mechanics: &'a mut M,
    robot: &'a Robot,
    deployment: &'a Deployment,
    /// Solves left.
    budget: usize,
    /// The largest jump that survived every level: (t_a, t_b, jump).
    worst: Option<(f64, f64, f64)>,
    /// Whether a solve failed or the budget ran out.
    failed: bool,
}

impl<M: Mechanics> Refine<'_, M> {
    /// The solution at `t` warm-started from `from`, the solution at `t_from`.
    fn solve(&mut self, from: &M::Shape, t_from: f64, t: f64) -> Option<M::Shape> {
        if self.budget == 0 {
            self.failed = true;
            return None;
        }
        self.budget -= 1;
        let config = self.deployment.configuration_at(t);
        let from_config = self.deployment.configuration_at(t_from);
        match self
            .mechanics
            .solve_warm(self.robot, &config, from, &from_config)
        {
            Ok(s) => Some(s),
            Err(_) => {
                self.failed = true;
                None
            }
        }
    }

    /// The solution at `tb` reached from `a` (at `ta`) through refined sub-steps.
    fn path(&mut self, a: &M::Shape, ta: f64, tb: f64, depth: usize) -> Option<M::Shape> {
        let b = self.solve(a, ta, tb)?;
        let jump = twist_change(a, &b);
        if jump <= SNAP_ANGLE {
            return Some(b);
        }
        if depth >= REFINE_DEPTH {
            if self.worst.map_or(true, |w| jump > w.2) {
                self.worst = Some((ta, tb, jump));
            }
            return Some(b);
        }
        let tm = 0.5 * (ta + tb);
        let m = self.path(a, ta, tm, depth + 1)?;
        self.path(&m, tm, tb, depth + 1)
    }
}

/// The largest change of a tube's twist angle between two solutions (rad), over the tubes
/// present in both.
fn twist_change<S: Equilibrium>(a: &S, b: &S) -> f64 {
    twist_angles(b)
        .iter()
        .zip(&twist_angles(a))
        .filter_map(|(x, y)| Some(wrap(x.as_ref()? - y.as_ref()?).abs()))
        .fold(0.0, f64::max)
}

/// Twist angle of every tube, ψ_i(e_i) − ψ_i(0) (`None` where the tube is absent).
fn twist_angles<S: Equilibrium>(sol: &S) -> Vec<Option<f64>> {
    sol.tip_angles()
        .iter()
        .enumerate()
        .map(|(i, tip)| Some(tip.as_ref()? - sol.psi(i, 0.0)?))
        .collect()
}
