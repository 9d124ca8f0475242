//! Follow-the-leader plans: a deployment that reaches a target configuration.

use crate::analysis::ftl::analysis::{analyze, FtlReport};
use crate::analysis::ftl::run::DeploymentError;
use crate::mechanics::{Model, SolverOptions};
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};
use crate::model::{Robot, Tube};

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

impl Plan {
    /// The comment lines of the planned input file (`cannula plan -o`, and `toml` of its JSON):
    /// where it comes from (`label`), the strategy, E ([`crate::io::text::reading_length`]),
    /// the exact-FTL verdict and its reason.
    pub fn comments(&self, label: &str) -> Vec<String> {
        let exact = if self.report.exact.possible {
            "yes"
        } else {
            "no"
        };
        vec![
            format!("Planned by `cannula plan` from {label}"),
            format!(
                "strategy: {}; E = {}; exact follow-the-leader: {exact}",
                self.strategy.name(),
                crate::io::text::reading_length(self.report.error.value),
            ),
            self.report.exact.reason.clone(),
        ]
    }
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
    let motion = Motion {
        tubes: robot.tubes(),
        target,
        strategy,
        start: target.extension.iter().map(|e| e.min(0.0)).collect(),
        lmax: target.robot_length(),
    };
    let waypoints = motion
        .breakpoints()
        .iter()
        .map(|&t| motion.waypoint(t))
        .collect();
    Deployment {
        steps,
        samples,
        waypoints,
    }
}

/// How a strategy moves the tubes from `start` (fully retracted) to the target.
struct Motion<'a> {
    tubes: &'a [Tube],
    target: &'a Configuration,
    strategy: Strategy,
    /// Extensions at t = 0: 0, or the target's where it is negative.
    start: Vec<f64>,
    /// The target's robot length.
    lmax: f64,
}

impl Motion<'_> {
    /// Extension of every tube at time t.
    fn extensions_at(&self, t: f64) -> Vec<f64> {
        let target = self.target;
        match self.strategy {
            Strategy::Together => self
                .start
                .iter()
                .zip(&target.extension)
                .map(|(a, b)| a + t * (b - a))
                .collect(),
            Strategy::Sequential => {
                let tip = t * self.lmax;
                target
                    .extension
                    .iter()
                    .zip(&self.start)
                    .map(|(&e, &a)| if e <= 0.0 { a } else { tip.min(e) })
                    .collect()
            }
        }
    }

    /// The waypoints' times, sorted and without duplicates: 0, 1, where tubes stop
    /// (sequential) and where a precurved part starts to pass s = 0.
    fn breakpoints(&self) -> Vec<f64> {
        let (target, lmax) = (self.target, self.lmax);
        let mut times = vec![0.0, 1.0];
        if lmax > 0.0 {
            if self.strategy == Strategy::Sequential {
                times.extend(
                    target
                        .extension
                        .iter()
                        .filter(|&&e| e > 0.0)
                        .map(|e| e / lmax),
                );
            }
            for i in 0..self.tubes.len() {
                self.precurvature_breaks(i, &mut times);
            }
        }
        times.retain(|t| (0.0..=1.0).contains(t));
        times.sort_by(|a, b| a.total_cmp(b));
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        times
    }

    /// Pushes the times at which a break of tube `i`'s precurvature passes s = 0: at
    /// extension = its distance from the tube's tip.
    fn precurvature_breaks(&self, i: usize, times: &mut Vec<f64>) {
        let t = &self.tubes[i];
        let (a, b) = (self.start[i], self.target.extension[i]);
        for c in t
            .precurvature
            .pieces(t.length)
            .iter()
            .skip(1)
            .map(|p| p.near)
        {
            if c > a.min(b) && c < a.max(b) {
                let tc = match self.strategy {
                    Strategy::Together => (c - a) / (b - a),
                    Strategy::Sequential => c / self.lmax,
                };
                times.push(tc);
            }
        }
    }

    /// The rotation input at extensions `ext`: the target's base angles, or its actuator
    /// angles with the twist held while a helical part passes s = 0.
    fn rotation_at(&self, ext: &[f64]) -> Rotation {
        let (tubes, target) = (self.tubes, self.target);
        match &target.rotation {
            Rotation::Base(v) => Rotation::Base(v.clone()),
            Rotation::Actuator(alpha) => {
                let held = |i: usize, e: f64| tubes[i].precurvature.held_twist(tubes[i].length, e);
                Rotation::Actuator(
                    (0..tubes.len())
                        .map(|i| alpha[i] + held(i, target.extension[i]) - held(i, ext[i]))
                        .collect(),
                )
            }
        }
    }

    /// The waypoint at time t (the target itself at t = 1).
    fn waypoint(&self, t: f64) -> Waypoint {
        if t == 1.0 {
            return Waypoint {
                t,
                configuration: self.target.clone(),
            };
        }
        let extension = self.extensions_at(t);
        let rotation = self.rotation_at(&extension);
        Waypoint {
            t,
            configuration: Configuration {
                extension,
                rotation,
            },
        }
    }
}
