//! The best-case follow-the-leader actuation of a tube set: the deployment that reaches a
//! target configuration with the least E of eq. 14 — the open problem at the end of the
//! paper's Sec. VI ("minimizing this error over the set of possible actuator trajectories").
//!
//! - **Variables** ([`Parametrisation`]): every tube's extension and rotation input at K
//!   interior knots at fixed times t_j = 1 − (1 − j/(K + 1))², denser towards the end (and
//!   the start's rotations, which do not change the empty robot at t = 0); extensions linear
//!   and rotations on a cubic between knots; the constraints built in: extensions within
//!   their bounds and, by default, never decreasing; rotations within
//!   `max_rotation_excursion` of the straight line from start to target; fixed rotations;
//!   the target reached exactly at t = 1.
//! - **Objective** E (eq. 14), by the code of `cannula ftl` with the metric's refinement
//!   tolerance relaxed to a relative 10⁻⁴ ([`SEARCH_TOLERANCE`]). A trial that does not
//!   converge or snaps is infeasible: it gets a large finite value and is never returned.
//! - **Method**: E is a maximum over pairs of shapes and arc lengths, so it is continuous but
//!   not smooth (its minimiser sits where several pairs tie). CMA-ES (the `cmaes` crate) uses
//!   only the ranking of its trial points, so kinks cost it nothing, and it learns the scaling
//!   and correlations of the variables (extensions and rotations, in different units, strongly
//!   coupled). A global phase at coarse resolution (`coarse_steps` × `coarse_samples`) starts
//!   from the all-together deployment (x = 0) with IPOP restarts; a local phase at full
//!   resolution restarts CMA-ES from the best coarse point with a tenth of the step. Every
//!   reported E is then recomputed by [`analyze`], the code path of `cannula ftl`.
//! - **Result** ([`Optimized`]): the best deployment found, never worse than the two
//!   baselines — all tubes together at the target's angles (the paper's Fig. 4 deployment) and
//!   the [`plan`] deployment: when one of them is better, it is returned, and
//!   [`Optimized::origin`] says so.
//!
//! Deterministic for a given seed and thread count (the trial points of one generation are
//! evaluated in parallel, and collected in order).

mod method;
mod objective;
mod parametrisation;
mod settings;

pub use objective::{INFEASIBLE, SEARCH_TOLERANCE};
pub use parametrisation::{Parametrisation, KNOT_SPACING, SCHEDULE_POINTS};
pub use settings::{OptimizeSettings, SettingError};

use crate::analysis::ftl::analysis::{analyze, FtlReport};
use crate::analysis::ftl::run::DeploymentError;
use crate::mechanics::{Model, SolverOptions};
use crate::model::{Configuration, Deployment, ModelError, Robot};
use crate::study::plan::{build, plan, Strategy};

use std::sync::atomic::Ordering;

use method::{cmaes_phase, Best};
use objective::Objective;

/// Why no optimised deployment could be produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimizeError {
    /// A setting is out of range.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// The target or the start is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Neither the search nor the baselines gave a deployment without a failed step or a snap.
    #[error("no feasible deployment: every trial failed to converge or snapped ({trials} trials; the all-together deployment: {together})")]
    Infeasible {
        /// Trials evaluated.
        trials: usize,
        /// What happened to the all-together deployment.
        together: String,
    },
}

/// Where the returned deployment comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The search.
    Search,
    /// The all-together baseline was better than anything the search found.
    Together,
    /// The `plan` baseline was better than anything the search found.
    Plan,
}

/// The phase of the search, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Global phase, coarse resolution.
    Global,
    /// Local refinement, full resolution.
    Refine,
}

/// A progress report, after each generation of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The phase.
    pub phase: Phase,
    /// Evaluations of E spent so far (both phases).
    pub evaluations: usize,
    /// The budget.
    pub budget: usize,
    /// The best E of the phase so far (m), at the phase's resolution.
    pub best: f64,
}

/// E of the two baselines at full resolution (m), and why a baseline is not among the
/// deployments the result is chosen from.
#[derive(Debug, Clone, PartialEq)]
pub struct Baselines {
    /// All tubes together at the target's angles (the paper's Fig. 4 deployment); `None`
    /// where it fails or snaps.
    pub together: Option<f64>,
    /// The [`plan`] deployment; `None` where it could not be planned or solved. Given even
    /// when it snaps, though it is then excluded ([`plan_excluded`](Self::plan_excluded)).
    pub plan: Option<f64>,
    /// Why the all-together deployment is not a candidate (`snaps at t = …`, or the error of
    /// its failed step); `None` when it is.
    pub together_excluded: Option<String>,
    /// Why the plan deployment is not a candidate: `snaps at t = …` (its E above is that of
    /// shapes a real robot would jump between, so the result may be worse than it), or the
    /// error; `None` when it is a candidate.
    pub plan_excluded: Option<String>,
}

/// The optimised deployment, its analysis and the search's counters.
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The deployment (from the start to the target, `steps` × `samples`).
    pub deployment: Deployment,
    /// Its analysis by [`analyze`], as `cannula ftl` gives it.
    pub report: FtlReport,
    /// E of eq. 14 of [`deployment`](Self::deployment) (m): `report.error.value`.
    pub ftl_error: f64,
    /// Where the deployment comes from.
    pub origin: Origin,
    /// E of the baselines.
    pub baseline: Baselines,
    /// E evaluations of the search (coarse and full resolution; within the budget).
    pub evaluations: usize,
    /// Of which at coarse resolution.
    pub coarse_evaluations: usize,
    /// Trials found infeasible (failed steps, snaps).
    pub infeasible: usize,
    /// The best E of the global phase, at coarse resolution (m).
    pub coarse_error: f64,
    /// The knot times of the search (the deployment's waypoints there are its knots; the
    /// others sample the rotations' cubic); empty when a baseline is returned.
    pub knot_times: Vec<f64>,
}

/// The deployment from fully retracted (extension 0, or the target's where it is negative)
/// to `target` with the least E (eq. 14) that the search finds, with `settings`' defaults for
/// everything else: see [`optimize_with`].
pub fn optimize(
    robot: &Robot,
    target: &Configuration,
    settings: &OptimizeSettings,
    model: &Model,
    options: &SolverOptions,
) -> Result<Optimized, OptimizeError> {
    optimize_with(robot, target, None, settings, model, options, &|_| {})
}

/// Checks the start against the target: same rotation input and, insertion only, no
/// extension above the target's.
fn check_start(
    robot: &Robot,
    start: &Configuration,
    target: &Configuration,
    insertion_only: bool,
) -> Result<(), ModelError> {
    start.validate(robot, "deployment.waypoints[1].")?;
    if start.rotation.key() != target.rotation.key() {
        return Err(ModelError::Deployment {
            key: format!("deployment.waypoints[1].{}", start.rotation.key()),
            problem: format!(
                "the start must give the same rotation input as the target's `{}`",
                target.rotation.key()
            ),
        });
    }
    for (i, (a, b)) in start.extension.iter().zip(&target.extension).enumerate() {
        if insertion_only && a > b {
            return Err(ModelError::JointValue {
                key: "deployment.waypoints[1].extension".into(),
                index: i,
                problem: format!(
                    "{a} is beyond the target's {b}; insertion only (`optimize.insertion_only`) cannot retract"
                ),
            });
        }
    }
    Ok(())
}

/// Analyses a deployment; `None` (with the reason) if it fails or snaps.
fn feasible(
    robot: &Robot,
    d: &Deployment,
    model: &Model,
    options: &SolverOptions,
) -> Result<FtlReport, String> {
    match analyze(robot, d, model, options) {
        Ok(r) if r.run.snaps.is_empty() => Ok(r),
        Ok(r) => Err(snaps_reason(&r)),
        Err(e) => Err(e.to_string()),
    }
}

/// `snaps at t = …`: why a deployment that snaps is infeasible, at its snaps' located
/// times (the middle of the interval each was located in; 4 decimals).
fn snaps_reason(r: &FtlReport) -> String {
    let times: Vec<String> = r
        .run
        .snaps
        .iter()
        .map(|s| format!("{:.4}", 0.5 * (s.between[0] + s.between[1])))
        .collect();
    format!("snaps at t = {}", times.join(", "))
}

/// Share of a level's budget spent on the rotations alone (extensions held at the level's
/// start) before all variables move together: the rotations carry most of the gain (the
/// base angles are what lets the tubes keep their shape), and a search over fewer variables
/// converges in fewer evaluations.
const ROTATION_SHARE: f64 = 0.6;

/// K of the levels of the global phase: 1, 3, 7, … (each knot grid within the next) below
/// `knots`, then `knots`.
fn levels(knots: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut k = 1;
    while k < knots {
        out.push(k);
        k = 2 * k + 1;
    }
    out.push(knots);
    out
}

/// The global phase at coarse resolution: CMA-ES on K = 1, 3, 7, … knots up to K, each level
/// starting from the previous level's best (the same deployment on the finer knot grid) and
/// the first from the all-together deployment (x = 0), the budget shared in proportion to the
/// levels' dimensions. Returns the best point for K knots, the evaluations and the infeasible
/// trials.
fn global_phase(search: &Search, param: &Parametrisation, budget: usize) -> (Best, usize, usize) {
    let ks = levels(search.settings.knots);
    let params: Vec<Parametrisation> = ks.iter().map(|&k| param.with_knots(k)).collect();
    let total: usize = params.iter().map(|p| p.dimension().max(1)).sum();
    let (mut used, mut infeasible) = (0, 0);
    let mut best = Best {
        x: vec![0.0; params[0].dimension()],
        value: INFEASIBLE,
    };
    for (l, p) in params.iter().enumerate() {
        let share = budget * p.dimension().max(1) / total;
        let share = if l + 1 == params.len() {
            budget - used
        } else {
            share
        };
        let x0 = if l == 0 {
            best.x.clone()
        } else {
            p.lift(&params[l - 1], &best.x)
        };
        if share == 0 {
            best = Best {
                x: x0,
                value: INFEASIBLE,
            };
            continue;
        }
        let (level_best, count, level_infeasible) = global_level(search, p, l, x0, share, used);
        best = level_best;
        used += count;
        infeasible += level_infeasible;
    }
    (best, used, infeasible)
}

/// Level `l` of the global phase on the knots of `p` from `x0`, within `share` evaluations
/// (`before` spent by the earlier levels): CMA-ES on the rotations alone (a
/// [`ROTATION_SHARE`] of the share, extensions held), then on everything. Returns the best
/// point, the evaluations and the infeasible trials.
fn global_level(
    search: &Search,
    p: &Parametrisation,
    l: usize,
    x0: Vec<f64>,
    share: usize,
    before: usize,
) -> (Best, usize, usize) {
    let settings = search.settings;
    let coarse = Objective::new(
        search.robot,
        p,
        search.model,
        search.options,
        settings.coarse_steps,
        settings.coarse_samples,
    );
    let v0 = coarse.penalised(&x0);
    let report = |_: usize, value: f64| {
        (search.progress)(&Progress {
            phase: Phase::Global,
            evaluations: before + coarse.count(),
            budget: settings.budget,
            best: value,
        })
    };
    let seed = settings.seed.wrapping_add(1000 * (l as u64 + 1));
    // Rotations first (extensions held), then everything from there.
    let head = p.extension_variables();
    let rotations = if head < p.dimension() {
        ((share - 1) as f64 * ROTATION_SHARE) as usize
    } else {
        0
    };
    let start = Best { x: x0, value: v0 };
    let best = cmaes_phase(
        &coarse,
        &start,
        settings.step_size,
        rotations,
        seed,
        head,
        &report,
    );
    let rest = (share - 1).saturating_sub(coarse.count() - 1);
    let best = cmaes_phase(
        &coarse,
        &best,
        settings.step_size,
        rest,
        seed + 1,
        0,
        &report,
    );
    let infeasible = coarse.infeasible.load(Ordering::Relaxed);
    (best, coarse.count(), infeasible)
}

/// What every phase of one optimisation shares: the robot, its model and options, the
/// settings and the progress callback.
struct Search<'a> {
    robot: &'a Robot,
    settings: &'a OptimizeSettings,
    model: &'a Model,
    options: &'a SolverOptions,
    progress: &'a (dyn Fn(&Progress) + Sync),
}

/// The refinement at full resolution from the global phase's `best` (after
/// `coarse_evaluations`), within `budget` evaluations, with a tenth of the step. Returns the
/// refined point, the evaluations and the infeasible trials.
fn refine_phase(
    search: &Search,
    param: &Parametrisation,
    best: &Best,
    budget: usize,
    coarse_evaluations: usize,
) -> (Best, usize, usize) {
    let settings = search.settings;
    let fine = Objective::new(
        search.robot,
        param,
        search.model,
        search.options,
        settings.steps,
        settings.samples,
    );
    let v = fine.penalised(&best.x);
    let report = |used: usize, value: f64| {
        (search.progress)(&Progress {
            phase: Phase::Refine,
            evaluations: coarse_evaluations + used + 1,
            budget: settings.budget,
            best: value,
        })
    };
    let refined = cmaes_phase(
        &fine,
        &Best {
            x: best.x.clone(),
            value: v,
        },
        settings.step_size / 10.0,
        budget.saturating_sub(1),
        settings.seed.wrapping_add(1),
        0,
        &report,
    );
    let infeasible = fine.infeasible.load(Ordering::Relaxed);
    (refined, fine.count(), infeasible)
}

/// A deployment the result may be: where it comes from, the deployment, its analysis.
type Candidate = (Origin, Deployment, FtlReport);

/// The candidate of least E; the first of equal ones (the search's, then the baselines in
/// order).
fn least(candidates: Vec<Candidate>) -> Option<Candidate> {
    candidates.into_iter().reduce(|a, b| {
        if b.2.error.value < a.2.error.value {
            b
        } else {
            a
        }
    })
}

/// The default start: fully retracted (extension min(0, target)) at the target's rotations.
fn retracted(target: &Configuration) -> Configuration {
    Configuration {
        extension: target.extension.iter().map(|e| e.min(0.0)).collect(),
        rotation: target.rotation.clone(),
    }
}

/// The baselines at full resolution, through the code path of `cannula ftl`, and those of
/// them that are candidates (neither failing nor snapping), in the order together, plan.
fn baselines(
    search: &Search,
    target: &Configuration,
) -> (Baselines, Vec<Candidate>, Result<FtlReport, String>) {
    let (robot, model, options) = (search.robot, search.model, search.options);
    let (steps, samples) = (search.settings.steps, search.settings.samples);
    let together_d = build(robot, target, Strategy::Together, steps, samples);
    let together = feasible(robot, &together_d, model, options);
    let planned = plan(robot, target, steps, samples, model, options)
        .map_err(|e: DeploymentError| e.to_string());
    let mut candidates = Vec::new();
    if let Ok(r) = &together {
        candidates.push((Origin::Together, together_d, r.clone()));
    }
    let plan_excluded = match planned.as_ref() {
        Ok(p) if p.report.run.snaps.is_empty() => None,
        Ok(p) => Some(snaps_reason(&p.report)),
        Err(e) => Some(e.clone()),
    };
    let baseline = Baselines {
        together: together.as_ref().ok().map(|r| r.error.value),
        plan: planned.as_ref().ok().map(|p| p.report.error.value),
        together_excluded: together.as_ref().err().cloned(),
        plan_excluded,
    };
    if let Ok(p) = planned {
        if p.report.run.snaps.is_empty() {
            candidates.push((Origin::Plan, p.deployment, p.report));
        }
    }
    (baseline, candidates, together)
}

/// The least-E deployment from `start` (default: fully retracted, extension
/// min(0, target), at the target's rotations) to `target`; when the robot is empty at the
/// start (every extension ≤ 0), the start's rotations are variables too, by the method of the
/// [module documentation](self), reporting after each generation to `progress`.
///
/// The returned E is never above either baseline's when that baseline is a candidate: it
/// neither fails nor snaps ([`Baselines::plan_excluded`]; a plan that snaps has an E but is
/// not a deployment the robot follows, so the result may be worse than it).
pub fn optimize_with(
    robot: &Robot,
    target: &Configuration,
    start: Option<&Configuration>,
    settings: &OptimizeSettings,
    model: &Model,
    options: &SolverOptions,
    progress: &(dyn Fn(&Progress) + Sync),
) -> Result<Optimized, OptimizeError> {
    settings.validate(robot)?;
    target.validate(robot, "configuration.")?;
    let start = start.cloned().unwrap_or_else(|| retracted(target));
    check_start(robot, &start, target, settings.insertion_only)?;
    // The coarse phase is never finer than the result.
    let settings = &OptimizeSettings {
        coarse_steps: settings.coarse_steps.min(settings.steps),
        coarse_samples: settings.coarse_samples.min(settings.samples),
        ..settings.clone()
    };
    let search = Search {
        robot,
        settings,
        model,
        options,
        progress,
    };
    // The start's rotation does not change an empty robot: a variable then.
    let free_start = start.robot_length() <= 0.0;
    let param = Parametrisation::new(robot, &start, target, free_start, settings);
    let budget = settings.budget;
    let fine_budget = ((budget as f64 * settings.refine_share).round() as usize).min(budget);
    let (best, coarse_evaluations, coarse_infeasible) =
        global_phase(&search, &param, budget - fine_budget);
    let (refined, fine_evaluations, fine_infeasible) =
        refine_phase(&search, &param, &best, fine_budget, coarse_evaluations);
    let evaluations = coarse_evaluations + fine_evaluations;
    let infeasible = coarse_infeasible + fine_infeasible;
    let mut candidates: Vec<Candidate> = Vec::new();
    if refined.value < objective::INFEASIBLE {
        let d = param.deployment(&refined.x, settings.steps, settings.samples);
        if let Ok(r) = feasible(robot, &d, model, options) {
            candidates.push((Origin::Search, d, r));
        }
    }
    let (baseline, others, together) = baselines(&search, target);
    candidates.extend(others);
    let Some((origin, deployment, report)) = least(candidates) else {
        return Err(OptimizeError::Infeasible {
            trials: evaluations,
            together: together.err().unwrap_or_default(),
        });
    };
    let knot_times = if origin == Origin::Search {
        param.times()
    } else {
        Vec::new()
    };
    Ok(Optimized {
        knot_times,
        ftl_error: report.error.value,
        deployment,
        report,
        origin,
        baseline,
        evaluations,
        coarse_evaluations,
        infeasible,
        coarse_error: best.value,
    })
}
