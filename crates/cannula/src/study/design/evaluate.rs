//! A candidate design's numbers — tip and direction errors, clearance, λ — its verdict, and
//! the ranking of designs.

use std::cmp::Ordering;
use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use crate::geometry::helix::{chain_pose, rz, Chain};
use crate::geometry::wrap;
use crate::model::bifurcation_parameter;
use crate::study::design::band::BandCheck;
use crate::study::design::sets::TubeSet;
use crate::study::design::solve::Lengths;
use crate::study::design::task::{DesignTask, Lumen};

/// Arc-length step (m) of the clearance samples on the closed-form chain during the search.
pub const SEARCH_STEP: f64 = 2.5e-4;
/// Clearances closer than this (m) rank as equal, so that fewer tubes and less curvature
/// decide between them.
pub const CLEARANCE_STEP: f64 = 5e-4;
/// A design's outermost tube must be extended at least this much (m); less is the smaller set.
pub const MIN_EXTENSION: f64 = 1e-3;

/// What limits a clearance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// Obstacle `i` (0-based) of the task.
    Obstacle(usize),
    /// The lumen wall.
    Lumen,
}

/// The smallest distance from the robot's surface to an obstacle's surface or the lumen wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// The distance (m); negative where the robot enters an obstacle or leaves the lumen.
    pub value: f64,
    /// What it is measured to.
    pub limit: Limit,
    /// Arc length where it happens (m).
    pub s: f64,
}

/// Why a design is not feasible.
#[derive(Debug, Clone, PartialEq)]
pub enum Miss {
    /// The tip does not come within tolerance of the target: its distance (m).
    Target(f64),
    /// The clearance is below `[design].clearance`.
    Clearance(Clearance),
    /// The tip tangent is this far (rad) from the wanted direction.
    Direction(f64),
    /// Opposed pair with λ not below the limit (λ, limit).
    Stability(f64, f64),
    /// The mechanics (solve and FTL check) disagree with the closed form: why.
    Mechanics(String),
    /// Under friction, a side of the band of reachable shapes keeps less than
    /// `[design].clearance` at deployment time `t` (docs/design.md, "Under friction").
    FrictionBand {
        /// The least clearance of the band.
        clearance: Clearance,
        /// The time of the step where it is least.
        t: f64,
    },
}

/// A design: tubes, joint values, and its numbers (from the closed form during the search,
/// replaced by the checked ones from the mechanics for returned designs). The default is the
/// empty design with no numbers, to be filled in field by field.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Design {
    /// Catalog indices, innermost first.
    pub tubes: Vec<usize>,
    /// Catalog names, innermost first.
    pub names: Vec<String>,
    /// Whether each tube is turned by π relative to the set's rotation.
    pub opposed: Vec<bool>,
    /// Final extensions e_i (m), e₁ ≥ e₂ ≥ … (the outermost stops first).
    pub extension: Vec<f64>,
    /// Base angles ψ_i(0) (rad), held throughout the deployment.
    pub rotation: Vec<f64>,
    /// The set's rigid rotation θ about z (rad).
    pub set_rotation: f64,
    /// Distance of the tip from the target (m).
    pub tip_error: f64,
    /// Angle of the tip tangent from the wanted direction (rad), with a direction.
    pub direction_error: Option<f64>,
    /// Clearance, with obstacles or a lumen.
    pub clearance: Option<Clearance>,
    /// λ of eq. 13 over the overlapped length, for two tubes.
    pub bifurcation_parameter: Option<f64>,
    /// ∫|κ| ds of the final curve (rad): the total turning of its tangent.
    pub total_curvature: f64,
    /// Why it is not feasible; `None` when it is.
    pub miss: Option<Miss>,
    /// The mechanics' numbers, once checked: E of eq. 14 (m) and the exact-FTL reason.
    pub checked: Option<(f64, String)>,
    /// Under the task's `[friction]`, once checked: the band of reachable shapes along the
    /// deployment ([`crate::study::design::band_check`]).
    pub band: Option<BandCheck>,
}

/// Distance from `p` to the polyline.
pub fn polyline_distance(line: &[Vector3<f64>], p: &Vector3<f64>) -> f64 {
    line.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let len2 = d.norm_squared();
            let f = if len2 > 0.0 {
                ((p - w[0]).dot(&d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (w[0] + d * f)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Clearance of one point `p` of the backbone, with tube radius `radius`, at arc length `s`.
pub fn point_clearance(
    task: &DesignTask,
    p: &Vector3<f64>,
    radius: f64,
    s: f64,
) -> Option<Clearance> {
    let mut best: Option<Clearance> = None;
    let mut consider = |value: f64, limit: Limit| {
        if !matches!(best, Some(b) if b.value <= value) {
            best = Some(Clearance { value, limit, s });
        }
    };
    for (i, o) in task.obstacles.iter().enumerate() {
        consider(
            (p - o.center).norm() - o.radius - radius,
            Limit::Obstacle(i),
        );
    }
    if let Some(Lumen {
        centreline,
        radius: r,
    }) = &task.lumen
    {
        consider(r - polyline_distance(centreline, p) - radius, Limit::Lumen);
    }
    best
}

/// The smaller of two clearances.
pub fn min_clearance(a: Option<Clearance>, b: Option<Clearance>) -> Option<Clearance> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.value < a.value { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Angle between two unit vectors (rad), accurate near 0 and π.
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The closed-form design of `set` with segment lengths `x`.
pub(crate) fn closed_form(task: &DesignTask, set: &TubeSet, x: &Lengths) -> Option<Design> {
    let n = set.len();
    let extension = set.extensions(x);
    if extension.iter().any(|e| !e.is_finite()) || extension[n - 1] < MIN_EXTENSION {
        return None;
    }
    let pieces = set.pieces(x);
    let pieces = &pieces[..n];
    let (p0, r0) = chain_pose(0.0, pieces, f64::INFINITY);
    let t = &task.target.point;
    let theta = wrap(t.y.atan2(t.x) - p0.y.atan2(p0.x));
    let turn = rz(theta);
    let tip = turn * p0;
    let tangent = turn * r0 * Vector3::z();
    let mut clearance = None;
    if !task.obstacles.is_empty() || task.lumen.is_some() {
        let mut s0 = 0.0;
        for (&len, &radius) in x.iter().zip(&set.radius).take(n) {
            let count = (len / SEARCH_STEP).ceil().max(1.0) as usize;
            for k in 0..=count {
                let s = s0 + len * k as f64 / count as f64;
                let p = turn * chain_pose(0.0, pieces, s).0;
                clearance = min_clearance(clearance, point_clearance(task, &p, radius, s));
            }
            s0 += len;
        }
    }
    let mut d = Design {
        tubes: set.tubes.clone(),
        names: set.tubes.iter().map(|&i| task.name(i)).collect(),
        opposed: set.opposed.clone(),
        rotation: if set.keyed {
            keyed_rotation(task, set, theta)
        } else {
            set.opposed
                .iter()
                .map(|&o| wrap(theta + if o { PI } else { 0.0 }))
                .collect()
        },
        extension,
        set_rotation: theta,
        tip_error: (tip - t).norm(),
        direction_error: task.target.direction.map(|d| angle_between(&tangent, &d)),
        clearance,
        bifurcation_parameter: None,
        total_curvature: (0..n).map(|m| set.k[m].abs() * x[m]).sum(),
        miss: None,
        checked: None,
        band: None,
    };
    if n == 2 && !set.keyed {
        let (a, b) = (&task.catalog[set.tubes[0]], &task.catalog[set.tubes[1]]);
        d.bifurcation_parameter = Some(bifurcation_parameter(a, b, d.extension[1]));
    }
    d.miss = judge(task, &d, set.is_opposed(task));
    Some(d)
}

/// The base angles ψ_i(0) of a keyed set turned by θ, innermost first: wrap(θ + a_i) for a
/// tube not keyed to the next one out, and ψ_{i+1} + key_angle_i for one that is, in the
/// arithmetic the configuration's check of keys uses, so that they agree exactly.
fn keyed_rotation(task: &DesignTask, set: &TubeSet, theta: f64) -> Vec<f64> {
    let n = set.len();
    let mut psi = vec![0.0; n];
    for i in (0..n).rev() {
        psi[i] = match (task.catalog[set.tubes[i]].key, i + 1 < n) {
            (Some(key), true) => psi[i + 1] + key,
            _ => wrap(theta),
        };
    }
    psi
}

/// The first condition the design's numbers fail, if any.
pub(crate) fn judge(task: &DesignTask, d: &Design, opposed: bool) -> Option<Miss> {
    if d.tip_error > task.target.tolerance {
        return Some(Miss::Target(d.tip_error));
    }
    if let Some(c) = d.clearance {
        if c.value < task.design.clearance {
            return Some(Miss::Clearance(c));
        }
    }
    if let Some(e) = d.direction_error {
        if e > task.target.direction_tolerance {
            return Some(Miss::Direction(e));
        }
    }
    if let (true, Some(l)) = (opposed, d.bifurcation_parameter) {
        let limit = PI * PI / 4.0 - task.design.stability_margin;
        if l >= limit {
            return Some(Miss::Stability(l, limit));
        }
    }
    None
}

/// How far a miss is, for finding the nearest: misses that reach the target come first.
fn miss_key(m: &Miss) -> (u8, f64) {
    match m {
        Miss::Mechanics(_) => (0, 0.0),
        Miss::Clearance(c) | Miss::FrictionBand { clearance: c, .. } => (1, -c.value),
        Miss::Direction(e) => (2, *e),
        Miss::Stability(l, _) => (3, *l),
        Miss::Target(d) => (4, *d),
    }
}

/// The ranking, best first: feasible designs before the others; among feasible designs the
/// larger clearance (in steps of [`CLEARANCE_STEP`]; under friction the band's, the least
/// over both of its sides at every step, once checked), then fewer tubes, then less total
/// curvature ∫|κ| ds, then the smaller tip error; among the others the nearest miss (reaching
/// the target before not reaching it, then by how much they miss).
pub fn rank(a: &Design, b: &Design) -> Ordering {
    match (&a.miss, &b.miss) {
        (None, Some(_)) => Ordering::Less,
        (Some(_), None) => Ordering::Greater,
        (Some(ma), Some(mb)) => {
            let (ka, kb) = (miss_key(ma), miss_key(mb));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        }
        (None, None) => {
            let step = |d: &Design| {
                d.band
                    .as_ref()
                    .map_or(d.clearance, |band| band.clearance)
                    .map_or(0.0, |c| (c.value / CLEARANCE_STEP).floor())
            };
            step(b)
                .total_cmp(&step(a))
                .then(a.tubes.len().cmp(&b.tubes.len()))
                .then(a.total_curvature.total_cmp(&b.total_curvature))
                .then(a.tip_error.total_cmp(&b.tip_error))
        }
    }
}

/// The tangent of a frame (its z axis).
pub(crate) fn tangent(r: &Matrix3<f64>) -> Vector3<f64> {
    r * Vector3::z()
}

impl Design {
    /// Whether two of its precurved tubes are opposed (their curvatures point apart).
    pub fn is_opposed(&self, task: &DesignTask) -> bool {
        TubeSet::new(task, self.tubes.clone(), self.opposed.clone()).is_opposed(task)
    }

    /// The closed-form backbone of the design (its chain of helix segments, rotated by θ):
    /// what the search uses in place of the solver.
    pub fn chain(&self, task: &DesignTask) -> Chain {
        let set = TubeSet::new(task, self.tubes.clone(), self.opposed.clone());
        let x = set.segments(&self.extension);
        let pieces = set.pieces(&x);
        Chain {
            rotation: self.set_rotation,
            pieces: pieces[..set.len()].to_vec(),
        }
    }
}
