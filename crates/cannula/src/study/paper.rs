//! The paper's study as data: the cases of Fig. 3–5 of *Can Concentric Tube Robots Follow The
//! Leader?* (Sec. V.E and VII), run in parallel, and the resulting series, with the paper's claims
//! checked against them. No plotting: `cannula reproduce` draws and writes what this computes.
//!
//! - **Fig. 3** ([`fig3_cases`]): two circular tubes (κ = 12 1/m, EI = 1 N·m², GJ = EI/1.3,
//!   0.3 m long), 12 cm of insertion of which 6 cm overlapped, aligned (Δ = ψ₂(0) − ψ₁(0) = 0)
//!   and opposed (Δ = π); and the same pair with equal helical torsion τ = 10 1/m. Each is
//!   deployed by the sequence of Sec. V.E (both tubes together to 6 cm, then the inner tube
//!   alone to 12 cm, base angles held) and analysed with [`analyze`]: E must be ≈ 0.
//! - **Fig. 4**: E against Δ for κ = 4, 8, 12 1/m: both tubes (EI = 1, ν = 0.3 so GJ = 1/1.3)
//!   inserted together from 0 to 10 cm with fixed base angles [0, Δ]; 200 steps × 1000 samples.
//!   Built as [`Sweep`]s of `deployment.waypoints.rotation[2]` over the pair file [`pair_file`].
//! - **Fig. 5**: E against insertion length ℓ from 0 to 10 cm at Δ = 160°, same curvatures: a
//!   [`Sweep`] of `deployment.waypoints[2].extension`. Each point is its own deployment to ℓ with
//!   the same steps, so its shapes are at ℓ·k/steps as the definition of E requires.
//!
//! All Fig. 4 and Fig. 5 deployments are independent jobs run at once ([`run_sweeps`]); the
//! Fig. 5 point at 10 cm is the Fig. 4 point at 160° and is computed once.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::numerics::parallel;
use nalgebra::Vector3;

use crate::analysis::ftl::{analyze, DeploymentError, ExactVerdict, FtlReport, WorstPair};
use crate::mechanics::{Model, SolverOptions};
use crate::model::Configuration;
use crate::model::Robot;
use crate::model::Tube;
use crate::model::{Deployment, Waypoint};
use crate::study::plan::{build, Strategy};
use crate::study::sweep::{
    run_sweeps, Outcome, ParamPath, Progress, Sweep, SweepError, SweepPoint,
};
use crate::study::Scenario;

mod findings;
mod scurves;
pub use findings::{
    Claim, CurveValue, Evidence, Finding, LengthCurve, Peak, SCurveSummary, Verdict, FEW_MM,
    LAMBDA_TOLERANCE, NEAR_180_DEG, PAPER_LAMBDA, QUARTER_PI_SQUARED,
};
pub use scurves::{run_scurves, SCurveError, SCurveResult, SCURVE_CURVATURE, SCURVE_OVERLAPS};

/// Bending stiffness EI of every tube of the study (N·m²).
pub const BENDING_STIFFNESS: f64 = 1.0;
/// Poisson's ratio ν of the study (Sec. VII).
pub const POISSON_RATIO: f64 = 0.3;
/// Physical length of every tube (m).
pub const TUBE_LENGTH: f64 = 0.3;
/// Curvatures of Fig. 4 and 5 (1/m).
pub const CURVATURES: [f64; 3] = [4.0, 8.0, 12.0];
/// Insertion length of Fig. 4 (m).
pub const INSERTION: f64 = 0.10;
/// Δ = ψ₂(0) − ψ₁(0) of Fig. 5 (degrees).
pub const FIG5_ANGLE_DEG: f64 = 160.0;
/// Curvature of both tubes of Fig. 3 (1/m).
pub const FIG3_CURVATURE: f64 = 12.0;
/// Total insertion of Fig. 3: the inner tube's extension (m).
pub const FIG3_LENGTH: f64 = 0.12;
/// Overlapped length of Fig. 3: the outer tube's extension (m).
pub const FIG3_OVERLAP: f64 = 0.06;
/// Precurved torsion of both helical tubes of Fig. 3b (1/m).
pub const FIG3_TORSION: f64 = 10.0;
/// E at most this (m) counts as zero (exact follow-the-leader).
pub const ZERO_ERROR: f64 = 1e-9;

/// Torsional stiffness GJ = EI/(1 + ν) of a tube of the study: J = 2I and G = E/(2(1 + ν)).
pub fn torsional_stiffness() -> f64 {
    BENDING_STIFFNESS / (1.0 + POISSON_RATIO)
}

/// One tube of the study with curvature `curvature` (1/m), circular.
pub fn tube(curvature: f64) -> Tube {
    Tube::new(
        TUBE_LENGTH,
        curvature,
        BENDING_STIFFNESS,
        torsional_stiffness(),
    )
}

/// What is computed, and how finely.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Shapes per deployment of Fig. 4 and 5.
    pub steps: usize,
    /// Samples per shape of Fig. 4 and 5.
    pub samples: usize,
    /// Curvatures of Fig. 4 and 5 (1/m).
    pub curvatures: Vec<f64>,
    /// Δ of Fig. 4 (degrees), increasing.
    pub angles_deg: Vec<f64>,
    /// Insertion lengths of Fig. 5 (m), increasing.
    pub lengths: Vec<f64>,
    /// Shapes of each Fig. 3 deployment.
    pub fig3_steps: usize,
    /// Samples per shape of each Fig. 3 deployment.
    pub fig3_samples: usize,
    /// Points of each Fig. 3 shape kept for drawing.
    pub fig3_points: usize,
    /// Points along each S-curve of [`run_scurves`].
    pub scurve_points: usize,
    /// The solver's options.
    pub solver: SolverOptions,
}

impl Settings {
    /// The paper's study: 200 steps × 1000 samples (Sec. VII); Δ every 5° from 0° to 180°
    /// with extra points near 180° (172, 174, 176, 177, 178, 179, 179.5°); ℓ every 1 cm from 0
    /// to 10 cm; Fig. 3 deployments of 120 steps × 241 samples.
    pub fn paper() -> Self {
        let mut angles: Vec<f64> = (0..=36).map(|i| 5.0 * i as f64).collect();
        angles.extend([172.0, 174.0, 176.0, 177.0, 178.0, 179.0, 179.5]);
        angles.sort_by(f64::total_cmp);
        angles.dedup();
        Settings {
            steps: 200,
            samples: 1000,
            curvatures: CURVATURES.to_vec(),
            angles_deg: angles,
            lengths: crate::study::sweep::linspace(0.0, INSERTION, 11),
            fig3_steps: 120,
            fig3_samples: 241,
            fig3_points: 241,
            scurve_points: 1000,
            solver: SolverOptions::default(),
        }
    }

    /// A quick version for tests: Δ ∈ {0, 90, 160, 180}°, ℓ ∈ {0, 2.5, 5, 7.5, 10} cm, 40 steps
    /// × 200 samples, Fig. 3 with 24 steps × 61 samples.
    pub fn quick() -> Self {
        Settings {
            steps: 40,
            samples: 200,
            angles_deg: vec![0.0, 90.0, 160.0, 180.0],
            lengths: crate::study::sweep::linspace(0.0, INSERTION, 5),
            fig3_steps: 24,
            fig3_samples: 61,
            fig3_points: 121,
            scurve_points: 200,
            ..Settings::paper()
        }
    }
}

/// The Fig. 4/5 pair file: two tubes of curvature `curvature`, inserted together from 0 to
/// 10 cm with base angles [0, 0] held fixed (waypoints t = 0: extension [0, 0], t = 1:
/// [0.1, 0.1]), `steps` shapes of `samples` samples. No `[configuration]`.
pub fn pair_file(curvature: f64, steps: usize, samples: usize) -> Scenario {
    let robot = Robot::new(vec![
        tube(curvature).with_name("inner"),
        tube(curvature).with_name("outer"),
    ])
    .expect("valid tubes");
    let at = |t: f64, e: f64| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(vec![e, e], vec![0.0, 0.0]),
    };
    Scenario {
        robot,
        model: crate::mechanics::Model::Torsion,
        configuration: None,
        deployment: Some(Deployment {
            steps,
            samples,
            waypoints: vec![at(0.0, 0.0), at(1.0, INSERTION)],
        }),
        optimize: None,
    }
}

/// The path of Δ in the pair file: ψ₂(0) in every waypoint (ψ₁(0) = 0).
pub fn angle_path() -> ParamPath {
    ParamPath::Waypoint {
        waypoint: None,
        key: crate::study::sweep::JointKey::Rotation,
        tube: Some(1),
    }
}

/// The path of the insertion length in the pair file: both extensions at the last waypoint.
pub fn length_path() -> ParamPath {
    ParamPath::Waypoint {
        waypoint: Some(1),
        key: crate::study::sweep::JointKey::Extension,
        tube: None,
    }
}

/// The Fig. 4 sweep of curvature `curvature`: Δ over `settings.angles_deg`.
pub fn fig4_sweep(settings: &Settings, curvature: f64) -> Result<Sweep, SweepError> {
    Sweep::new(
        pair_file(curvature, settings.steps, settings.samples),
        angle_path(),
        settings.angles_deg.iter().map(|a| a.to_radians()).collect(),
    )
}

/// The Fig. 5 sweep of curvature `curvature`: ℓ over `settings.lengths` at Δ = 160°.
pub fn fig5_sweep(settings: &Settings, curvature: f64) -> Result<Sweep, SweepError> {
    let base = crate::study::sweep::apply(
        &pair_file(curvature, settings.steps, settings.samples),
        &angle_path(),
        FIG5_ANGLE_DEG.to_radians(),
    )?;
    Sweep::new(base, length_path(), settings.lengths.clone())
}

/// One case of Fig. 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig3Case {
    /// A short identifier (`circular-aligned`, …), used in file columns.
    pub key: &'static str,
    /// A title for plots and tables.
    pub title: String,
    /// The tubes.
    pub robot: Robot,
    /// The final configuration: extensions [12 cm, 6 cm], base angles [0, Δ].
    pub target: Configuration,
    /// The Sec. V.E deployment reaching it.
    pub deployment: Deployment,
}

/// The four cases of Fig. 3 (a: circular aligned and opposed; b: helical, τ = 10 1/m, aligned
/// and opposed), each with its Sec. V.E deployment ([`build`] with [`Strategy::Sequential`]:
/// both tubes together to 6 cm, then the inner tube alone to 12 cm, base angles held).
pub fn fig3_cases(steps: usize, samples: usize) -> Vec<Fig3Case> {
    let mut cases = Vec::new();
    for (helical, shape) in [(false, "circular"), (true, "helical")] {
        for (delta, how) in [(0.0, "aligned"), (PI, "opposed")] {
            let t = if helical {
                tube(FIG3_CURVATURE).with_torsion(FIG3_TORSION)
            } else {
                tube(FIG3_CURVATURE)
            };
            let robot = Robot::new(vec![t.clone().with_name("inner"), t.with_name("outer")])
                .expect("valid");
            let target = Configuration::with_base_rotation(
                vec![FIG3_LENGTH, FIG3_OVERLAP],
                vec![0.0, delta],
            );
            let deployment = build(&robot, &target, Strategy::Sequential, steps, samples);
            let key = match (helical, delta == 0.0) {
                (false, true) => "circular-aligned",
                (false, false) => "circular-opposed",
                (true, true) => "helical-aligned",
                (true, false) => "helical-opposed",
            };
            let torsion = if helical {
                format!(", τ = {FIG3_TORSION} 1/m")
            } else {
                String::new()
            };
            cases.push(Fig3Case {
                key,
                title: format!(
                    "{shape}{torsion}, {how} (Δ = {}°)",
                    if delta == 0.0 { 0 } else { 180 }
                ),
                robot,
                target,
                deployment,
            });
        }
    }
    cases
}

/// The result of one Fig. 3 case.
#[derive(Debug, Clone)]
pub struct Fig3Result {
    /// The case.
    pub case: Fig3Case,
    /// E of its deployment (m).
    pub ftl_error: f64,
    /// Where E is reached.
    pub worst: Option<WorstPair>,
    /// The exact-FTL verdict of the conditions (Sec. IV–V).
    pub exact: ExactVerdict,
    /// The final shape: `fig3_points` arc lengths from 0 to 12 cm and positions.
    pub s: Vec<f64>,
    /// Positions of the final shape (m).
    pub position: Vec<Vector3<f64>>,
    /// The tip position of every step of the deployment (on the final shape when the robot
    /// follows the leader).
    pub tips: Vec<Vector3<f64>>,
    /// The overlapped length (m): s ≤ this is the two-tube part.
    pub overlap: f64,
    /// The whole analysis of its deployment (every step's solution), for drawing it.
    pub report: FtlReport,
}

/// One point of a Fig. 4 or Fig. 5 curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Δ (degrees) for Fig. 4, insertion length (m) for Fig. 5.
    pub x: f64,
    /// E (m).
    pub ftl_error: f64,
    /// Snaps found along the deployment.
    pub snaps: usize,
    /// Pairs of shapes E's metric examined sample by sample ([`FtlMetric::pairs_evaluated`](crate::analysis::ftl::FtlMetric::pairs_evaluated)):
    /// the measure of its cost, which is most of the deployment's.
    pub pairs_evaluated: usize,
    /// Pairs of shapes of non-zero length ([`FtlMetric::pairs_total`](crate::analysis::ftl::FtlMetric::pairs_total)).
    pub pairs_total: usize,
}

/// One curve of Fig. 4 or 5: one curvature.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// κ of both tubes (1/m).
    pub curvature: f64,
    /// λ of eq. 13 over the 10-cm overlap (`Robot::bifurcation_parameter(0.1)`).
    pub lambda: f64,
    /// The points, in increasing x.
    pub points: Vec<Point>,
}

impl Series {
    /// E at `x` (exactly), if the series has that point.
    pub fn at(&self, x: f64) -> Option<f64> {
        self.points.iter().find(|p| p.x == x).map(|p| p.ftl_error)
    }

    /// The point of largest E.
    pub fn peak(&self) -> Option<&Point> {
        self.points
            .iter()
            .max_by(|a, b| a.ftl_error.total_cmp(&b.ftl_error))
    }
}

/// How much was computed: counts only (the library keeps no clock; `cannula reproduce` times
/// the run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Work {
    /// Deployments of Fig. 4 and 5 computed (shared points once).
    pub deployments: usize,
    /// Equilibria solved: the steps of those deployments and of the Fig. 3 cases.
    pub solves: usize,
    /// Pairs of shapes E's metric examined sample by sample over those deployments
    /// ([`FtlMetric::pairs_evaluated`](crate::analysis::ftl::FtlMetric::pairs_evaluated)).
    pub pairs_evaluated: usize,
    /// Pairs of shapes of non-zero length over those deployments ([`FtlMetric::pairs_total`](crate::analysis::ftl::FtlMetric::pairs_total)).
    pub pairs_total: usize,
    /// Threads of the pool the study ran on (rayon's current pool; 1 without the `parallel`
    /// feature).
    pub threads: usize,
}

/// The whole study.
#[derive(Debug, Clone)]
pub struct Study {
    /// What was computed.
    pub settings: Settings,
    /// Fig. 3, in the order of [`fig3_cases`].
    pub fig3: Vec<Fig3Result>,
    /// Fig. 4: one series per curvature, x = Δ in degrees.
    pub fig4: Vec<Series>,
    /// Fig. 5: one series per curvature, x = insertion length in m.
    pub fig5: Vec<Series>,
    /// The S-curves below and above λ = π²/4 ([`run_scurves`]).
    pub scurves: Vec<SCurveResult>,
    /// How much was computed.
    pub work: Work,
}

/// Why the study failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A Fig. 4 or Fig. 5 sweep could not be built or run.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A Fig. 3 case could not be solved.
    #[error("Fig. 3, {case}: {source}")]
    Fig3 {
        /// The case's key.
        case: &'static str,
        /// The deployment's error.
        #[source]
        source: DeploymentError,
    },
    /// An S-curve could not be traced.
    #[error(transparent)]
    SCurve(#[from] SCurveError),
}

/// Runs one Fig. 3 case: [`analyze`] its deployment, and keeps the final shape and the tip
/// positions along the way.
pub fn run_fig3_case(
    case: &Fig3Case,
    points: usize,
    options: &SolverOptions,
) -> Result<Fig3Result, StudyError> {
    let report =
        analyze(&case.robot, &case.deployment, &Model::Torsion, options).map_err(|source| {
            StudyError::Fig3 {
                case: case.key,
                source,
            }
        })?;
    let last = report.run.solutions.last().expect("at least one step");
    let backbone = last.sample(points.max(2));
    let tips = report
        .run
        .solutions
        .iter()
        .map(|sol| sol.tip_position())
        .collect();
    Ok(Fig3Result {
        case: case.clone(),
        ftl_error: report.error.value,
        worst: report.error.worst,
        exact: report.exact.clone(),
        s: backbone.s,
        position: backbone.position,
        tips,
        overlap: case.target.extension[1],
        report,
    })
}

fn series(curvature: f64, points: &[SweepPoint], x: impl Fn(f64) -> f64) -> Series {
    let robot = pair_file(curvature, 1, 2).robot;
    Series {
        curvature,
        lambda: robot.bifurcation_parameter(INSERTION).expect("two tubes"),
        points: points
            .iter()
            .map(|p| {
                let Outcome::Ftl(metric) = &p.outcome else {
                    unreachable!("the paper's sweeps are deployment sweeps")
                };
                Point {
                    x: x(p.value),
                    ftl_error: metric.value,
                    snaps: p.snaps,
                    pairs_evaluated: metric.pairs_evaluated,
                    pairs_total: metric.pairs_total,
                }
            })
            .collect(),
    }
}

/// The counts of [`Work`]: distinct deployments of `sweeps` (a point two sweeps share once),
/// with their steps and metric pairs, and the steps of the Fig. 3 cases.
fn work(sweeps: &[Sweep], points: &[Vec<SweepPoint>], fig3: &[Fig3Result]) -> Work {
    let mut distinct: Vec<&Scenario> = Vec::new();
    let mut work = Work {
        solves: fig3.iter().map(|r| r.tips.len()).sum(),
        threads: parallel::threads(),
        ..Work::default()
    };
    for (s, pts) in sweeps.iter().zip(points) {
        for (v, p) in s.variants().iter().zip(pts) {
            if distinct.contains(&v) {
                continue;
            }
            distinct.push(v);
            work.deployments += 1;
            work.solves += v.deployment.as_ref().map_or(0, |d| d.steps);
            if let Outcome::Ftl(metric) = &p.outcome {
                work.pairs_evaluated += metric.pairs_evaluated;
                work.pairs_total += metric.pairs_total;
            }
        }
    }
    work
}

/// The Fig. 4 and Fig. 5 series from the points of their sweeps (Fig. 4's first, one sweep per
/// curvature each).
fn fig4_and_fig5(settings: &Settings, points: &[Vec<SweepPoint>]) -> (Vec<Series>, Vec<Series>) {
    let nk = settings.curvatures.len();
    let fig4: Vec<Series> = settings
        .curvatures
        .iter()
        .zip(&points[..nk])
        .map(|(&k, p)| series(k, p, f64::to_degrees))
        .collect();
    // Δ in degrees as listed, not as converted back from radians.
    let fig4 = fig4
        .into_iter()
        .map(|mut s| {
            for (p, &a) in s.points.iter_mut().zip(&settings.angles_deg) {
                p.x = a;
            }
            s
        })
        .collect();
    let fig5 = settings
        .curvatures
        .iter()
        .zip(&points[nk..])
        .map(|(&k, p)| series(k, p, |x| x))
        .collect();
    (fig4, fig5)
}

/// Runs the study: the Fig. 3 cases and every Fig. 4 and Fig. 5 deployment, all in parallel.
/// `progress(done, total)` counts deployments (from any thread).
pub fn run(settings: &Settings, progress: Progress<'_>) -> Result<Study, StudyError> {
    let mut sweeps = Vec::new();
    for &k in &settings.curvatures {
        sweeps.push(fig4_sweep(settings, k)?);
    }
    for &k in &settings.curvatures {
        sweeps.push(fig5_sweep(settings, k)?);
    }
    let cases = fig3_cases(settings.fig3_steps, settings.fig3_samples);
    let fig3_total = cases.len();
    let fig3_done = AtomicUsize::new(0);
    let sweep_done = AtomicUsize::new(0);
    let sweep_total = AtomicUsize::new(0);
    let report = |fig3: usize, done: usize| {
        progress(
            fig3 + done,
            fig3_total + sweep_total.load(Ordering::Relaxed),
        );
    };
    let (fig3, points) = parallel::join(
        || {
            parallel::map(&cases, |c| {
                let r = run_fig3_case(c, settings.fig3_points, &settings.solver);
                let f = fig3_done.fetch_add(1, Ordering::Relaxed) + 1;
                report(f, sweep_done.load(Ordering::Relaxed));
                r
            })
            .into_iter()
            .collect::<Result<Vec<_>, _>>()
        },
        || {
            run_sweeps(&sweeps, &settings.solver, &|done, total| {
                sweep_total.store(total, Ordering::Relaxed);
                // `done` can arrive out of order (before and after each job, from any thread).
                let done = sweep_done.fetch_max(done, Ordering::Relaxed).max(done);
                report(fig3_done.load(Ordering::Relaxed), done);
            })
        },
    );
    let fig3 = fig3?;
    let points = points?;
    let (fig4, fig5) = fig4_and_fig5(settings, &points);
    let work = work(&sweeps, &points, &fig3);
    let scurves = run_scurves(settings.scurve_points, &settings.solver)?;
    Ok(Study {
        settings: settings.clone(),
        fig3,
        fig4,
        fig5,
        scurves,
        work,
    })
}

impl Study {
    /// The Fig. 4 series of curvature `k`.
    pub fn fig4_series(&self, k: f64) -> Option<&Series> {
        self.fig4.iter().find(|s| s.curvature == k)
    }

    /// The Fig. 5 series of curvature `k`.
    pub fn fig5_series(&self, k: f64) -> Option<&Series> {
        self.fig5.iter().find(|s| s.curvature == k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_of_the_paper() {
        let r = pair_file(12.0, 1, 2).robot;
        let l = r.bifurcation_parameter(INSERTION).unwrap();
        assert!((l - 1.872).abs() < 5e-4, "{l}");
    }

    #[test]
    fn shared_point_is_the_same_file() {
        let s = Settings::quick();
        let a = fig4_sweep(&s, 12.0).unwrap();
        let b = fig5_sweep(&s, 12.0).unwrap();
        let i = s.angles_deg.iter().position(|&x| x == 160.0).unwrap();
        assert_eq!(&a.variants()[i], b.variants().last().unwrap());
    }
}
