//! Solving a deployment: one warm-started solve per step, with snaps detected.

use crate::geometry::wrap;
use crate::mechanics::{Equilibrium, Mechanics, Model, ModelShape, ModelSolver, SolverOptions};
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
    /// Snaps found between consecutive steps (several in one step when its bisection
    /// locates several jumps), in the order of time.
    pub snaps: Vec<Snap>,
    /// Steps that were bisected (their twist changed by more than [`SUSPECT_ANGLE`], or by
    /// that much more or less than the step before, a tube retracted during them, or the
    /// shooting Jacobian's determinant changed sign) and that the refinement showed to move
    /// continuously (no snap), 1-based.
    pub refined_steps: Vec<usize>,
    /// Steps whose check for snaps could not be finished (their bisection ran out of its
    /// budget, a refined solve failed, or the robot's shape at t = 0 could not be solved for
    /// the first step) without a jump larger than [`SNAP_ANGLE`] seen: the step grid is too
    /// coarse there to rule snaps out, 1-based. Empty when every step was checked.
    pub unresolved_steps: Vec<usize>,
    /// The stability along the run, `None` when the model has no stability test.
    pub stability: Option<RunStability>,
}

impl<S> DeploymentRun<S> {
    /// Whether the run rules snaps out: none was found and every step was checked to the end
    /// (`unresolved_steps` is empty).
    pub fn snaps_ruled_out(&self) -> bool {
        self.snaps.is_empty() && self.unresolved_steps.is_empty()
    }
}

/// A step whose twist changes by more than this (rad) is refined by bisection; a jump larger
/// than this over a sub-step of width (t_k − t_{k−1}) / 2^[`REFINE_DEPTH`] is a snap.
pub const SNAP_ANGLE: f64 = 0.25;
/// A step (or sub-step of a bisection) is bisected when a tube's twist changes over it by
/// more than this (rad), or by this much more or less than over the step before (half the
/// step it is part of, within a bisection): a jump of [`SNAP_ANGLE`] then hides in an
/// unrefined (sub-)step only behind continuous motion the other way of at least
/// `SNAP_ANGLE − SUSPECT_ANGLE` that starts within that one step.
pub const SUSPECT_ANGLE: f64 = SNAP_ANGLE / 4.0;
/// A step, or a sub-step of its bisection, that moves an input by more than this (a
/// rotation, in rad, or an extension times the robot's largest precurvature, the angle by
/// which that much tube bends) and is accepted as continuous is too coarse to rule snaps out there: a
/// jump can hide behind the continuous motion such a step allows. The step is then
/// unresolved ([`DeploymentRun::unresolved_steps`]).
pub const RESOLVED_MOTION: f64 = 0.25;
/// Bisection depth of the refinement of a step.
pub const REFINE_DEPTH: usize = 12;
/// Most extra solves the refinement may spend on one step; past it the step is reported as
/// too coarse to tell.
pub const REFINE_BUDGET: usize = 400;
/// Two solutions at the same joint values whose tip angles differ by at most this (rad)
/// are the same equilibrium (to the solver's tolerance).
const SAME_EQUILIBRIUM: f64 = 1e-6;

/// Solves every step t_k of `deployment` (validated against `robot`) under `model`, each
/// warm-started from the previous one, and looks for snaps.
pub fn run_deployment(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<DeploymentRun, DeploymentError> {
    run_model(robot, deployment, model, options, true)
}

/// [`run_deployment`] without the midpoint probe of each step ([`Walk::midpoint_agrees`])
/// and without checking the first step from the robot's first shape ([`Walk::start`]):
/// about half the solves, for a search whose trials are many and whose result is analysed
/// again with [`run_deployment`] (`optimize`).
pub(crate) fn run_deployment_unprobed(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<DeploymentRun, DeploymentError> {
    run_model(robot, deployment, model, options, false)
}

fn run_model(
    robot: &Robot,
    deployment: &Deployment,
    model: &Model,
    options: &SolverOptions,
    probe: bool,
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
    check_steps(&solver, robot, deployment)?;
    walk(&mut solver, robot, deployment, probe)
}

/// Refuses, before any step is solved, a deployment that some step of it cannot be solved
/// within the bounds checked up front (the loaded model's
/// [`LoadedSolver::check_configuration`](crate::mechanics::loaded::LoadedSolver::check_configuration):
/// its loads' bending number, the Runge–Kutta steps of one integration; docs/limits.md
/// "Loads"), naming the first such step.
fn check_steps(
    solver: &ModelSolver,
    robot: &Robot,
    deployment: &Deployment,
) -> Result<(), DeploymentError> {
    let ModelSolver::Loaded(loaded) = solver else {
        return Ok(());
    };
    let times = deployment.times();
    for (k, &t) in times.iter().enumerate() {
        let config = deployment.configuration_at(t);
        loaded
            .check_configuration(robot, &config)
            .map_err(|source| DeploymentError::Step {
                step: k + 1,
                steps: times.len(),
                t,
                source,
            })?;
    }
    Ok(())
}

/// Solves every step t_k of `deployment` with the model `mechanics`, each warm-started from
/// the previous one, and looks for snaps (docs/stability.md, "Snaps along a deployment").
pub fn run_deployment_with<M: Mechanics>(
    mechanics: &mut M,
    robot: &Robot,
    deployment: &Deployment,
) -> Result<DeploymentRun<M::Shape>, DeploymentError> {
    walk(mechanics, robot, deployment, true)
}

/// [`run_deployment_with`], the midpoint probe of each step as `probe` says.
fn walk<M: Mechanics>(
    mechanics: &mut M,
    robot: &Robot,
    deployment: &Deployment,
    probe: bool,
) -> Result<DeploymentRun<M::Shape>, DeploymentError> {
    deployment.validate(robot, "deployment.")?;
    let times = deployment.times();
    let mut walk = Walk {
        mechanics,
        robot,
        deployment,
        probe,
        snaps: Vec::new(),
        refined_steps: Vec::new(),
        unresolved_steps: Vec::new(),
        last_change: None,
    };
    let start = match probe {
        true => times.first().and_then(|&t1| walk.start(t1)),
        false => None,
    };
    let mut configurations: Vec<Configuration> = Vec::with_capacity(times.len());
    let mut solutions: Vec<M::Shape> = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        let config = deployment.configuration_at(t);
        let result = match (solutions.last(), configurations.last()) {
            (Some(prev), Some(prev_config)) => {
                walk.mechanics.solve_warm(robot, &config, prev, prev_config)
            }
            _ => walk.mechanics.solve(robot, &config),
        };
        let direct = result.map_err(|source| DeploymentError::Step {
            step: k + 1,
            steps: times.len(),
            t,
            source,
        })?;
        let from = match k {
            0 => start.as_ref().map(|(a, t0)| (a.as_ref(), *t0)),
            _ => Some((solutions.last(), times[k - 1])),
        };
        let sol = match from {
            None => direct,
            Some((None, _)) => {
                walk.unresolved_steps.push(k + 1);
                direct
            }
            Some((Some(prev), t0)) => walk.check(k + 1, prev, [t0, t], direct),
        };
        configurations.push(config);
        solutions.push(sol);
    }
    let stability = run_stability(&solutions);
    Ok(DeploymentRun {
        times,
        configurations,
        solutions,
        snaps: walk.snaps,
        refined_steps: walk.refined_steps,
        unresolved_steps: walk.unresolved_steps,
        stability,
    })
}

/// What the check for snaps keeps while a deployment is solved step by step.
struct Walk<'a, M: Mechanics> {
    mechanics: &'a mut M,
    robot: &'a Robot,
    deployment: &'a Deployment,
    /// Whether each steady step is probed at its midpoint ([`Walk::midpoint_agrees`]).
    probe: bool,
    snaps: Vec<Snap>,
    refined_steps: Vec<usize>,
    unresolved_steps: Vec<usize>,
    /// The change of the tubes' twist over the last step, when it moved continuously: what
    /// the next step's change is compared with.
    last_change: Option<Vec<Option<f64>>>,
}

impl<M: Mechanics> Walk<'_, M> {
    /// The shape the first step, [0, `t1`], is checked from, and its time: the robot at
    /// t = 0, or where it is empty there, at the first t = m·t1/2^[`REFINE_DEPTH`] where it
    /// has a length (a snap as it comes out is then found too); `None` when it is empty until
    /// the last of those, and the shape `None` when it could not be solved (the step is then
    /// unresolved).
    fn start(&mut self, t1: f64) -> Option<(Option<M::Shape>, f64)> {
        let parts = 1usize << REFINE_DEPTH;
        let t0 = (0..parts)
            .map(|m| t1 * m as f64 / parts as f64)
            .find(|&t| self.deployment.configuration_at(t).robot_length() > 0.0)?;
        let config = self.deployment.configuration_at(t0);
        Some((self.mechanics.solve(self.robot, &config).ok(), t0))
    }

    /// Whether the solution at the step's midpoint, warm-started from `prev` (at t0), moved
    /// from it steadily ([`suspect`] against half the step's `change`): a direct solve can
    /// land on another equilibrium whose twist is close to `prev`'s while the robot's own
    /// branch moves fast (or ends at a fold) within the step, and its midpoint then shows it.
    /// One solve per step; a failed solve disagrees.
    fn midpoint_agrees(
        &mut self,
        prev: &M::Shape,
        [t0, t]: [f64; 2],
        change: &[Option<f64>],
    ) -> bool {
        let tm = 0.5 * (t0 + t);
        let config = self.deployment.configuration_at(tm);
        let from = self.deployment.configuration_at(t0);
        let Ok(mid) = self.mechanics.solve_warm(self.robot, &config, prev, &from) else {
            return false;
        };
        let half: Vec<Option<f64>> = change.iter().map(|c| c.map(|v| 0.5 * v)).collect();
        !suspect(prev, &mid, &twist_changes(prev, &mid), Some(&half))
    }

    /// Checks step `step` (1-based) over `[t0, t]` from `prev` (the solution at t0) to
    /// `direct` (its solve at t) for snaps: a suspect step ([`suspect`]) is bisected, and the
    /// refined path's end replaces `direct` when it is another equilibrium (the direct solve
    /// jumped). The snaps found, or the step as refined or unresolved, are recorded.
    fn check(
        &mut self,
        step: usize,
        prev: &M::Shape,
        [t0, t]: [f64; 2],
        direct: M::Shape,
    ) -> M::Shape {
        let change = twist_changes(prev, &direct);
        let steady = !suspect(prev, &direct, &change, self.last_change.as_deref());
        if steady && (!self.probe || self.midpoint_agrees(prev, [t0, t], &change)) {
            if self.motion(t0, t) > RESOLVED_MOTION {
                self.unresolved_steps.push(step);
            }
            self.last_change = Some(change);
            return direct;
        }
        self.bisect(step, prev, [t0, t], direct, &change)
    }

    /// The largest change of an input over [`ta`, `tb`]: of a rotation (rad), or of an
    /// extension times the largest precurvature of the robot's tubes (the angle by which
    /// that much tube bends).
    fn motion(&self, ta: f64, tb: f64) -> f64 {
        let (a, b) = (
            self.deployment.configuration_at(ta),
            self.deployment.configuration_at(tb),
        );
        input_motion(self.robot, &a, &b)
    }

    /// The bisection of a suspect step ([`Refine`]): the refined path's end replaces
    /// `direct` when it is another equilibrium (the direct solve jumped); the snaps it
    /// located are recorded, or the step as refined (continuous) or unresolved (the
    /// bisection could not finish, or accepted a sub-step that moves an input by more than
    /// [`RESOLVED_MOTION`]).
    fn bisect(
        &mut self,
        step: usize,
        prev: &M::Shape,
        [t0, t]: [f64; 2],
        direct: M::Shape,
        change: &[Option<f64>],
    ) -> M::Shape {
        let mut refine = Refine {
            mechanics: &mut *self.mechanics,
            robot: self.robot,
            deployment: self.deployment,
            budget: REFINE_BUDGET,
            located: Vec::new(),
            failed: false,
            coarse: false,
        };
        let end = refine.split(prev, t0, t, 0, change);
        let (located, failed, coarse) = (refine.located, refine.failed, refine.coarse);
        let sol = match end {
            Some(end) if !same_equilibrium(&end, &direct) => end,
            _ => direct,
        };
        let jump = largest(&twist_changes(prev, &sol));
        let det = |s: &M::Shape| s.stats().jacobian_determinant;
        let sign_change = matches!((det(prev), det(&sol)), (Some(a), Some(b)) if a * b < 0.0);
        let snap = |between: [f64; 2], located_jump: f64, resolved: bool| Snap {
            step,
            t,
            jump,
            determinant_sign_change: sign_change,
            between,
            located_jump,
            resolved,
        };
        if !located.is_empty() {
            let snaps = located.iter().map(|&(a, b, j)| snap([a, b], j, !failed));
            self.snaps.extend(snaps);
        } else if failed && largest(change) > SNAP_ANGLE {
            self.snaps.push(snap([t0, t], largest(change), false));
        }
        if failed || coarse {
            self.unresolved_steps.push(step);
        } else if located.is_empty() {
            self.refined_steps.push(step);
        }
        self.last_change = located.is_empty().then(|| twist_changes(prev, &sol));
        sol
    }
}

/// [`Walk::motion`] between two configurations of `robot`.
fn input_motion(robot: &Robot, a: &Configuration, b: &Configuration) -> f64 {
    let kappa = robot
        .tubes()
        .iter()
        .map(|t| t.precurvature.max_curvature())
        .fold(0.0, f64::max);
    let largest = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let rotation = largest(a.rotation.values(), b.rotation.values());
    rotation.max(kappa * largest(&a.extension, &b.extension))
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

/// The bisection of one step (docs/stability.md, "Snaps along a deployment"):
/// warm-started solves at the midpoints of every suspect sub-step ([`suspect`], its change
/// compared with half its parent's), down to [`REFINE_DEPTH`] levels; a jump larger than
/// [`SNAP_ANGLE`] that survives to the last level is a snap.
struct Refine<'a, M: Mechanics> {
    mechanics: &'a mut M,
    robot: &'a Robot,
    deployment: &'a Deployment,
    /// Solves left.
    budget: usize,
    /// Every jump that survived every level: (t_a, t_b, jump), in the order of time.
    located: Vec<(f64, f64, f64)>,
    /// Whether a solve failed or the budget ran out.
    failed: bool,
    /// Whether a sub-step that moves an input by more than [`RESOLVED_MOTION`] was accepted
    /// as continuous.
    coarse: bool,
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

    /// The solution at `tb` reached from `a` (at `ta`) through refined sub-steps, `expected`
    /// the change the sub-step would have if the motion were steady (half its parent's).
    fn path(
        &mut self,
        a: &M::Shape,
        ta: f64,
        tb: f64,
        depth: usize,
        expected: &[Option<f64>],
    ) -> Option<M::Shape> {
        let b = self.solve(a, ta, tb)?;
        let change = twist_changes(a, &b);
        if !suspect(a, &b, &change, Some(expected)) {
            let (ca, cb) = (
                self.deployment.configuration_at(ta),
                self.deployment.configuration_at(tb),
            );
            self.coarse |= input_motion(self.robot, &ca, &cb) > RESOLVED_MOTION;
            return Some(b);
        }
        if depth >= REFINE_DEPTH {
            let jump = largest(&change);
            if jump > SNAP_ANGLE {
                self.located.push((ta, tb, jump));
            }
            return Some(b);
        }
        self.split(a, ta, tb, depth, &change)
    }

    /// [`Refine::path`] over the two halves of [`ta`, `tb`], whose whole changes by `change`.
    fn split(
        &mut self,
        a: &M::Shape,
        ta: f64,
        tb: f64,
        depth: usize,
        change: &[Option<f64>],
    ) -> Option<M::Shape> {
        let half: Vec<Option<f64>> = change.iter().map(|c| c.map(|v| 0.5 * v)).collect();
        let tm = 0.5 * (ta + tb);
        let m = self.path(a, ta, tm, depth + 1, &half)?;
        self.path(&m, tm, tb, depth + 1, &half)
    }
}

/// Whether the (sub-)step from `a` to `b`, over which the tubes' twist changes by `change`,
/// must be bisected: a tube's twist changes by more than [`SUSPECT_ANGLE`], or by that much
/// more or less than `expected` (the step before's change, half the parent's within a
/// bisection); a tube present at `a` has retracted at `b` (its jump there cannot be
/// measured); or the shooting Jacobian's determinant changes sign (a fold between them).
fn suspect<S: Equilibrium>(
    a: &S,
    b: &S,
    change: &[Option<f64>],
    expected: Option<&[Option<f64>]>,
) -> bool {
    let unsteady = expected.is_some_and(|e| {
        change
            .iter()
            .zip(e)
            .filter_map(|(c, e)| Some((c.as_ref()? - e.as_ref()?).abs()))
            .any(|d| d > SUSPECT_ANGLE)
    });
    let retracted = twist_angles(a)
        .iter()
        .zip(&twist_angles(b))
        .any(|(x, y)| x.is_some() && y.is_none());
    let det = |s: &S| s.stats().jacobian_determinant;
    let sign_change = matches!((det(a), det(b)), (Some(x), Some(y)) if x * y < 0.0);
    largest(change) > SUSPECT_ANGLE || unsteady || retracted || sign_change
}

/// Whether `a` and `b` (at the same joint values) are the same equilibrium: their tip
/// angles agree to [`SAME_EQUILIBRIUM`].
fn same_equilibrium<S: Equilibrium>(a: &S, b: &S) -> bool {
    a.tip_angles()
        .iter()
        .zip(&b.tip_angles())
        .all(|(x, y)| match (x, y) {
            (Some(x), Some(y)) => wrap(x - y).abs() <= SAME_EQUILIBRIUM,
            (None, None) => true,
            _ => false,
        })
}

/// The change of every tube's twist angle between two solutions (rad, wrapped), `None` for
/// a tube absent from either.
fn twist_changes<S: Equilibrium>(a: &S, b: &S) -> Vec<Option<f64>> {
    twist_angles(b)
        .iter()
        .zip(&twist_angles(a))
        .map(|(x, y)| Some(wrap(x.as_ref()? - y.as_ref()?)))
        .collect()
}

/// The largest size of the changes.
fn largest(change: &[Option<f64>]) -> f64 {
    change.iter().flatten().fold(0.0, |m, c| m.max(c.abs()))
}

/// Twist angle of every tube, ψ_i(e_i) − ψ_i(0) (`None` where the tube is absent).
fn twist_angles<S: Equilibrium>(sol: &S) -> Vec<Option<f64>> {
    sol.tip_angles()
        .iter()
        .enumerate()
        .map(|(i, tip)| Some(tip.as_ref()? - sol.psi(i, 0.0)?))
        .collect()
}
