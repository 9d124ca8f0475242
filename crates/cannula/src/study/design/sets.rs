//! The tube sets a design can use: catalog tubes that nest, that follow the leader exactly
//! (Sec. V.D, VI), with their closed-form shape as a chain of helix segments.
//!
//! A catalog tube with `keyed = true` is keyed to the next tube out of the set it is in; as
//! the outermost tube of a set it has nothing to be keyed to, and is used as it is. A set
//! with keyed tubes follows the leader exactly when one keyed
//! chain holds all its precurved tubes (docs/tubes.md, "Exact follow-the-leader"): the
//! chain turns as one and nothing twists, so on each segment the frame curvature is eq. 9's
//! weighted sum of the present tubes' precurvatures turned by their key angles — a constant
//! vector, not in one plane from segment to segment.

use nalgebra::Vector3;

use crate::geometry::helix::Piece;
use crate::model::{ConstantCurvature, Tube};
use crate::study::design::task::DesignTask;

/// At most this many tubes in a set (`[design].max_tubes`): four for a keyed set.
pub const MAX_SET: usize = 4;
/// At most this many tubes in a set without keys.
pub const MAX_UNKEYED: usize = 3;

/// A tube set with one choice of relative angles, and its closed-form model.
///
/// Tubes are catalog indices, innermost first. `opposed[i]` puts tube i's base angle at
/// θ + π instead of θ (θ = the set's rotation about z, the base angle of the innermost
/// precurved tube). Under the Sec. V.E sequence the extensions satisfy e₁ ≥ e₂ ≥ … ≥ e_N, so
/// from the base the shape is N segments: all N tubes, then tubes 1..N−1, …, tube 1 alone.
/// Segment m (from the base) holds tubes 1..N−m; untwisted (Sec. V.D), its curvature in the
/// material frame of the innermost precurved tube is `u = [k, 0, τ]` with eq. 9,
/// `k = Σ ±E_iI_iκ_i / Σ E_iI_i` over the tubes present (− for opposed tubes), and τ the
/// common torsion of the precurved tubes.
#[derive(Debug, Clone, PartialEq)]
pub struct TubeSet {
    /// Catalog indices, innermost first.
    pub tubes: Vec<usize>,
    /// Whether each tube is turned by π relative to θ.
    pub opposed: Vec<bool>,
    /// Curvature k of segment m (from the base), 1/m.
    pub(crate) k: [f64; MAX_SET],
    /// The common torsion τ (1/m).
    pub(crate) tau: f64,
    /// Largest extension of each tube (innermost first) under the Sec. V.E sequence: the
    /// precurved length of a precurved tube (its transition stays behind s = 0), else the
    /// tube's length, and never more than any tube inside it.
    pub(crate) caps: [f64; MAX_SET],
    /// Outer radius (m) of the outermost tube present on segment m (0 without diameters).
    pub(crate) radius: [f64; MAX_SET],
    /// Whether the set keys tubes together (a catalog tube other than the outermost is
    /// keyed); its relative angles are then its key angles, not 0 or π.
    pub keyed: bool,
    /// The frame curvature of segment m of a keyed set (1/m): eq. 9,
    /// Σ E_iI_iκ_i [cos a_i, sin a_i] / Σ E_iI_i over the tubes present, a_i tube i's angle
    /// to θ ([`TubeSet::offset`]), and τ; unused for an unkeyed set, whose curvature is
    /// [k_m, 0, τ].
    pub(crate) u: [Vector3<f64>; MAX_SET],
}

/// Whether tube `inner` fits inside tube `outer`: its outer diameter is below the other's
/// inner diameter; a tube without diameters nests with any other.
pub fn nests(inner: &Tube, outer: &Tube) -> bool {
    match (inner.outer_diameter, outer.inner_diameter) {
        (Some(od), Some(id)) => od < id,
        _ => true,
    }
}

/// The constant form of a catalog tube (the closed forms of `design` are for circular arcs
/// and helices: the task reader refuses catalog tubes of other forms).
fn form(t: &Tube) -> ConstantCurvature {
    t.precurvature.constant_form().unwrap_or(ConstantCurvature {
        curved_length: 0.0,
        curvature: 0.0,
        torsion: 0.0,
    })
}

fn curved(t: &Tube) -> bool {
    form(t).curvature != 0.0
}

impl TubeSet {
    /// Number of tubes N.
    pub fn len(&self) -> usize {
        self.tubes.len()
    }

    /// Always false: a set has at least one tube.
    pub fn is_empty(&self) -> bool {
        false
    }

    pub(crate) fn new(task: &DesignTask, tubes: Vec<usize>, opposed: Vec<bool>) -> TubeSet {
        let n = tubes.len();
        let t = |i: usize| &task.catalog[tubes[i]];
        let tau = (0..n)
            .find(|&i| curved(t(i)))
            .map_or(0.0, |i| form(t(i)).torsion);
        let mut k = [0.0; MAX_SET];
        let mut caps = [0.0; MAX_SET];
        let mut radius = [0.0; MAX_SET];
        for m in 0..n {
            let present = n - m;
            let (mut num, mut den) = (0.0, 0.0);
            for (i, &o) in opposed.iter().enumerate().take(present) {
                let sign = if o { -1.0 } else { 1.0 };
                num += sign * t(i).bending_stiffness * form(t(i)).curvature;
                den += t(i).bending_stiffness;
            }
            k[m] = num / den;
            radius[m] = t(present - 1).outer_diameter.map_or(0.0, |d| d / 2.0);
        }
        let mut cap = f64::INFINITY;
        for (i, c) in caps.iter_mut().enumerate().take(n) {
            let own = if curved(t(i)) {
                form(t(i)).curved_length
            } else {
                t(i).length
            };
            cap = cap.min(own).min(t(i).length);
            *c = cap;
        }
        let mut set = TubeSet {
            tubes,
            opposed,
            k,
            tau,
            caps,
            radius,
            keyed: false,
            u: [Vector3::zeros(); MAX_SET],
        };
        if is_keyed(task, &set.tubes) {
            set.key(task);
        }
        set
    }

    /// The angle a_i (rad) of each tube's material frame to θ in a keyed set (innermost
    /// first): 0 for a tube not keyed to the next one out, else the next one's angle plus
    /// its key angle (ψ_i = ψ_{i+1} + key_angle_i).
    pub fn offset(&self, task: &DesignTask) -> Vec<f64> {
        let n = self.len();
        let mut a = vec![0.0; n];
        for i in (0..n.saturating_sub(1)).rev() {
            if let Some(key) = task.catalog[self.tubes[i]].key {
                a[i] = a[i + 1] + key;
            }
        }
        a
    }

    /// Makes the set keyed: the segments' curvature vectors from the key angles (eq. 9).
    fn key(&mut self, task: &DesignTask) {
        let n = self.len();
        let a = self.offset(task);
        let t = |i: usize| &task.catalog[self.tubes[i]];
        for m in 0..n {
            let (mut num, mut den) = (Vector3::zeros(), 0.0);
            for (i, ai) in a.iter().enumerate().take(n - m) {
                let moment = t(i).bending_stiffness * form(t(i)).curvature;
                num += Vector3::new(ai.cos(), ai.sin(), 0.0) * moment;
                den += t(i).bending_stiffness;
            }
            let u = num / den;
            self.u[m] = Vector3::new(u.x, u.y, self.tau);
            self.k[m] = u.xy().norm();
        }
        self.keyed = true;
    }

    /// The chain's pieces from the base for segment lengths `x` (x[0]: all tubes, …).
    pub(crate) fn pieces(&self, x: &[f64]) -> [Piece; MAX_SET] {
        let mut p = [Piece::helix(0.0, 0.0, 0.0); MAX_SET];
        for (m, piece) in p.iter_mut().enumerate().take(self.len()) {
            *piece = if self.keyed {
                Piece {
                    length: x[m],
                    u: self.u[m],
                    turn: 0.0,
                }
            } else {
                Piece::helix(x[m], self.k[m], self.tau)
            };
        }
        p
    }

    /// Extensions e_i (innermost first) for segment lengths `x`.
    pub(crate) fn extensions(&self, x: &[f64]) -> Vec<f64> {
        let n = self.len();
        (0..n).map(|i| x[..n - i].iter().sum()).collect()
    }

    /// Segment lengths x (from the base) for extensions `e` (innermost first).
    pub(crate) fn segments(&self, e: &[f64]) -> [f64; MAX_SET] {
        let n = self.len();
        let mut x = [0.0; MAX_SET];
        for (m, xm) in x.iter_mut().enumerate().take(n) {
            let i = n - 1 - m;
            *xm = e[i] - if m == 0 { 0.0 } else { e[i + 1] };
        }
        x
    }

    /// Moves `x` into the feasible set: x ≥ 0 and e_i ≤ caps[i].
    pub(crate) fn project(&self, x: &mut [f64]) {
        let n = self.len();
        let mut sum = 0.0;
        for (m, xm) in x.iter_mut().enumerate().take(n) {
            let cap = self.caps[n - 1 - m];
            *xm = xm.clamp(0.0, (cap - sum).max(0.0));
            sum += *xm;
        }
    }

    /// Largest possible length of segment m given the earlier ones.
    pub(crate) fn room(&self, x: &[f64], m: usize) -> f64 {
        let n = self.len();
        let sum: f64 = x[..m].iter().sum();
        (self.caps[n - 1 - m] - sum).max(0.0)
    }

    /// Whether two precurved tubes of the set are opposed (their curvatures point apart);
    /// never for a keyed set, whose tubes cannot twist against each other (eq. 13's
    /// bifurcation does not arise).
    pub fn is_opposed(&self, task: &DesignTask) -> bool {
        if self.keyed {
            return false;
        }
        let dirs: Vec<f64> = (0..self.len())
            .filter(|&i| curved(&task.catalog[self.tubes[i]]))
            .map(|i| {
                let s = if self.opposed[i] { -1.0 } else { 1.0 };
                s * form(&task.catalog[self.tubes[i]]).curvature.signum()
            })
            .collect();
        dirs.iter().any(|&d| d != dirs[0])
    }
}

/// Every set of 1 to `max_tubes` catalog tubes that nests (every tube inside every tube
/// after it) and can follow the leader exactly — at most one precurved tube, or precurved
/// tubes of equal torsion (coplanar arcs, equal-torsion helices), or keyed tubes with one
/// chain holding every precurved tube (of equal torsion); four tubes only when keyed
/// ([`MAX_UNKEYED`]) — with each choice of
/// relative angle (0 or π) of the precurved tubes after the first. Also returns how many
/// ordered sets of two or more tubes nest, for messages.
pub fn tube_sets(task: &DesignTask) -> (Vec<TubeSet>, usize) {
    let n = task.catalog.len();
    let mut out = Vec::new();
    let mut nesting = 0;
    let mut stack: Vec<usize> = Vec::new();
    extend(task, n, &mut stack, &mut out, &mut nesting);
    (out, nesting)
}

fn extend(
    task: &DesignTask,
    n: usize,
    stack: &mut Vec<usize>,
    out: &mut Vec<TubeSet>,
    nesting: &mut usize,
) {
    if !stack.is_empty() {
        if stack.len() >= 2 {
            *nesting += 1;
        }
        if follows_exactly(task, stack) {
            push_flips(task, stack, out);
        }
    }
    if stack.len() == task.design.max_tubes.min(MAX_SET) {
        return;
    }
    for j in 0..n {
        if stack.contains(&j) {
            continue;
        }
        let fits = stack
            .iter()
            .all(|&i| nests(&task.catalog[i], &task.catalog[j]));
        if fits {
            stack.push(j);
            extend(task, n, stack, out, nesting);
            stack.pop();
        }
    }
}

/// Whether a set of catalog tubes keys tubes together: a tube other than the outermost is
/// keyed.
fn is_keyed(task: &DesignTask, tubes: &[usize]) -> bool {
    tubes[..tubes.len() - 1]
        .iter()
        .any(|&i| task.catalog[i].key.is_some())
}

/// Whether a keyed set follows the leader exactly: one keyed chain — a run of tubes each
/// keyed to the next, with the next — holds every precurved tube.
fn keyed_exactly(task: &DesignTask, tubes: &[usize]) -> bool {
    let t = |i: usize| &task.catalog[tubes[i]];
    let n = tubes.len();
    let curved: Vec<usize> = (0..n).filter(|&i| curved(t(i))).collect();
    match (curved.first(), curved.last()) {
        (Some(&a), Some(&b)) => (a..b).all(|i| t(i).key.is_some()),
        _ => true,
    }
}

fn follows_exactly(task: &DesignTask, tubes: &[usize]) -> bool {
    if is_keyed(task, tubes) && !keyed_exactly(task, tubes) {
        return false;
    }
    if !is_keyed(task, tubes) && tubes.len() > MAX_UNKEYED {
        return false;
    }
    let curved: Vec<&Tube> = tubes
        .iter()
        .map(|&i| &task.catalog[i])
        .filter(|t| curved(t))
        .collect();
    curved
        .iter()
        .all(|t| form(t).torsion == form(curved[0]).torsion)
}

fn push_flips(task: &DesignTask, tubes: &[usize], out: &mut Vec<TubeSet>) {
    if is_keyed(task, tubes) {
        // The keys fix the relative angles.
        out.push(TubeSet::new(task, tubes.to_vec(), vec![false; tubes.len()]));
        return;
    }
    let flippable: Vec<usize> = (0..tubes.len())
        .filter(|&i| curved(&task.catalog[tubes[i]]))
        .skip(1)
        .collect();
    for mask in 0..(1usize << flippable.len()) {
        let mut opposed = vec![false; tubes.len()];
        for (b, &i) in flippable.iter().enumerate() {
            opposed[i] = mask & (1 << b) != 0;
        }
        out.push(TubeSet::new(task, tubes.to_vec(), opposed));
    }
}
