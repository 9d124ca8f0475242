//! The real mechanics of a design: its robot, final configuration and Sec. V.E deployment,
//! solved step by step with the FTL metric (eq. 14) and the exact-FTL conditions
//! (`analysis::ftl::analyze`), and the design's numbers recomputed on the solved backbone.

use crate::analysis::ftl::{analyze, FtlReport};
use crate::geometry::DenseCurve;
use crate::mechanics::{Equilibrium, Model, SolverOptions};
use crate::model::{Configuration, Deployment, ModelError, Robot, Waypoint};
use crate::study::design::band::band_check;
use crate::study::design::evaluate::{
    angle_between, judge, min_clearance, point_clearance, tangent, Clearance, Design, Miss,
};
use crate::study::design::task::DesignTask;

/// Arc-length step (m) of the clearance samples on the solved backbone.
pub const CHECK_STEP: f64 = 5e-6;
/// A checked design must have E of eq. 14 at most this (m).
pub const EXACT_LIMIT: f64 = 1e-9;

/// The stability test of a solved equilibrium, used for designs of three or four tubes: the Jacobi
/// (conjugate point) test of docs/stability.md, which, unlike the sign of the shooting
/// Jacobian's determinant, does not call an equilibrium with two conjugate points stable.
/// A model without the test gives false.
pub fn is_stable<S: Equilibrium>(solution: &S) -> bool {
    solution.stability().is_some_and(|st| st.stable)
}

impl Design {
    /// The design's robot: its catalog tubes, innermost first, names kept, each keyed catalog
    /// tube keyed to the next one out but the outermost (an error if they do not nest).
    pub fn robot(&self, task: &DesignTask) -> Result<Robot, ModelError> {
        let mut tubes: Vec<_> = self
            .tubes
            .iter()
            .map(|&i| task.catalog[i].clone())
            .collect();
        // A keyed catalog tube as the outermost has nothing to be keyed to: used as it is.
        if let Some(outer) = tubes.last_mut() {
            outer.key = None;
        }
        Robot::new(tubes)
    }

    /// The final joint values.
    pub fn configuration(&self) -> Configuration {
        Configuration::with_base_rotation(self.extension.clone(), self.rotation.clone())
    }

    /// The Sec. V.E deployment from every tube retracted: all tubes advance together, then
    /// the outermost stops and the rest go on, and so on, at constant tip speed; the base
    /// angles are held. Each stop is put at a time k/steps (the nearest to constant speed),
    /// so that every step moves exactly the tubes at the tip.
    pub fn deployment(&self, steps: usize, samples: usize) -> Deployment {
        let total = self.extension[0];
        let joints = |upto: f64| {
            let e = self.extension.iter().map(|&e| e.min(upto)).collect();
            Configuration::with_base_rotation(e, self.rotation.clone())
        };
        // The distinct stops before the end, in order.
        let mut stops: Vec<f64> = Vec::new();
        for &e in self.extension.iter().rev() {
            if e < total && stops.last().map_or(true, |&p| e > p) {
                stops.push(e);
            }
        }
        let times: Vec<f64> = if stops.len() < steps {
            let mut ks: Vec<usize> = Vec::with_capacity(stops.len());
            for (j, &e) in stops.iter().enumerate() {
                let k = ((e / total) * steps as f64).round() as usize;
                let lo = ks.last().map_or(1, |&p| p + 1);
                ks.push(k.clamp(lo, steps - (stops.len() - j)));
            }
            ks.iter().map(|&k| k as f64 / steps as f64).collect()
        } else {
            // Too few steps to put every stop on the grid: each at its own time.
            stops.iter().map(|&e| e / total).collect()
        };
        let mut waypoints = vec![Waypoint {
            t: 0.0,
            configuration: joints(0.0),
        }];
        for (&t, &e) in times.iter().zip(&stops) {
            waypoints.push(Waypoint {
                t,
                configuration: joints(e),
            });
        }
        waypoints.push(Waypoint {
            t: 1.0,
            configuration: joints(total),
        });
        Deployment {
            steps,
            samples,
            waypoints,
        }
    }
}

/// Clearance on a solved backbone with the tubes at `extension` (e₁ ≥ e₂ ≥ …): every tube's
/// exposed segment sampled at `CHECK_STEP`, ends included, with the outer radius of the
/// outermost tube present — the least of those samples, the first in s of equals.
///
/// Only the samples that can be least are evaluated: the clearance is 1-Lipschitz in s (a
/// distance to the backbone point, which moves at unit speed), so every [`PRUNE_STRIDE`]-th
/// sample is evaluated first, and the samples between two of them, c_a and c_b a length h
/// apart, only where (c_a + c_b − h)/2, their lower bound, is not above the least of the first
/// pass. Every skipped sample is above the least, so the result is the full scan's, to the bit.
pub(super) fn exposed_clearance(
    task: &DesignTask,
    d: &Design,
    extension: &[f64],
    sol: &impl DenseCurve,
) -> Option<crate::study::design::Clearance> {
    if task.obstacles.is_empty() && task.lumen.is_none() {
        return None;
    }
    let mut parts = Vec::with_capacity(extension.len());
    let mut start = 0.0;
    for m in (0..extension.len()).rev() {
        let end = extension[m];
        let radius = task.catalog[d.tubes[m]]
            .outer_diameter
            .map_or(0.0, |od| od / 2.0);
        let count = ((end - start) / CHECK_STEP).ceil().max(1.0) as usize;
        parts.push(Samples {
            start,
            end,
            radius,
            count,
        });
        start = end;
    }
    let value = |part: &Samples, k: usize| {
        let s = part.s(k);
        point_clearance(task, &sol.position(s), part.radius, s)
    };
    // First pass: every PRUNE_STRIDE-th sample and each part's last.
    let coarse: Vec<Vec<Option<Clearance>>> = parts
        .iter()
        .map(|part| part.coarse().map(|k| value(part, k)).collect())
        .collect();
    let least = coarse
        .iter()
        .flatten()
        .fold(None, |a, c| min_clearance(a, *c))?;
    // Second pass, in the full scan's order.
    let mut best = None;
    for (part, values) in parts.iter().zip(&coarse) {
        let marks: Vec<usize> = part.coarse().collect();
        for (i, pair) in marks.windows(2).enumerate() {
            best = min_clearance(best, values[i]);
            let (ca, cb) = (values[i].map(|c| c.value), values[i + 1].map(|c| c.value));
            let h = (part.s(pair[1]) - part.s(pair[0])) * (1.0 + 1e-9);
            let skip =
                matches!((ca, cb), (Some(a), Some(b)) if 0.5 * (a + b - h) - 1e-9 > least.value);
            if !skip {
                for k in pair[0] + 1..pair[1] {
                    best = min_clearance(best, value(part, k));
                }
            }
        }
        best = min_clearance(best, values.last().copied().flatten());
    }
    best
}

/// Samples of [`exposed_clearance`] from the tip of one tube to the next's: `count` steps of
/// `(end − start)/count`, ends included.
struct Samples {
    start: f64,
    end: f64,
    radius: f64,
    count: usize,
}

/// Samples between two evaluated first in [`exposed_clearance`] (0.5 mm at `CHECK_STEP`).
pub const PRUNE_STRIDE: usize = 100;

impl Samples {
    /// The arc length of sample k, as the full scan computes it.
    fn s(&self, k: usize) -> f64 {
        self.start + (self.end - self.start) * k as f64 / self.count as f64
    }

    /// Every [`PRUNE_STRIDE`]-th sample and the last.
    fn coarse(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.count)
            .step_by(PRUNE_STRIDE)
            .chain(std::iter::once(self.count))
    }
}

/// Solves the design's deployment and replaces its numbers by the solved ones; the design is
/// feasible after the check only if the solved tip, direction, clearance and λ meet the task,
/// the deployment follows the leader exactly by the conditions of Sec. IV–V with
/// E ≤ [`EXACT_LIMIT`], for three or four tubes every step is stable ([`is_stable`]), and,
/// under the task's `[friction]`, both sides of the band of reachable shapes keep the
/// clearance at every step ([`band_check`]).
pub fn check(
    task: &DesignTask,
    design: &Design,
    options: &SolverOptions,
) -> (Design, Option<FtlReport>) {
    let mut d = design.clone();
    let robot = match d.robot(task) {
        Ok(r) => r,
        Err(e) => {
            d.miss = Some(Miss::Mechanics(format!(
                "its tubes do not make a robot: {e}"
            )));
            return (d, None);
        }
    };
    let deployment = d.deployment(task.design.steps, task.design.samples);
    let report = match analyze(&robot, &deployment, &Model::Torsion, options) {
        Ok(r) => r,
        Err(e) => {
            d.miss = Some(Miss::Mechanics(format!(
                "the solver fails on its deployment: {e}"
            )));
            return (d, None);
        }
    };
    let Some(last) = report.run.solutions.last() else {
        d.miss = Some(Miss::Mechanics("its deployment has no step".into()));
        return (d, Some(report));
    };
    d.tip_error = (last.tip_position() - task.target.point).norm();
    d.direction_error = task
        .target
        .direction
        .map(|dir| angle_between(&tangent(&last.tip_rotation()), &dir));
    d.clearance = exposed_clearance(task, &d, &d.extension, last);
    d.bifurcation_parameter =
        robot.bifurcation_parameter(d.extension.get(1).copied().unwrap_or(0.0));
    d.checked = Some((report.error.value, report.exact.reason.clone()));
    let opposed = d.is_opposed(task);
    d.miss = judge(task, &d, opposed).or_else(|| mechanics_miss(&d, &report));
    if d.miss.is_none() && !task.friction.is_zero() {
        d.miss = friction_miss(task, &mut d, &robot, &report, options);
    }
    (d, Some(report))
}

/// Under friction, the band of reachable shapes at every step ([`band_check`]): kept in
/// `d.band`; a miss when it cannot be solved or does not keep the task's clearance.
fn friction_miss(
    task: &DesignTask,
    d: &mut Design,
    robot: &Robot,
    report: &FtlReport,
    options: &SolverOptions,
) -> Option<Miss> {
    match band_check(task, d, robot, &report.run, options) {
        Err(e) => Some(Miss::Mechanics(e.to_string())),
        Ok(band) => {
            let short = band
                .clearance
                .filter(|c| c.value < task.design.clearance)
                .map(|clearance| Miss::FrictionBand {
                    clearance,
                    t: band.clearance_t.unwrap_or(1.0),
                });
            d.band = Some(band);
            short
        }
    }
}

fn mechanics_miss(d: &Design, report: &FtlReport) -> Option<Miss> {
    if !report.exact.possible {
        return Some(Miss::Mechanics(format!(
            "the FTL check rejects its deployment: {}",
            report.exact.reason
        )));
    }
    if report.error.value.is_nan() || report.error.value > EXACT_LIMIT {
        return Some(Miss::Mechanics(format!(
            "its deployment's follow-the-leader error E = {:.3e} m is above {EXACT_LIMIT:e} m",
            report.error.value
        )));
    }
    if d.tubes.len() >= 3 {
        if let Some(k) = report.run.solutions.iter().position(|s| !is_stable(s)) {
            return Some(Miss::Mechanics(format!(
                "the solved shape is not stable at step {} of its deployment (t = {:.4})",
                k + 1,
                report.run.times[k]
            )));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design::{Lumen, Obstacle};
    use crate::Tube;
    use nalgebra::Vector3;

    /// A planar arc of curvature `kappa` from the origin along z, bending toward x.
    struct Arc {
        kappa: f64,
        length: f64,
    }

    impl DenseCurve for Arc {
        fn length(&self) -> f64 {
            self.length
        }
        fn position(&self, s: f64) -> Vector3<f64> {
            let (sn, c) = (self.kappa * s).sin_cos();
            Vector3::new((1.0 - c) / self.kappa, 0.0, sn / self.kappa)
        }
    }

    /// Every sample of [`exposed_clearance`]'s parts, evaluated.
    fn full_scan(task: &DesignTask, d: &Design, extension: &[f64], sol: &Arc) -> Option<Clearance> {
        let mut best = None;
        let mut start = 0.0;
        for m in (0..extension.len()).rev() {
            let end = extension[m];
            let radius = task.catalog[d.tubes[m]]
                .outer_diameter
                .map_or(0.0, |od| od / 2.0);
            let count = ((end - start) / CHECK_STEP).ceil().max(1.0) as usize;
            for k in 0..=count {
                let s = start + (end - start) * k as f64 / count as f64;
                best = min_clearance(best, point_clearance(task, &sol.position(s), radius, s));
            }
            start = end;
        }
        best
    }

    /// The pruned scan gives the full scan's clearance to the bit: obstacles near the arc's
    /// middle, near a tube's end, at the tip, a lumen, and an obstacle the arc touches at two
    /// points equally (the first in s is kept).
    #[test]
    fn pruned_scan_is_the_full_scan() {
        let tube = |od: f64| Tube::new(0.3, 10.0, 1.0, 1.0).with_diameters(od, od * 0.7);
        let arc = Arc {
            kappa: 10.0,
            length: 0.12,
        };
        let extension = [0.12, 0.07, 0.031];
        let mut task = DesignTask::new(
            vec![tube(0.001), tube(0.0016), tube(0.0024)],
            Vector3::zeros(),
        );
        let d = Design {
            tubes: vec![0, 1, 2],
            extension: extension.to_vec(),
            ..Design::default()
        };
        let centre = |s: f64, off: Vector3<f64>| arc.position(s) + off;
        let cases: Vec<(Vec<Obstacle>, Option<Lumen>)> = vec![
            (
                vec![Obstacle {
                    center: centre(0.05, Vector3::new(0.004, 0.0, 0.0)),
                    radius: 0.002,
                }],
                None,
            ),
            (
                vec![Obstacle {
                    center: centre(0.0701, Vector3::new(0.0, 0.003, 0.0)),
                    radius: 0.001,
                }],
                None,
            ),
            (
                vec![Obstacle {
                    center: centre(0.125, Vector3::zeros()),
                    radius: 0.004,
                }],
                None,
            ),
            (
                vec![Obstacle {
                    center: Vector3::new(0.02, 0.0, 0.03),
                    radius: 0.005,
                }],
                Some(Lumen {
                    centreline: vec![
                        Vector3::zeros(),
                        Vector3::new(0.03, 0.0, 0.06),
                        Vector3::new(0.08, 0.0, 0.09),
                    ],
                    radius: 0.012,
                }),
            ),
            // The circle's centre: every point of the arc equally far (ties everywhere).
            (
                vec![Obstacle {
                    center: Vector3::new(0.1, 0.02, 0.0),
                    radius: 0.01,
                }],
                None,
            ),
        ];
        for (obstacles, lumen) in cases {
            task.obstacles = obstacles;
            task.lumen = lumen;
            let pruned = exposed_clearance(&task, &d, &extension, &arc).unwrap();
            let full = full_scan(&task, &d, &extension, &arc).unwrap();
            assert_eq!(
                pruned.value.to_bits(),
                full.value.to_bits(),
                "{pruned:?} vs {full:?}"
            );
            assert_eq!(
                pruned.s.to_bits(),
                full.s.to_bits(),
                "{pruned:?} vs {full:?}"
            );
            assert_eq!(pruned.limit, full.limit);
        }
    }
}
