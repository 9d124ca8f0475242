//! Everything the steps of one [`ftl_error`](super::ftl_error) call share: the shapes
//! sampled once, the groups of steps with their reference (item 3 of the algorithm) and
//! every shape's bounding tree against it, and the round-off margin of the bounds.

use super::polynomial::{build_exact_tree, Pieces, PolyReference};
use super::sampled::{build_tree, Reference};
use super::shape::Shape;
use super::tree::Node;
use crate::geometry::DenseCurve;
use crate::numerics::parallel;

/// Smallest relative Lipschitz slack η assumed for the curves.
pub(super) const LIPSCHITZ_SLACK: f64 = 1.0e-6;

/// Geometric spacing of the reference groups: the steps k of one group span at most this
/// ratio of indices (hi/lo), so every step is compared through a reference close to it.
pub(super) const GROUP_RATIO: f64 = 2.0;

/// Steps lo..=hi compared through one reference, with the bounding trees of shapes 0..=hi.
pub(super) struct Group {
    pub(super) trees: Vec<Vec<Vec<Node>>>,
}

/// Everything shared by the steps of one [`ftl_error`](super::ftl_error) call.
pub(super) struct Context<'a, C> {
    pub(super) shapes: Vec<Shape<'a, C>>,
    pub(super) groups: Vec<Group>,
    /// Group of each step (active index).
    pub(super) group_of: Vec<usize>,
    pub(super) count: usize,
    /// Absolute round-off margin added to every bound (m).
    pub(super) margin: f64,
    /// Relative part of the refinement tolerance.
    pub(super) relative: f64,
    /// Whether the trees' bounds are exact on polynomial pieces (every shape has them), so
    /// that bounds below the shapes' lens radii still dismiss candidates.
    pub(super) exact: bool,
}

/// Groups of steps 1..n (active indices) with geometrically growing spans, last first:
/// (lo, hi) pairs.
pub(super) fn step_groups(n: usize) -> Vec<(usize, usize)> {
    let mut groups = Vec::new();
    let mut hi = n.saturating_sub(1);
    while hi >= 1 {
        let lo = ((hi as f64 / GROUP_RATIO) as usize + 1).clamp(1, hi);
        groups.push((lo, hi));
        hi = lo - 1;
    }
    groups
}

impl<'a, C: DenseCurve> Context<'a, C> {
    /// Samples the active shapes `act` of `curves` (`count` samples each), checks their
    /// polynomial pieces (exact bounds when every shape has them, else the sample bounds
    /// with their Lipschitz slack) and builds the groups' trees.
    pub(super) fn new(curves: &'a [C], act: &[usize], count: usize, relative: f64) -> Self {
        let pieces: Vec<Option<Pieces>> = parallel::map(act, |&k| {
            let mut buf = Vec::new();
            Pieces::new(&curves[k], &mut buf)
        });
        let pieces: Option<Vec<Pieces>> = pieces.into_iter().collect();
        let exact = pieces.is_some();
        // Exact bounds need no lens radii (nor the chords they come from).
        let sampled: Vec<(Shape<'a, C>, f64)> =
            parallel::map(act, |&k| Shape::new(&curves[k], count, !exact));
        let ratio2 = sampled.iter().fold(0.0f64, |m, x| m.max(x.1));
        let eta = LIPSCHITZ_SLACK.max(4.0 * (ratio2.sqrt() - 1.0));
        let mut shapes: Vec<Shape<'a, C>> = sampled.into_iter().map(|x| x.0).collect();
        let margin = if let Some(pieces) = &pieces {
            exact_margin(pieces, &shapes)
        } else {
            parallel::for_each_mut(&mut shapes, |s| s.set_slack(eta));
            sample_margin(&shapes)
        };
        let (groups, group_of) = group_trees(&shapes, pieces.as_deref(), eta);
        Context {
            shapes,
            groups,
            group_of,
            count,
            margin,
            relative,
            exact,
        }
    }
}

/// The round-off margin of the exact bounds: coordinates are at most the pieces' weights
/// Σ 2ᵏ|cₖ|; the curves' own evaluation of their pieces (Horner's scheme, ≤ 16 ulps of the
/// weight) and any jump between pieces, where either may be evaluated.
fn exact_margin<C>(pieces: &[Pieces], shapes: &[Shape<'_, C>]) -> f64 {
    let (jump, weight) = pieces.iter().fold((0.0f64, 0.0f64), |m, p| {
        (m.0.max(p.jump), m.1.max(p.weight))
    });
    let scale = shapes.iter().fold(weight, |m, s| m.max(s.len));
    256.0 * f64::EPSILON * scale + 2.0 * jump
}

/// The round-off margin of the sample bounds: 256 ulps of the coordinates' scale.
fn sample_margin<C>(shapes: &[Shape<'_, C>]) -> f64 {
    let mut scale = 0.0f64;
    for s in shapes {
        scale = s.pts.iter().fold(scale.max(s.len), |m, p| m.max(p.amax()));
    }
    256.0 * f64::EPSILON * scale
}

/// The groups of steps ([`step_groups`]), each with the trees of its shapes against its
/// reference (exact ones with `pieces`, else with the sample bounds of slack `eta`), and the
/// group of each step.
fn group_trees<C: DenseCurve>(
    shapes: &[Shape<'_, C>],
    pieces: Option<&[Pieces]>,
    eta: f64,
) -> (Vec<Group>, Vec<usize>) {
    let spans = step_groups(shapes.len());
    let mut group_of = vec![0; shapes.len()];
    let mut jobs = Vec::new();
    for (gi, &(lo, hi)) in spans.iter().enumerate() {
        group_of[lo..=hi].iter_mut().for_each(|g| *g = gi);
        // The longest shape of the group (the first of equal ones) is its reference.
        let r = (lo..=hi).fold(lo, |r, i| if shapes[i].len > shapes[r].len { i } else { r });
        jobs.extend((0..=hi).map(|i| (gi, r, i)));
    }
    let mut trees: Vec<Vec<Vec<Node>>> = parallel::map(&jobs, |&(_, r, i)| {
        if let Some(pieces) = pieces {
            let g = PolyReference::new(&pieces[r], shapes[r].len);
            return build_exact_tree(&shapes[i], &pieces[i], &g);
        }
        let g = Reference {
            len: shapes[r].len,
            scale: shapes[r].scale,
            pts: &shapes[r].pts,
        };
        build_tree(&shapes[i], &g, eta)
    });
    let mut groups: Vec<Group> = spans
        .iter()
        .map(|&(_, hi)| Group {
            trees: Vec::with_capacity(hi + 1),
        })
        .collect();
    for (&(gi, _, _), tree) in jobs.iter().zip(trees.drain(..)) {
        groups[gi].trees.push(tree);
    }
    (groups, group_of)
}
