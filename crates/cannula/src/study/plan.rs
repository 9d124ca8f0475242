//! Follow-the-leader plans: a deployment that reaches a target configuration.

use crate::analysis::ftl::analysis::{analyze, FtlReport};
use crate::analysis::ftl::run::DeploymentError;
use crate::mechanics::{Model, SolverOptions};
use crate::model::Robot;
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};

/// How a plan moves the tubes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Sec. V.E: all tubes advance together, then stop one after another at their targets,
    /// shortest first; the tip advances at constant speed.
    Sequential,
    /// The paper's default for approximate FTL (Sec. VII): every tube moves at once, linearly
    /// from the start to its target.
    Together,
}

impl Strategy {
    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Sequential => "sequential (Sec. V.E)",
            Strategy::Together => "together (Sec. VII)",
        }
    }
}

/// A planned deployment with its analysis.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The chosen strategy.
    pub strategy: Strategy,
    /// The chosen deployment.
    pub deployment: Deployment,
    /// Its analysis (E, exact-FTL verdict) under the model it was planned for.
    pub report: FtlReport,
    /// E of every strategy tried (m), in the order tried.
    pub candidates: Vec<(Strategy, f64)>,
}

/// Plans a deployment from fully retracted (extension 0, or the target where it is negative)
/// to `target`, with `steps` shapes of `samples` samples, under `model` (loads act at every
/// step, as in [`analyze`]). Under the torsion model, when the Sec. V.E sequence meets the
/// exact-FTL conditions it is chosen; otherwise (and always under another model, where no
/// deployment is exact: the conditions are the torsion model's) the strategy with the smaller
/// E.
///
/// Rotations hold each precurved tube's angle at s = 0: with `rotation` they are the
/// target's; with `actuator_rotation` the actuator adds τ_i per unit of insertion while the
/// precurved part of a helical tube passes s = 0, `α_i(t) = ψ_i0 − τ_i·max(0, c_i − e_i(t))`.
pub fn plan(
    robot: &Robot,
    target: &Configuration,
    steps: usize,
    samples: usize,
    model: &Model,
    options: &SolverOptions,
) -> Result<Plan, DeploymentError> {
    let prefer_exact = model.is_torsion();
    choose(robot, target, steps, samples, prefer_exact, |d| {
        analyze(robot, d, model, options)
    })
}

/// Tries the strategies in order with `analyze`, keeping the smaller E; with `prefer_exact`
/// an exact Sec. V.E sequence is chosen at once.
fn choose(
    robot: &Robot,
    target: &Configuration,
    steps: usize,
    samples: usize,
    prefer_exact: bool,
    mut analyze: impl FnMut(&Deployment) -> Result<FtlReport, DeploymentError>,
) -> Result<Plan, DeploymentError> {
    target.validate(robot, "configuration.")?;
    let mut candidates = Vec::new();
    let mut best: Option<(Strategy, Deployment, FtlReport)> = None;
    for strategy in [Strategy::Sequential, Strategy::Together] {
        let deployment = build(robot, target, strategy, steps, samples);
        let report = analyze(&deployment)?;
        candidates.push((strategy, report.error.value));
        let exact = prefer_exact && strategy == Strategy::Sequential && report.exact.possible;
        let better = match &best {
            None => true,
            Some((_, _, b)) => report.error.value < b.error.value,
        };
        if better || exact {
            best = Some((strategy, deployment, report));
        }
        if exact {
            break;
        }
    }
    let (strategy, deployment, report) = best.expect("at least one strategy");
    Ok(Plan {
        strategy,
        deployment,
        report,
        candidates,
    })
}

/// The waypoints of a strategy.
pub fn build(
    robot: &Robot,
    target: &Configuration,
    strategy: Strategy,
    steps: usize,
    samples: usize,
) -> Deployment {
    let tubes = robot.tubes();
    let start: Vec<f64> = target.extension.iter().map(|e| e.min(0.0)).collect();
    let lmax = target.robot_length();
    // Extension of every tube at time t.
    let ext_at = |t: f64| -> Vec<f64> {
        match strategy {
            Strategy::Together => start
                .iter()
                .zip(&target.extension)
                .map(|(a, b)| a + t * (b - a))
                .collect(),
            Strategy::Sequential => {
                let tip = t * lmax;
                target
                    .extension
                    .iter()
                    .zip(&start)
                    .map(|(&e, &a)| if e <= 0.0 { a } else { tip.min(e) })
                    .collect()
            }
        }
    };
    // Breakpoints: where tubes stop (sequential) and where a precurved part starts to pass s = 0.
    let mut times = vec![0.0, 1.0];
    if lmax > 0.0 {
        if strategy == Strategy::Sequential {
            times.extend(
                target
                    .extension
                    .iter()
                    .filter(|&&e| e > 0.0)
                    .map(|e| e / lmax),
            );
        }
        for (i, t) in tubes.iter().enumerate() {
            let (a, b) = (start[i], target.extension[i]);
            // Where a break of the precurvature passes s = 0: at extension = its distance
            // from the tube's tip.
            for c in t
                .precurvature
                .pieces(t.length)
                .iter()
                .skip(1)
                .map(|p| p.near)
            {
                if c > a.min(b) && c < a.max(b) {
                    let tc = match strategy {
                        Strategy::Together => (c - a) / (b - a),
                        Strategy::Sequential => c / lmax,
                    };
                    times.push(tc);
                }
            }
        }
    }
    times.retain(|t| (0.0..=1.0).contains(t));
    times.sort_by(|a, b| a.total_cmp(b));
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let rotation_at = |ext: &[f64]| -> Rotation {
        match &target.rotation {
            Rotation::Base(v) => Rotation::Base(v.clone()),
            Rotation::Actuator(alpha) => {
                let held = |i: usize, e: f64| tubes[i].precurvature.held_twist(e);
                Rotation::Actuator(
                    (0..tubes.len())
                        .map(|i| alpha[i] + held(i, target.extension[i]) - held(i, ext[i]))
                        .collect(),
                )
            }
        }
    };
    let waypoints = times
        .iter()
        .map(|&t| {
            if t == 1.0 {
                return Waypoint {
                    t,
                    configuration: target.clone(),
                };
            }
            let extension = ext_at(t);
            let rotation = rotation_at(&extension);
            Waypoint {
                t,
                configuration: Configuration {
                    extension,
                    rotation,
                },
            }
        })
        .collect();
    Deployment {
        steps,
        samples,
        waypoints,
    }
}
