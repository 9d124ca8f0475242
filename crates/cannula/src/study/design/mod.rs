//! `cannula design` (Sec. V.F): choosing catalog tubes, their stop lengths and a rotation so
//! that a follow-the-leader deployment puts the tip on a target, clear of obstacles and
//! inside a lumen.
//!
//! The method (docs/design.md):
//! 1. **Tube sets** ([`tube_sets`]): every ordered set of 1 to `max_tubes` catalog tubes that
//!    nests and can follow the leader exactly (Sec. V.D, VI) — at most one precurved tube, or
//!    coplanar circular tubes, or helices of equal torsion — with each choice of relative
//!    angle (0 or π).
//! 2. **Closed form** ([`crate::geometry::helix`]): under the Sec. V.E sequence no tube
//!    twists, so the shape is a chain of helix segments (eq. 1 and 9 integrated exactly);
//!    the stop lengths that put the tip on the target are solved on it (module `solve`),
//!    the rotation about z then fixes the azimuth.
//! 3. **Screening and ranking** ([`rank`]): tip and direction error, clearance from
//!    obstacles and the lumen (counting the tubes' outer radius), λ of eq. 13 for opposed
//!    pairs. Tube sets are searched in parallel.
//! 4. **Check** ([`check()`]): every returned design is solved by the torsion model along its
//!    deployment, with the FTL metric and the exact-FTL conditions; the returned numbers are
//!    the solved ones.
//!
//! Because a returned design follows the leader exactly, every intermediate shape of its
//! deployment is a part of the final curve: the volume the shaft sweeps is the final curve's,
//! so clearance checked on the final curve holds for the whole deployment.

mod band;
mod check;
mod evaluate;
mod sets;
mod solve;
pub mod task;

use std::fmt;

pub use band::{band_check, BandCheck, BandFailure, BAND_SAMPLES};
pub use check::{check, is_stable, CHECK_STEP, EXACT_LIMIT};
pub use evaluate::{
    angle_between, polyline_distance, rank, Clearance, Design, Limit, Miss, CLEARANCE_STEP,
    MIN_EXTENSION, SEARCH_STEP,
};
pub use sets::{nests, tube_sets, TubeSet, MAX_SET, MAX_UNKEYED};
pub use task::{DesignOptions, DesignTask, Lumen, Obstacle, Target};

use crate::analysis::ftl::FtlReport;
use crate::mechanics::SolverOptions;
use crate::numerics::parallel;
use solve::{candidates, Goal};

/// Designs of one tube set kept for ranking (the best ones by [`rank`]).
const PER_SET: usize = 4;
/// Closed-form designs that fail the mechanics' check tried beyond `top` before giving up.
const EXTRA_CHECKS: usize = 8;

/// The outcome of a design search.
#[derive(Debug, Clone)]
pub struct DesignReport {
    /// Feasible designs checked by the mechanics, best first.
    pub designs: Vec<Design>,
    /// Tube sets searched (with their relative angles).
    pub sets: usize,
    /// Candidates found on the closed form (feasible or not).
    pub candidates: usize,
    /// The mechanics' analysis of the best design's deployment (`designs[0]`): the check's
    /// own [`FtlReport`], its solved shapes and E (eq. 14), kept for drawing it.
    pub best: FtlReport,
}

/// No design in the catalog is feasible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct NoDesign {
    /// Tube sets searched.
    pub sets: usize,
    /// Ordered sets of two or more tubes that nest.
    pub nesting: usize,
    /// `max_tubes` of the task.
    pub max_tubes: usize,
    /// The nearest miss, if any candidate was found at all.
    pub nearest: Option<Box<Design>>,
    /// The task's numbers, for the message: target tolerance, direction tolerance, clearance.
    pub limits: (f64, f64, f64),
    /// The task's obstacles' centres and radii, for the message.
    pub obstacles: Vec<Obstacle>,
}

fn mm(x: f64) -> String {
    format!("{:.3} mm", x * 1e3)
}

/// A sentence on why `miss` fails, for messages.
pub fn describe_miss(
    miss: &Miss,
    tolerance: f64,
    direction_tolerance: f64,
    clearance: f64,
    obstacles: &[Obstacle],
) -> String {
    match miss {
        Miss::Target(d) => format!(
            "its tip comes only {} from the target (tolerance {})",
            mm(*d),
            mm(tolerance)
        ),
        Miss::Clearance(c) => clearance_sentence(c, clearance, obstacles),
        Miss::Direction(e) => format!(
            "its tip tangent is {:.2}° from the wanted direction (tolerance {:.2}°)",
            e.to_degrees(),
            direction_tolerance.to_degrees()
        ),
        Miss::Stability(l, limit) => format!(
            "its tubes are opposed with λ = {l:.3}, not below π²/4 − stability_margin = {limit:.3}"
        ),
        Miss::Mechanics(why) => why.clone(),
        Miss::FrictionBand { clearance: c, t } => format!(
            "under friction, at t = {t:.4} a side of its band of reachable shapes: {}",
            clearance_sentence(c, clearance, obstacles)
        ),
    }
}

/// "it hits …" / "it keeps only … from …": what limits a clearance `c`, for messages.
fn clearance_sentence(c: &Clearance, clearance: f64, obstacles: &[Obstacle]) -> String {
    let what = match c.limit {
        Limit::Obstacle(i) => {
            let o = &obstacles[i];
            format!(
                "obstacle {} (centre [{:.4}, {:.4}, {:.4}] m, radius {})",
                i + 1,
                o.center.x,
                o.center.y,
                o.center.z,
                mm(o.radius)
            )
        }
        Limit::Lumen => "the lumen wall".to_string(),
    };
    if c.value < 0.0 {
        let verb = match c.limit {
            Limit::Obstacle(_) => "hits",
            Limit::Lumen => "crosses",
        };
        format!(
            "it {verb} {what}, {} deep at s = {} (clearance needed {})",
            mm(-c.value),
            mm(c.s),
            mm(clearance)
        )
    } else {
        format!(
            "it keeps only {} from {what} at s = {} (clearance needed {})",
            mm(c.value),
            mm(c.s),
            mm(clearance)
        )
    }
}

impl fmt::Display for NoDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "no feasible design among {} tube sets", self.sets)?;
        if self.max_tubes >= 2 && self.nesting == 0 {
            write!(
                f,
                " (no two catalog tubes nest, so only single tubes were tried)"
            )?;
        }
        match &self.nearest {
            Some(d) => {
                let (tol, dtol, clear) = self.limits;
                let m = d.miss.as_ref().map_or(String::new(), |m| {
                    describe_miss(m, tol, dtol, clear, &self.obstacles)
                });
                write!(f, "; nearest miss: tubes {}: {m}", d.names.join(", "))
            }
            None => write!(f, "; no tube set comes near the target"),
        }
    }
}

/// Every closed-form candidate of one tube set, best first, at most [`PER_SET`] (one for
/// three or four tubes: the best member of the family, refined for three).
fn search_set(task: &DesignTask, set: &TubeSet, goal: Goal) -> (Vec<Design>, usize) {
    let found = candidates(set, goal);
    let mut designs: Vec<Design> = found
        .iter()
        .filter_map(|(x, _)| evaluate::closed_form(task, set, x))
        .collect();
    let count = designs.len();
    designs.sort_by(rank);
    if set.len() >= 3 {
        designs.truncate(1);
        if let Some(best) = designs.pop() {
            designs.push(refine_family(task, set, goal, best));
        }
    } else {
        designs.truncate(PER_SET);
    }
    (designs, count)
}

/// Refines the best member of a three-tube family: finer samples of the family's parameter
/// (the length where all three overlap) around it, each continued from the best lengths, in
/// two rounds of eight times finer spacing, keeping the best by [`rank`].
fn refine_family(task: &DesignTask, set: &TubeSet, goal: Goal, mut best: Design) -> Design {
    if set.len() != 3 {
        // The four-tube family is kept at its grid's resolution.
        return best;
    }
    let mut spacing = set.caps[2] / solve::family_samples(set) as f64;
    for _ in 0..2 {
        spacing /= 8.0;
        let x0 = set.segments(&best.extension);
        for j in -8i32..=8 {
            let mut x = x0;
            x[0] = x0[0] + spacing * j as f64;
            solve::levenberg_marquardt(set, goal, &mut x, &[1, 2]);
            if let Some(d) = evaluate::closed_form(task, set, &x) {
                if rank(&d, &best).is_lt() {
                    best = d;
                }
            }
        }
    }
    best
}

/// The closed-form search: every tube set's candidates, ranked by [`rank`] (feasible ones
/// first), before any check by the mechanics.
#[derive(Debug, Clone)]
pub struct Search {
    /// The candidates, best first (at most a few per tube set).
    pub candidates: Vec<Design>,
    /// Tube sets searched (with their relative angles).
    pub sets: usize,
    /// Ordered sets of two or more tubes that nest.
    pub nesting: usize,
    /// Candidates found on the closed form before keeping the best of each set.
    pub found: usize,
}

/// Searches every tube set of the task on the closed form, in parallel (steps 1–3 of the
/// module documentation).
pub fn search(task: &DesignTask) -> Search {
    let (sets, nesting) = tube_sets(task);
    let goal = Goal::new(&task.target.point);
    let results = parallel::map(&sets, |set| search_set(task, set, goal));
    let found = results.iter().map(|(_, c)| c).sum();
    let mut candidates: Vec<Design> = results.into_iter().flat_map(|(d, _)| d).collect();
    candidates.sort_by(rank);
    Search {
        candidates,
        sets: sets.len(),
        nesting,
        found,
    }
}

/// Searches the catalog for designs reaching the task's target (see the module
/// documentation) and returns up to `top` feasible designs checked by the mechanics, best
/// first; or, when none is feasible, the nearest miss.
pub fn design(
    task: &DesignTask,
    top: usize,
    options: &SolverOptions,
) -> Result<DesignReport, NoDesign> {
    let found = search(task);
    let mut designs = Vec::new();
    let mut misses: Vec<Design> = Vec::new();
    let limit = top.max(1) + EXTRA_CHECKS;
    for (checks, d) in found.candidates.iter().enumerate() {
        if designs.len() >= top.max(1) || checks >= limit {
            break;
        }
        if d.miss.is_some() {
            misses.push(d.clone());
            break;
        }
        match check(task, d, options) {
            (checked, Some(report)) if checked.miss.is_none() => designs.push((checked, report)),
            (checked, _) => misses.push(checked),
        }
    }
    designs.sort_by(|a, b| rank(&a.0, &b.0));
    if designs.is_empty() {
        misses.sort_by(rank);
        return Err(NoDesign {
            sets: found.sets,
            nesting: found.nesting,
            max_tubes: task.design.max_tubes,
            nearest: misses.into_iter().next().map(Box::new),
            limits: (
                task.target.tolerance,
                task.target.direction_tolerance,
                task.design.clearance,
            ),
            obstacles: task.obstacles.clone(),
        });
    }
    let mut designs = designs.into_iter();
    let (first, best) = designs.next().expect("a feasible design");
    Ok(DesignReport {
        designs: std::iter::once(first)
            .chain(designs.map(|(d, _)| d))
            .collect(),
        sets: found.sets,
        candidates: found.found,
        best,
    })
}
