//! The follow-the-leader error E of eq. 14 (Sec. VII), computed exactly and fast.
//!
//! # Definition (docs/model.md, "Follow-the-leader error (eq. 14)")
//!
//! A deployment yields shapes k = 1..K, one per time t_k. Shape k is a space curve p_k(s),
//! s ∈ [0, L_k], parametrised by arc length, sampled at `samples` = M evenly spaced arc
//! lengths s_{k,m} = L_k·m/(M−1), ends included. For a pair (a, b) with L_a ≤ L_b the longer
//! shape b is evaluated *densely* (not interpolated) at the shorter one's sample arc lengths:
//!
//! D(a, b) = max_m |p_a(s_{a,m}) − p_b(s_{a,m})|,   E = max over pairs of D   (eq. 14).
//!
//! Shapes of zero length are skipped. [`ftl_error`] also reports where the maximum is reached
//! ([`WorstPair`]) and the per-step profile d(t_k) = max_{i<k} D(i, k), which is 0 for the
//! first shape (and for skipped ones); E = max_k d(t_k).
//!
//! # Algorithm
//!
//! [`ftl_error_brute_force`] is the definition: every pair, every sample, one dense evaluation
//! each — K(K−1)/2·M evaluations (2·10⁷ for K = 200, M = 1000).
//!
//! [`ftl_error`] computes the same candidate values with the same floating-point expression
//! and skips only candidates it has *proved* cannot beat the best value found by more than
//! the **refinement tolerance** max(10⁻¹² m, 10⁻⁹·best) ([`refinement_tolerance`]), so it
//! returns E and every d(t_k) to within that tolerance below the brute force's (every value
//! it returns is an exact candidate value, never above), and the same worst pair unless
//! candidates tie to within it. The tolerance stops the search from refining pairs whose
//! bounds sit just above the best (ties, and the many nearly equal candidates of deployments
//! that nearly follow the leader), where proving the last ulp cost brute force. It is a
//! branch and bound over
//! (pair, arc-length range), with rigorous bounds built from the samples and, where the
//! curves expose them, their polynomial pieces:
//!
//! 1. **Samples once.** Every shape is sampled once through its own sampler (a sweep for
//!    [`Solution`](crate::Solution), several times cheaper than dense evaluations).
//! 2. **Between its samples a curve is pinned down.** A curve with |p′| ≤ 1 through
//!    A = p(s_j) and C = p(s_{j+1}) (chord c, spacing h) lies, at each s in between, in the
//!    lens B(A, s − s_j) ∩ B(C, s_{j+1} − s), which is within ρ = √(h² − c²)/2 of the linear
//!    interpolant (for a circle of curvature κ, ρ ≈ κh²/7: 10⁻⁷ m at h = 0.1 mm). So every
//!    candidate |p_a(s_{a,m}) − p_b(s_{a,m})| is known to ±ρ from b's samples for the price of
//!    an interpolation, and only candidates whose upper bound beats the best exact value so
//!    far are evaluated densely (highest bound first).
//! 3. **Cancelling the common shape.** To bound whole runs of candidates without touching
//!    them, shapes are written relative to a reference g (constant past its end):
//!    δ_k = p_k − g, so p_a − p_b = δ_a − δ_b for any g. When g is close to the shapes, δ is
//!    small and nearly straight: its curvature is the *difference* of the shapes'
//!    curvatures. Each shape gets a binary tree over its sample intervals (leaves of 16): per
//!    node, the chord of δ and a residual bounding |δ − chord| there — at the samples for the
//!    shorter shape's role, on the whole interval for the longer one's. The difference of
//!    two chords is affine, so its largest norm over a range is at an end: a node bound is a
//!    handful of flops, and exceeds the true maximum only by residuals ∝ (node length)².
//!    The steps are split into groups of geometrically growing size (k ∈ (K/2, K], (K/4, K/2],
//!    …), each with its own reference (its longest shape), so that δ scales with the error of
//!    the steps it serves — the profile of a deployment typically grows by orders of magnitude
//!    from the first steps to the last. This costs one tree per shape and group: ~2K trees.
//!    The residuals come in two kinds:
//!    - **Exact bounds** when every shape is a piecewise polynomial and says so
//!      ([`DenseCurve::polynomial_pieces`]; [`Solution`](crate::Solution)'s septic Hermite
//!      dense output, a handful of pieces per shape): g is the reference shape's dense curve
//!      itself, δ = p − g a polynomial on each overlap of a piece of p with one of g, and
//!      the residual of a leaf is, on each such overlap [u, v] inside it, the larger
//!      deviation of δ from the chord at u and v plus (v − u)²/8·max|δ″|, with max|δ″| from
//!      the convex hull of δ″'s Bernstein coefficients on chunks of at most four leaves
//!      (`geometry::polynomial`), and an allowance for the rounding of these sums. No
//!      Lipschitz slack: for shapes that follow the leader δ is the solver's noise
//!      (~10⁻¹⁴ m) and whole pairs are dismissed at the root. Every candidate of a leaf that
//!      is reached is evaluated.
//!    - **Sample bounds** otherwise: g is the piecewise-linear interpolant of the reference's
//!      samples, the residuals are measured at the samples for the shorter shape's role and
//!      add the lens radii of p and of g (1-Lipschitz too) for the longer one's; bounds can
//!      never be below the lens radius ρ (item 2), so while the best value is below it the
//!      search evaluates everything it reaches (see Cost).
//! 4. **Best first, then depth first.** For each step k (in parallel with rayon: steps are
//!    independent) the best value starts from one exact candidate (the tip of the shorter
//!    shape of the pair with the highest root bound), the pairs (i, k), i < k, whose root
//!    bounds beat it enter a max-heap; the node with the highest bound is split into its
//!    children (depth first below 128 intervals, to keep the heap small); the search stops as
//!    soon as the highest bound left does not exceed the best exact value found. That is the
//!    exact d(t_k); E and its place follow.
//! 5. **Coinciding arc lengths need no dense evaluation.** Where s_{a,m} is one of b's sample
//!    arc lengths bit for bit (always at s = 0; at every sample when L_a = L_b), the candidate
//!    is the distance of two samples.
//!
//! The sample bounds allow a relative Lipschitz slack, |p(s) − p(s′)| ≤ (1 + η)|s − s′| with
//! η = 10⁻⁶ (or four times the largest chord excess over the spacing seen in the samples, if
//! larger): a numerical solution's dense interpolant is arc-length parametrised only to its
//! interpolation error (measured ~4·10⁻¹⁰ for [`Solution`](crate::Solution) with default
//! options); the exact bounds need no arc-length parametrisation at all. An absolute margin
//! of 256 ulps of the coordinates' scale (for exact bounds, of the pieces' weights Σ 2ᵏ|cₖ|,
//! which bound the coordinates, plus twice the largest jump between consecutive pieces)
//! covers the round-off of the curves' evaluation.
//!
//! # Cost
//!
//! Brute force: K(K−1)/2·M dense evaluations, O(K²M).
//!
//! Fast path: O(K·M) to sample and to build the ~2K trees, then per step a best-first search
//! starting from k root bounds, O(K²) in all. For a deployment that does not follow the
//! leader the candidates near each step's maximum are few — bounds are tight where they
//! matter — so most pairs are dismissed at the root or a few levels down and a step needs a
//! handful of dense evaluations. Measured on the benchmark's two-tube deployment (160°; see
//! `benches/ftl_metric.rs`), K = 200, M = 1000, with exact bounds: 3 500 dense evaluations
//! (1.8·10⁻⁴ of brute force's) on 419 of the 19 900 pairs, 83·10⁶ instructions on one
//! thread (`examples/profile_metric.rs` under callgrind) against 147·10⁶ with the sample
//! bounds (39 000 dense evaluations: there the first, nearly straight shapes, d ~ 10⁻¹⁰ m
//! below ρ, were evaluated in full); 33 ms against 42 ms on one thread, 26 ms against 41 ms
//! on two (criterion, machine load ≈ 5 on 2 cores), brute force 1.2 s. The search, the
//! sampling and the trees share the time: ~45 %, ~10 % and ~30 %.
//!
//! Deployments that follow the leader exactly or nearly are where the two kinds differ.
//! With the sample bounds, E below ρ ≈ κh²/7 (~10⁻⁷ m at 1000 samples over 10 cm) means
//! every bound exceeds E by its slack, more than the refinement tolerance, nothing can be
//! dismissed, and the search turns into the brute force (the same O(K²M) dense
//! evaluations, in parallel) — still the case for curves without polynomial pieces. With
//! the exact bounds they cost no more than any other: helices of equal torsion deployed as
//! Fig. 3's exact plan (K = 200, M = 1000, E = 6.5·10⁻¹⁴ m) need 196 dense evaluations (one
//! seed per step where it is not a sample) and no pair examined sample by sample, 18 ms on
//! two threads against 1.6 s before (brute force 1.0–1.3 s); the paper's pair extended
//! together at 0.1°…3° (E = 7·10⁻¹⁰…7·10⁻⁷ m) 1 700–3 700 dense evaluations instead of
//! 1.96·10⁷.
//!
//! With a sampler that agrees bit for bit with [`DenseCurve::position`] (the default one)
//! fast path and brute force agree bit for bit; [`Solution`](crate::Solution)'s sampler rounds its arc lengths
//! as (L/(M−1))·m, an ulp away from L·m/(M−1) at times, so there they agree to that round-off
//! (~10⁻¹⁹ m).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::numerics::parallel;
use nalgebra::Vector3;

use crate::geometry::polynomial::{chord_deviation_bound, Difference, Lanes};
use crate::geometry::{DenseCurve, PolynomialPiece};

/// Smallest relative Lipschitz slack η assumed for the curves.
const LIPSCHITZ_SLACK: f64 = 1.0e-6;

/// Absolute part of the refinement tolerance (m): see [`refinement_tolerance`].
pub const ABSOLUTE_TOLERANCE: f64 = 1.0e-12;
/// Relative part of the refinement tolerance: see [`refinement_tolerance`].
pub const RELATIVE_TOLERANCE: f64 = 1.0e-9;

/// The refinement tolerance max(10⁻¹² m, 10⁻⁹·best) of [`ftl_error`]: a pair (or part of one)
/// whose upper bound does not exceed the best value found by more than this is not refined,
/// so the value returned is below the exact maximum by at most this much (of the result).
#[inline]
pub fn refinement_tolerance(best: f64) -> f64 {
    tolerance(best, RELATIVE_TOLERANCE)
}

/// A refinement tolerance max(10⁻¹² m, `relative`·best) with a relative part of at least
/// [`RELATIVE_TOLERANCE`].
#[inline]
fn tolerance(best: f64, relative: f64) -> f64 {
    ABSOLUTE_TOLERANCE.max(relative * best)
}

pub use crate::geometry::sample_arc_length;

/// Where the FTL error E of eq. 14 is reached. Serialises as `t1`, `t2`, `s` and the 1-based
/// steps `step1`, `step2`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WorstPair {
    /// Index (into the `shapes` slice, 0-based) of the earlier shape of the pair.
    #[serde(rename = "step1", serialize_with = "one_based")]
    pub k1: usize,
    /// Index (0-based) of the later shape of the pair, k2 > k1.
    #[serde(rename = "step2", serialize_with = "one_based")]
    pub k2: usize,
    /// Time of shape `k1`.
    pub t1: f64,
    /// Time of shape `k2`.
    pub t2: f64,
    /// Arc length (m): the sample arc length of the shorter shape of the pair where the
    /// distance is largest.
    pub s: f64,
}

/// Serialises a 0-based index as the 1-based number users see.
fn one_based<S: serde::Serializer>(k: &usize, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(*k as u64 + 1)
}

/// The FTL error of eq. 14 of a deployment, with its location and per-step profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FtlMetric {
    /// E (m): the largest distance over all pairs of shapes and all sample arc lengths of the
    /// shorter shape of each pair. 0 with fewer than two shapes of non-zero length.
    pub value: f64,
    /// Where E is reached; `None` when there is no pair (or no sample).
    pub worst: Option<WorstPair>,
    /// d(t_k) = max over earlier shapes i < k of D(i, k), one per shape (m); 0 for the first
    /// shape and for shapes of zero length.
    pub profile: Vec<f64>,
    /// Pairs that had to be examined sample by sample (part of their arc length could not
    /// be dismissed by the bounds); all pairs for the brute force.
    pub pairs_evaluated: usize,
    /// Pairs of shapes of non-zero length, n(n − 1)/2.
    pub pairs_total: usize,
}

/// Whether a shape takes part: zero (and non-finite) lengths are skipped.
fn active(l: f64) -> bool {
    l > 0.0 && l.is_finite()
}

/// The outcome of one step: (d(t_k), (partner as an index of the active shapes, sample arc
/// length) of the maximum, pairs examined sample by sample).
type StepBest = (f64, Option<(usize, f64)>, usize);

/// Assemble the result from per-step maxima (index into the active list, step best).
fn assemble(
    n_shapes: usize,
    times: &[f64],
    act: &[usize],
    steps: Vec<(usize, StepBest)>,
) -> FtlMetric {
    let mut profile = vec![0.0; n_shapes];
    let mut value = 0.0;
    let mut worst = None;
    let mut best = f64::NEG_INFINITY;
    let mut pairs_evaluated = 0;
    for (ka, (v, arg, touched)) in steps {
        pairs_evaluated += touched;
        let Some((ia, s)) = arg else { continue };
        let (k1, k2) = (act[ia], act[ka]);
        profile[k2] = v;
        if v > best {
            best = v;
            value = v;
            worst = Some(WorstPair {
                k1,
                k2,
                t1: times[k1],
                t2: times[k2],
                s,
            });
        }
    }
    let n = act.len();
    FtlMetric {
        value,
        worst,
        profile,
        pairs_evaluated,
        pairs_total: n * n.saturating_sub(1) / 2,
    }
}

/// The FTL error E of eq. 14 by its definition: every pair, every sample of the shorter shape,
/// one dense evaluation of the longer — K(K−1)/2·M evaluations, sequential. The reference for
/// [`ftl_error`]; see the module documentation.
///
/// `times[k]` is the time of `shapes[k]`. Ties are resolved towards the earliest (k2, k1, m).
///
/// # Panics
/// If `times` and `shapes` differ in length.
pub fn ftl_error_brute_force<C: DenseCurve>(
    shapes: &[C],
    times: &[f64],
    samples: usize,
) -> FtlMetric {
    assert_eq!(shapes.len(), times.len(), "one time per shape");
    let act: Vec<usize> = (0..shapes.len())
        .filter(|&k| active(shapes[k].length()))
        .collect();
    let pts: Vec<Vec<Vector3<f64>>> = act
        .iter()
        .map(|&k| {
            let mut out = Vec::with_capacity(samples);
            shapes[k].sample_positions(samples, &mut out);
            assert_eq!(
                out.len(),
                samples,
                "sample_positions must give `samples` positions"
            );
            out
        })
        .collect();
    let mut steps = Vec::with_capacity(act.len());
    for ka in 1..act.len() {
        let mut best: StepBest = (f64::NEG_INFINITY, None, ka);
        for ia in 0..ka {
            let (li, lk) = (shapes[act[ia]].length(), shapes[act[ka]].length());
            let (a, b, la) = if li <= lk { (ia, ka, li) } else { (ka, ia, lk) };
            let long = &shapes[act[b]];
            for (m, pa) in pts[a].iter().enumerate() {
                let s = sample_arc_length(la, m, samples);
                let v = (pa - long.position(s)).norm();
                if v > best.0 {
                    best.0 = v;
                    best.1 = Some((ia, s));
                }
            }
        }
        steps.push((ka, best));
    }
    assemble(shapes.len(), times, &act, steps)
}

/// The FTL error E of eq. 14, its location and the per-step profile: the values of
/// [`ftl_error_brute_force`] to within the [`refinement_tolerance`] max(10⁻¹² m, 10⁻⁹·E)
/// below (the same worst pair unless candidates tie to within it), by a parallel (rayon)
/// branch and bound that evaluates densely only the candidates it cannot rule out — for
/// K = 200 shapes of M = 1000 samples of a two-tube deployment, ~1/40 of the brute force's
/// time and 1.8·10⁻⁴ of its dense evaluations, and as little for deployments that follow
/// the leader when the curves expose their polynomial pieces
/// ([`DenseCurve::polynomial_pieces`]). See the [module documentation](self) for the
/// algorithm, its cost and the bit-for-bit caveat of [`Solution`](crate::Solution)'s sampler.
///
/// `times[k]` is the time of `shapes[k]`; shapes of zero length are skipped. With fewer than
/// two samples per shape the brute force is used.
///
/// # Panics
/// If `times` and `shapes` differ in length.
pub fn ftl_error<C: DenseCurve>(shapes: &[C], times: &[f64], samples: usize) -> FtlMetric {
    ftl_error_within(shapes, times, samples, RELATIVE_TOLERANCE)
}

/// [`ftl_error`] with a coarser refinement tolerance max(10⁻¹² m, `relative`·best) (`relative`
/// at least [`RELATIVE_TOLERANCE`], the tolerance of [`ftl_error`]): E and every d(t_k) are
/// exact candidate values within that tolerance below the brute force's. A search that only
/// ranks deployments (`study::optimize`) loses nothing with `relative` = 10⁻⁴ and skips the
/// refinement of the many nearly tied pairs of a deployment close to its optimum.
///
/// # Panics
/// If `times` and `shapes` differ in length.
pub fn ftl_error_within<C: DenseCurve>(
    shapes: &[C],
    times: &[f64],
    samples: usize,
    relative: f64,
) -> FtlMetric {
    assert_eq!(shapes.len(), times.len(), "one time per shape");
    let relative = if relative >= RELATIVE_TOLERANCE {
        relative
    } else {
        RELATIVE_TOLERANCE
    };
    if samples < 2 {
        return ftl_error_brute_force(shapes, times, samples);
    }
    let act: Vec<usize> = (0..shapes.len())
        .filter(|&k| active(shapes[k].length()))
        .collect();
    if act.len() < 2 {
        return assemble(shapes.len(), times, &act, Vec::new());
    }
    let ctx = Context::new(shapes, &act, samples, relative);
    let steps: Vec<(usize, StepBest)> = parallel::map_range(1..act.len(), |ka| (ka, ctx.step(ka)));
    assemble(shapes.len(), times, &act, steps)
}

/// Sample intervals per leaf of the bounding trees, as a power of two.
const LEAF_SHIFT: u32 = 4;

/// Geometric spacing of the reference groups: the steps k of one group span at most this
/// ratio of indices (hi/lo), so every step is compared through a reference close to it.
const GROUP_RATIO: f64 = 2.0;

/// Tree level from which on a node taken from the best-first heap is resolved depth first
/// (cheaper than the heap when nothing can be pruned, i.e. for deployments that follow the
/// leader).
const DEPTH_FIRST_LEVEL: usize = 3;

/// One node of a bounding tree: sample intervals j0..j1 of a shape, the chord of δ = p − g
/// over them and residuals bounding |δ − chord| there.
#[derive(Debug, Clone, Copy)]
struct Node {
    j0: u32,
    j1: u32,
    s0: f64,
    s1: f64,
    d0: Vector3<f64>,
    d1: Vector3<f64>,
    slope: Vector3<f64>,
    /// Bound of |δ − chord| at the node's sample arc lengths (role of the shorter shape).
    res_a: f64,
    /// Bound of |δ − chord| on the whole arc-length interval (role of the longer shape).
    res_b: f64,
}

impl Node {
    #[inline]
    fn chord(&self, s: f64) -> Vector3<f64> {
        self.d0 + self.slope * (s - self.s0)
    }

    fn new(j0: usize, j1: usize, s0: f64, s1: f64, d0: Vector3<f64>, d1: Vector3<f64>) -> Self {
        let w = s1 - s0;
        let slope = if w > 0.0 {
            (d1 - d0) / w
        } else {
            Vector3::zeros()
        };
        Node {
            j0: j0 as u32,
            j1: j1 as u32,
            s0,
            s1,
            d0,
            d1,
            slope,
            res_a: 0.0,
            res_b: 0.0,
        }
    }
}

/// Lens radius from the squared effective spacing ((1 + η)h)² and the squared chord: the
/// largest distance between a (1 + η)-Lipschitz curve and its linear interpolant between two
/// of its points, √(H² − c²)/2.
#[inline]
fn lens(hh2: f64, c2: f64) -> f64 {
    if hh2 > c2 {
        0.5 * (hh2 - c2).sqrt()
    } else {
        0.0
    }
}

/// A shape prepared for the branch and bound.
struct Shape<'a, C> {
    curve: &'a C,
    len: f64,
    /// (M − 1)/L: sample intervals per unit arc length.
    scale: f64,
    pts: Vec<Vector3<f64>>,
    /// Per leaf, the smallest squared chord of its sample intervals.
    min_chord2: Vec<f64>,
    /// Per leaf, the lens radius of p (largest distance to its linear interpolant there).
    rho: Vec<f64>,
    /// The smallest of `rho`: no bound involving this shape as the longer one is below it.
    min_rho: f64,
}

impl<'a, C: DenseCurve> Shape<'a, C> {
    /// Samples the curve; with `chords`, also the smallest squared chord per leaf (for the
    /// lens radii) and the largest (chord / spacing)² seen, which it returns (else 0).
    #[inline(never)]
    fn new(curve: &'a C, count: usize, chords: bool) -> (Self, f64) {
        let len = curve.length();
        let n = count - 1;
        let mut pts = Vec::with_capacity(count);
        curve.sample_positions(count, &mut pts);
        assert_eq!(
            pts.len(),
            count,
            "sample_positions must give `count` positions"
        );
        let mut max_c2 = 0.0f64;
        let mut min_chord2 = Vec::with_capacity(n.div_ceil(1 << LEAF_SHIFT));
        for j0 in (0..n).step_by(1 << LEAF_SHIFT).filter(|_| chords) {
            let j1 = (j0 + (1 << LEAF_SHIFT)).min(n);
            let mut min = f64::INFINITY;
            for w in pts[j0..=j1].windows(2) {
                let c2 = (w[1] - w[0]).norm_squared();
                min = min.min(c2);
                max_c2 = max_c2.max(c2);
            }
            min_chord2.push(min);
        }
        let h = len / n as f64;
        let shape = Shape {
            curve,
            len,
            scale: n as f64 / len,
            pts,
            min_chord2,
            rho: Vec::new(),
            min_rho: 0.0,
        };
        (shape, max_c2 / (h * h))
    }

    fn set_slack(&mut self, eta: f64) {
        let hh = (1.0 + eta) * self.len / (self.pts.len() - 1) as f64;
        self.rho = self
            .min_chord2
            .iter()
            .map(|&c2| lens(hh * hh, c2))
            .collect();
        self.min_rho = self.rho.iter().fold(f64::INFINITY, |m, &r| m.min(r));
    }
}

/// The reference curve g: piecewise-linear interpolant of a shape's samples, constant past
/// its end. Any g works (it cancels in p_a − p_b = δ_a − δ_b); this one is 1-Lipschitz like
/// the shapes, so the lens bound holds for it too, and close to them, so δ is small.
struct Reference<'p> {
    len: f64,
    scale: f64,
    pts: &'p [Vector3<f64>],
}

impl Reference<'_> {
    #[inline]
    fn at(&self, s: f64) -> Vector3<f64> {
        let n = self.pts.len() - 1;
        if s >= self.len {
            return self.pts[n];
        }
        let x = s.max(0.0) * self.scale;
        let j = (x as usize).min(n - 1);
        let t = x - j as f64;
        self.pts[j] + (self.pts[j + 1] - self.pts[j]) * t
    }
}

/// Bounding tree of a shape relative to the reference g: levels from the leaves (of
/// 2^[`LEAF_SHIFT`] sample intervals) up to a single root.
#[inline(never)]
fn build_tree<C>(shape: &Shape<'_, C>, g: &Reference<'_>, eta: f64) -> Vec<Vec<Node>> {
    let count = shape.pts.len();
    let n = count - 1;
    let len = shape.len;
    let hh = (1.0 + eta) * len / n as f64;
    let s_of = |j: usize| sample_arc_length(len, j, count);
    // Arc lengths within an ulp of the samples' (the bounds' margin covers the difference).
    let step = len / n as f64;
    let mut leaves = Vec::with_capacity(shape.min_chord2.len());
    let mut g_prev = g.at(0.0);
    let mut delta = [Vector3::zeros(); (1 << LEAF_SHIFT) + 1];
    for (q, &rho) in shape.rho.iter().enumerate() {
        let j0 = q << LEAF_SHIFT;
        let j1 = (j0 + (1 << LEAF_SHIFT)).min(n);
        let mut min_g2 = f64::INFINITY;
        delta[0] = shape.pts[j0] - g_prev;
        for j in j0 + 1..=j1 {
            let gj = g.at(j as f64 * step);
            min_g2 = min_g2.min((gj - g_prev).norm_squared());
            delta[j - j0] = shape.pts[j] - gj;
            g_prev = gj;
        }
        let (s0, s1) = (s_of(j0), s_of(j1));
        let mut node = Node::new(j0, j1, s0, s1, delta[0], delta[j1 - j0]);
        let mut res2 = 0.0f64;
        for j in j0 + 1..j1 {
            res2 = res2.max((delta[j - j0] - node.chord(j as f64 * step)).norm_squared());
        }
        node.res_a = res2.sqrt();
        node.res_b = node.res_a + rho + lens(hh * hh, min_g2);
        leaves.push(node);
    }
    build_levels(leaves)
}

/// The levels of a bounding tree from its leaves up to a single root: each parent's chord
/// joins its children's outer ends, its residuals bound theirs plus the distance between
/// the chords.
fn build_levels(leaves: Vec<Node>) -> Vec<Vec<Node>> {
    let mut levels = vec![leaves];
    while levels.last().map_or(0, Vec::len) > 1 {
        let below = levels.last().expect("non-empty");
        let parents = below
            .chunks(2)
            .map(|ch| {
                let (first, last) = (&ch[0], &ch[ch.len() - 1]);
                let mut p = Node::new(
                    first.j0 as usize,
                    last.j1 as usize,
                    first.s0,
                    last.s1,
                    first.d0,
                    last.d1,
                );
                for c in ch {
                    // |δ − chord_P| ≤ |δ − chord_c| + |chord_c − chord_P|; the last is affine,
                    // largest at the child's ends, where chord_c = δ.
                    let e = (c.d0 - p.chord(c.s0))
                        .norm()
                        .max((c.d1 - p.chord(c.s1)).norm());
                    p.res_a = p.res_a.max(c.res_a + e);
                    p.res_b = p.res_b.max(c.res_b + e);
                }
                p
            })
            .collect();
        levels.push(parents);
    }
    levels
}

/// A shape's polynomial pieces ([`DenseCurve::polynomial_pieces`]), checked: consecutive
/// without gap from at most 0 to at least L, finite. `None` if the curve has none or they
/// fail the check (its trees then use the sample bounds).
struct Pieces {
    lanes: Vec<Lanes>,
    /// Largest jump between consecutive pieces at their shared end (m), for the margin.
    jump: f64,
    /// Largest rounding weight of a piece (m), for the margin.
    weight: f64,
}

impl Pieces {
    fn new<C: DenseCurve>(curve: &C, buf: &mut Vec<PolynomialPiece>) -> Option<Self> {
        if !curve.polynomial_pieces(buf) || buf.is_empty() {
            return None;
        }
        let lanes: Vec<Lanes> = buf.iter().map(Lanes::new).collect::<Option<_>>()?;
        let len = curve.length();
        let (first, last) = (&lanes[0], &lanes[lanes.len() - 1]);
        if first.s0 > 0.0 || last.s1 < len || lanes.windows(2).any(|w| w[0].s1 != w[1].s0) {
            return None;
        }
        let jump = lanes.windows(2).fold(0.0f64, |m, w| {
            m.max((w[0].at(w[0].s1) - w[1].at(w[1].s0)).norm())
        });
        let weight = lanes.iter().fold(0.0f64, |m, p| m.max(p.weight));
        (jump.is_finite() && weight.is_finite()).then_some(Pieces {
            lanes,
            jump,
            weight,
        })
    }

    /// Index of the piece for [u, …): the first from `from` on that ends after u (the last
    /// one if none does).
    #[inline]
    fn find(&self, from: usize, u: f64) -> usize {
        let mut i = from;
        while i + 1 < self.lanes.len() && self.lanes[i].s1 <= u {
            i += 1;
        }
        i
    }
}

/// The reference g of the exact bounds: the dense curve of the group's reference shape (its
/// polynomial pieces) on [0, L_r], constant g(L_r) past it.
struct PolyReference<'p> {
    pieces: &'p Pieces,
    len: f64,
    end: Lanes,
}

impl<'p> PolyReference<'p> {
    fn new(pieces: &'p Pieces, len: f64) -> Self {
        let i = pieces.find(0, len);
        let end = pieces.lanes[i].at(len);
        PolyReference {
            pieces,
            len,
            end: Lanes::constant(len, f64::INFINITY, end),
        }
    }

    /// (index from which to search next, piece of g for [u, …), where that piece ends).
    #[inline]
    fn piece(&self, from: usize, u: f64) -> (usize, &Lanes, f64) {
        if u >= self.len {
            return (from, &self.end, f64::INFINITY);
        }
        let i = self.pieces.find(from, u);
        let p = &self.pieces.lanes[i];
        (i, p, p.s1.min(self.len))
    }
}

/// Bounding tree of a shape relative to the dense reference g, with residuals bounded on
/// the polynomial pieces of δ = p − g ([`deviation_bound`]) instead of by lens radii: no
/// Lipschitz slack, so that shapes that follow the leader get bounds at the level of their
/// differences. Both residuals (at the samples and on the whole interval) are this bound.
fn build_exact_tree<C>(
    shape: &Shape<'_, C>,
    pieces: &Pieces,
    g: &PolyReference<'_>,
) -> Vec<Vec<Node>> {
    let count = shape.pts.len();
    let n = count - 1;
    let len = shape.len;
    let s_of = |j: usize| sample_arc_length(len, j, count);
    // δ at the leaves' ends.
    let ends: Vec<usize> = (0..n)
        .step_by(1 << LEAF_SHIFT)
        .chain(std::iter::once(n))
        .collect();
    let mut ig = 0;
    let delta: Vec<Vector3<f64>> = ends
        .iter()
        .map(|&j| {
            let s = s_of(j);
            let (i, piece, _) = g.piece(ig, s);
            ig = i;
            shape.pts[j] - piece.at(s)
        })
        .collect();
    // δ on chunks of at most CHUNK_LEAVES leaves inside one piece of p and one of g.
    let chunk_len = (1 << (LEAF_SHIFT + CHUNK_SHIFT)) as f64 * (len / n as f64);
    let mut chunks = Chunks::new(pieces, g, chunk_len);
    let mut leaves = Vec::with_capacity(ends.len() - 1);
    for (q, w) in ends.windows(2).enumerate() {
        let (j0, j1) = (w[0], w[1]);
        let (s0, s1) = (s_of(j0), s_of(j1));
        let mut node = Node::new(j0, j1, s0, s1, delta[q], delta[q + 1]);
        let mut res = 0.0f64;
        let mut u = s0;
        while u < s1 {
            let Some(d) = chunks.at(u) else {
                // Cannot happen for checked pieces; no bound then.
                res = f64::INFINITY;
                break;
            };
            let v = s1.min(d.piece.s1);
            res = res.max(chord_deviation_bound(d, u, v, node.chord(u), node.chord(v)));
            u = v;
        }
        node.res_a = res;
        node.res_b = res;
        leaves.push(node);
    }
    build_levels(leaves)
}

/// Leaves per chunk of the exact bounds, as a power of two: δ″ is bounded once per chunk.
const CHUNK_SHIFT: u32 = 2;

/// Walks a shape in increasing arc length in chunks that lie inside one piece of p and one
/// of g and span at most a given length, keeping δ = p − g on the current one
/// ([`Difference`]: one polynomial, with a bound of |δ″|).
struct Chunks<'a, 'p> {
    pieces: &'a Pieces,
    g: &'a PolyReference<'p>,
    max_len: f64,
    ip: usize,
    ig: usize,
    current: Option<Difference>,
}

impl<'a, 'p> Chunks<'a, 'p> {
    fn new(pieces: &'a Pieces, g: &'a PolyReference<'p>, max_len: f64) -> Self {
        Chunks {
            pieces,
            g,
            max_len,
            ip: 0,
            ig: 0,
            current: None,
        }
    }

    /// δ on the chunk that contains [u, …), u not before the previous call's; `None` if
    /// the pieces end before u.
    fn at(&mut self, u: f64) -> Option<&Difference> {
        let stale = match &self.current {
            Some(d) => d.piece.s1 <= u,
            None => true,
        };
        if stale {
            self.ip = self.pieces.find(self.ip, u);
            let pp = &self.pieces.lanes[self.ip];
            let (i, gp, g_end) = self.g.piece(self.ig, u);
            self.ig = i;
            let v = pp.s1.min(g_end).min(u + self.max_len);
            if v <= u {
                return None;
            }
            self.current = Some(Difference::new(pp, gp, u, v));
        }
        self.current.as_ref()
    }
}

/// Steps lo..=hi compared through one reference, with the bounding trees of shapes 0..=hi.
struct Group {
    trees: Vec<Vec<Vec<Node>>>,
}

/// Everything shared by the steps of one [`ftl_error`] call.
struct Context<'a, C> {
    shapes: Vec<Shape<'a, C>>,
    groups: Vec<Group>,
    /// Group of each step (active index).
    group_of: Vec<usize>,
    count: usize,
    /// Absolute round-off margin added to every bound (m).
    margin: f64,
    /// Relative part of the refinement tolerance.
    relative: f64,
    /// Whether the trees' bounds are exact on polynomial pieces (every shape has them), so
    /// that bounds below the shapes' lens radii still dismiss candidates.
    exact: bool,
}

/// A heap entry: node `node` at `level` of the shorter shape's tree, for the pair (partner,
/// step).
#[derive(Debug, Clone, Copy)]
struct Item {
    bound: f64,
    partner: u32,
    level: u32,
    node: u32,
}

impl PartialEq for Item {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        self.bound.total_cmp(&other.bound)
    }
}

/// Groups of steps 1..n (active indices) with geometrically growing spans, last first:
/// (lo, hi) pairs.
fn step_groups(n: usize) -> Vec<(usize, usize)> {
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
    fn new(curves: &'a [C], act: &[usize], count: usize, relative: f64) -> Self {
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
            // Coordinates are at most the pieces' weights Σ 2ᵏ|cₖ|; the curves' own
            // evaluation of their pieces (Horner's scheme, ≤ 16 ulps of the weight) and any
            // jump between pieces, where either may be evaluated.
            let (jump, weight) = pieces.iter().fold((0.0f64, 0.0f64), |m, p| {
                (m.0.max(p.jump), m.1.max(p.weight))
            });
            let scale = shapes.iter().fold(weight, |m, s| m.max(s.len));
            256.0 * f64::EPSILON * scale + 2.0 * jump
        } else {
            parallel::for_each_mut(&mut shapes, |s| s.set_slack(eta));
            let mut scale = 0.0f64;
            for s in &shapes {
                scale = s.pts.iter().fold(scale.max(s.len), |m, p| m.max(p.amax()));
            }
            256.0 * f64::EPSILON * scale
        };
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
            if let Some(pieces) = &pieces {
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

    /// Whether no tree bound against shape b as the longer one can be below `best`: with
    /// the sample bounds, while `best` is below b's smallest lens radius (as in deployments
    /// that follow the leader), so that bounds are not worth computing; never with exact
    /// bounds.
    #[inline]
    fn stuck(&self, b: usize, best: f64) -> bool {
        !self.exact && (0.0..self.shapes[b].min_rho + self.margin).contains(&best)
    }

    /// Whether an upper bound can still beat `best` by more than the tolerance.
    #[inline]
    fn worth(&self, bound: f64, best: f64) -> bool {
        bound > best + tolerance(best, self.relative)
    }

    /// (shorter, longer) of the pair of active shapes (i, k), i < k; the earlier on ties.
    #[inline]
    fn roles(&self, i: usize, k: usize) -> (usize, usize) {
        if self.shapes[i].len <= self.shapes[k].len {
            (i, k)
        } else {
            (k, i)
        }
    }

    /// Upper bound of |p_a − p_b| at a's sample arc lengths in node (level, q) of a's tree.
    fn bound(&self, trees: &[Vec<Vec<Node>>], a: usize, b: usize, level: usize, q: usize) -> f64 {
        let na = &trees[a][level][q];
        let nodes = &trees[b][level];
        let same = self.shapes[a].len == self.shapes[b].len;
        let x = na.s0 * self.shapes[b].scale;
        let mut qb = ((x as usize) >> (LEAF_SHIFT as usize + level)).min(nodes.len() - 1);
        while qb > 0 && nodes[qb].s0 > na.s0 {
            qb -= 1;
        }
        while qb + 1 < nodes.len() && nodes[qb].s1 < na.s0 {
            qb += 1;
        }
        let mut best = 0.0f64;
        loop {
            let nb = &nodes[qb];
            let (lo, hi) = (na.s0.max(nb.s0), na.s1.min(nb.s1));
            if lo <= hi {
                let d2 = (na.chord(lo) - nb.chord(lo))
                    .norm_squared()
                    .max((na.chord(hi) - nb.chord(hi)).norm_squared());
                let rb = if same { nb.res_a } else { nb.res_b };
                best = best.max(d2.sqrt() + na.res_a + rb);
            }
            if nb.s1 >= na.s1 || qb + 1 == nodes.len() {
                break;
            }
            qb += 1;
        }
        best + self.margin
    }

    /// Resolves one leaf (samples j0..j1) of a against b: updates `best` (value, s) with exact
    /// candidate values, evaluating b densely only where the interpolation bound could win.
    fn leaf(
        &self,
        a: usize,
        b: usize,
        node: &Node,
        best: &mut (f64, f64),
        queue: &mut Vec<(f64, usize)>,
    ) {
        let count = self.count;
        let n = count - 1;
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        let (j0, j1) = (node.j0 as usize, node.j1 as usize);
        // The shared end sample belongs to the next leaf, except at the tip.
        let last = if j1 == n { j1 } else { j1 - 1 };
        if sa.len == sb.len {
            // Same sample arc lengths: the candidates are distances between samples.
            for m in j0..=last {
                let v = (sa.pts[m] - sb.pts[m]).norm();
                if v > best.0 {
                    *best = (v, sample_arc_length(sa.len, m, count));
                }
            }
            return;
        }
        // Upper bounds from b's linear interpolant, |p_a − ℓ_b| + slack, with one slack for
        // the leaf (b's lens radius: a's leaf overlaps at most two of b's), compared squared.
        // Arc lengths here are right to an ulp, which the margin covers. With exact bounds
        // (no lens radii) every candidate of a leaf reached is evaluated.
        let step = sa.len / n as f64;
        let leaf_of = |m: usize| (((m as f64 * step * sb.scale) as usize).min(n - 1)) >> LEAF_SHIFT;
        let slack = if self.exact {
            f64::INFINITY
        } else {
            sb.rho[leaf_of(j0)].max(sb.rho[leaf_of(last)]) + self.margin
        };
        let beats = |e2: f64, best: f64| {
            let thr = best + tolerance(best, self.relative) - slack;
            thr < 0.0 || e2 > thr * thr
        };
        // Exact value of candidate m, updating `best`; where s is one of b's sample arc
        // lengths, b's sample is its position there.
        let exact = |m: usize, best: &mut (f64, f64)| {
            let (d2, s) = self.candidate2(a, b, m);
            // |d| = √d2 (correctly rounded) cannot exceed best below this; skips the root.
            if best.0 < 0.0 || d2 >= best.0 * best.0 * (1.0 - 4.0 * f64::EPSILON) {
                let v = d2.sqrt();
                if v > best.0 {
                    *best = (v, s);
                }
            }
        };
        if self.exact || (0.0..slack).contains(&best.0) {
            // Nothing can be dismissed yet (as in deployments that follow the leader), or
            // there are no lens radii: no bounds needed.
            for m in j0..=last {
                exact(m, best);
            }
            return;
        }
        queue.clear();
        for m in j0..=last {
            let x = m as f64 * step * sb.scale;
            let j = (x as usize).min(n - 1);
            let t = x - j as f64;
            let e2 = (sa.pts[m] - (sb.pts[j] + (sb.pts[j + 1] - sb.pts[j]) * t)).norm_squared();
            if beats(e2, best.0) {
                queue.push((e2, m));
            }
        }
        // Highest bounds first, so that the first exact values dismiss the rest.
        if queue.len() > 1 {
            queue.sort_unstable_by(|x, y| y.0.total_cmp(&x.0));
        }
        for &(e2, m) in queue.iter() {
            if !beats(e2, best.0) {
                break;
            }
            exact(m, best);
        }
    }

    /// The squared exact candidate m of the pair (a shorter, b longer) and its arc length s:
    /// |p_a(s) − p_b(s)|² at a's sample arc length s, with b's sample where s is one of b's
    /// sample arc lengths bit for bit, else b evaluated densely (the brute force's
    /// expression).
    #[inline]
    fn candidate2(&self, a: usize, b: usize, m: usize) -> (f64, f64) {
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        let (count, n) = (self.count, self.count - 1);
        let s = sample_arc_length(sa.len, m, count);
        let x = s * sb.scale;
        let j = ((x + 0.5) as usize).min(n);
        let coincide = (x - j as f64).abs() <= 8.0 * f64::EPSILON * x.max(1.0)
            && sample_arc_length(sb.len, j, count) == s;
        let pb = if coincide {
            sb.pts[j]
        } else {
            sb.curve.position(s)
        };
        ((sa.pts[m] - pb).norm_squared(), s)
    }

    /// Resolves node (level, q) of a against b depth first, the child with the higher bound
    /// first, skipping children whose bound does not beat `best`.
    #[allow(clippy::too_many_arguments)]
    fn depth_first(
        &self,
        trees: &[Vec<Vec<Node>>],
        a: usize,
        b: usize,
        level: usize,
        q: usize,
        best: &mut (f64, f64),
        queue: &mut Vec<(f64, usize)>,
        touched: &mut bool,
    ) {
        if level == 0 {
            *touched = true;
            self.leaf(a, b, &trees[a][0][q], best, queue);
            return;
        }
        if self.stuck(b, best.0) {
            // Every bound exceeds the best value (as in deployments that follow the leader):
            // bounds cannot dismiss anything, resolve the leaves directly.
            let leaves = &trees[a][0];
            *touched = true;
            for leaf in &leaves[q << level..((q + 1) << level).min(leaves.len())] {
                self.leaf(a, b, leaf, best, queue);
            }
            return;
        }
        let (c0, c1) = (2 * q, 2 * q + 1);
        let b0 = self.bound(trees, a, b, level - 1, c0);
        let b1 = if c1 < trees[a][level - 1].len() {
            self.bound(trees, a, b, level - 1, c1)
        } else {
            f64::NEG_INFINITY
        };
        let order = if b1 > b0 {
            [(c1, b1), (c0, b0)]
        } else {
            [(c0, b0), (c1, b1)]
        };
        for (c, bound) in order {
            if self.worth(bound, best.0) {
                self.depth_first(trees, a, b, level - 1, c, best, queue, touched);
            }
        }
    }

    /// d(t_k) for active shape k: (value, (partner, s) of the maximum, pairs touched).
    #[inline(never)]
    fn step(&self, k: usize) -> StepBest {
        let trees = &self.groups[self.group_of[k]].trees;
        let top = trees[k].len() - 1;
        let roots: Vec<f64> = (0..k)
            .map(|i| {
                let (a, b) = self.roles(i, k);
                self.bound(trees, a, b, top, 0)
            })
            .collect();
        let mut touched = vec![false; k];
        let mut queue = Vec::with_capacity((1 << LEAF_SHIFT) + 1);
        // Seed the best value with one exact candidate, the tip of the shorter shape of the
        // pair of the highest root bound, so that the roots it dismisses never enter the heap.
        let seed = (0..k).fold(0, |m, i| if roots[i] > roots[m] { i } else { m });
        let (a, b) = self.roles(seed, k);
        let (d2, s) = self.candidate2(a, b, self.count - 1);
        let mut best = (d2.sqrt(), s);
        let mut arg = Some((seed, best.1));
        let mut heap = BinaryHeap::with_capacity(4 * k);
        for (i, &bound) in roots.iter().enumerate() {
            if self.worth(bound, best.0) {
                heap.push(Item {
                    bound,
                    partner: i as u32,
                    level: top as u32,
                    node: 0,
                });
            }
        }
        while let Some(item) = heap.pop() {
            if !self.worth(item.bound, best.0) {
                break;
            }
            let i = item.partner as usize;
            let (a, b) = self.roles(i, k);
            let (level, q) = (item.level as usize, item.node as usize);
            if level <= DEPTH_FIRST_LEVEL || self.stuck(b, best.0) {
                let before = best.0;
                self.depth_first(
                    trees,
                    a,
                    b,
                    level,
                    q,
                    &mut best,
                    &mut queue,
                    &mut touched[i],
                );
                if best.0 > before {
                    arg = Some((i, best.1));
                }
                continue;
            }
            let below = trees[a][level - 1].len();
            for c in [2 * q, 2 * q + 1] {
                if c < below {
                    let bound = self.bound(trees, a, b, level - 1, c);
                    if self.worth(bound, best.0) {
                        heap.push(Item {
                            bound,
                            partner: i as u32,
                            level: (level - 1) as u32,
                            node: c as u32,
                        });
                    }
                }
            }
        }
        (best.0, arg, touched.iter().filter(|&&t| t).count())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Planar arc of curvature κ in the plane at angle φ about z, arc-length parametrised.
    struct Arc {
        kappa: f64,
        phi: f64,
        len: f64,
    }

    impl DenseCurve for Arc {
        fn length(&self) -> f64 {
            self.len
        }
        fn position(&self, s: f64) -> Vector3<f64> {
            let (x, z) = if self.kappa == 0.0 {
                (0.0, s)
            } else {
                (
                    (1.0 - (self.kappa * s).cos()) / self.kappa,
                    (self.kappa * s).sin() / self.kappa,
                )
            };
            Vector3::new(x * self.phi.cos(), x * self.phi.sin(), z)
        }
    }

    #[test]
    fn sample_arc_lengths_match_solution_sampling() {
        assert_eq!(sample_arc_length(0.1, 0, 1000), 0.0);
        assert_eq!(sample_arc_length(0.1, 999, 1000), 0.1);
        assert_eq!(sample_arc_length(0.1, 3, 1), 0.0);
        assert_eq!(sample_arc_length(0.3, 7, 11), 0.3 / 10.0 * 7.0);
    }

    #[test]
    fn lens_radius_bounds_a_circle_between_samples() {
        for &kappa in &[0.5, 12.0, 300.0] {
            let arc = Arc {
                kappa,
                phi: 0.3,
                len: 0.1,
            };
            for &h in &[1e-5, 1e-4, 1e-3] {
                let (a, c) = (arc.position(0.02), arc.position(0.02 + h));
                let r = lens(h * h, (c - a).norm_squared());
                let mut worst = 0.0f64;
                for i in 0..=100 {
                    let t = i as f64 / 100.0;
                    let lin = a + (c - a) * t;
                    worst = worst.max((arc.position(0.02 + t * h) - lin).norm());
                }
                // True sagitta κh²/8 against the bound κh²/(4√3) (+ round-off).
                assert!(worst <= r + 1e-17, "κ {kappa} h {h}: {worst} > {r}");
                assert!(r <= 1.2 * kappa * h * h / (4.0 * 3f64.sqrt()) + 1e-12 * h);
            }
        }
    }

    #[test]
    fn tree_residuals_bound_the_continuous_deviation() {
        let count = 301;
        let curve = Arc {
            kappa: 9.0,
            phi: 0.7,
            len: 0.08,
        };
        let refc = Arc {
            kappa: 11.0,
            phi: 0.2,
            len: 0.1,
        };
        let (mut shape, r2) = Shape::new(&curve, count, true);
        assert!(r2 <= 1.0 + 1e-15);
        let (mut refs, _) = Shape::new(&refc, count, true);
        shape.set_slack(LIPSCHITZ_SLACK);
        refs.set_slack(LIPSCHITZ_SLACK);
        let g = Reference {
            len: refs.len,
            scale: refs.scale,
            pts: &refs.pts,
        };
        let levels = build_tree(&shape, &g, LIPSCHITZ_SLACK);
        assert_eq!(levels.last().unwrap().len(), 1);
        assert_eq!(levels[0].len(), (count - 1).div_ceil(1 << LEAF_SHIFT));
        let s_of = |j: usize| sample_arc_length(curve.len, j, count);
        for level in &levels {
            for node in level {
                assert_eq!(node.s0, s_of(node.j0 as usize));
                assert_eq!(node.s1, s_of(node.j1 as usize));
                for i in 0..=200 {
                    let s = node.s0 + (node.s1 - node.s0) * i as f64 / 200.0;
                    let d = curve.position(s) - g.at(s);
                    assert!((d - node.chord(s)).norm() <= node.res_b + 1e-16);
                }
                for j in node.j0 as usize..=node.j1 as usize {
                    let d = shape.pts[j] - g.at(s_of(j));
                    assert!((d - node.chord(s_of(j))).norm() <= node.res_a + 1e-16);
                }
            }
        }
        // Leaf lens radii bound the curve's distance to its interpolant.
        for j in 0..count - 1 {
            for i in 1..10 {
                let t = i as f64 / 10.0;
                let s = s_of(j) + t * (s_of(j + 1) - s_of(j));
                let lin = shape.pts[j] + (shape.pts[j + 1] - shape.pts[j]) * t;
                assert!((curve.position(s) - lin).norm() <= shape.rho[j >> LEAF_SHIFT] + 1e-16);
            }
        }
    }

    #[test]
    fn step_groups_cover_every_step_once() {
        for n in [0, 1, 2, 3, 10, 200, 1001] {
            let groups = step_groups(n);
            let mut seen = vec![0; n];
            for &(lo, hi) in &groups {
                assert!(1 <= lo && lo <= hi && hi < n);
                assert!(hi as f64 <= GROUP_RATIO * lo as f64 + 1.0);
                seen[lo..=hi].iter_mut().for_each(|x| *x += 1);
            }
            assert!(seen.iter().skip(1).all(|&x| x == 1));
        }
    }

    #[test]
    fn rotated_arcs_match_the_closed_form() {
        // Same arc in planes φ_k: |p_a − p_b|(s) = 2|sin(Δφ/2)|(1 − cos κs)/κ, largest at the
        // shorter shape's tip.
        let kappa = 10.0;
        let shapes: Vec<Arc> = (1..=30)
            .map(|k| Arc {
                kappa,
                phi: 0.01 * k as f64,
                len: 0.004 * k as f64,
            })
            .collect();
        let times: Vec<f64> = (1..=30).map(|k| k as f64 / 30.0).collect();
        let fast = ftl_error(&shapes, &times, 200);
        let (mut want, mut at) = (0.0f64, (0, 0));
        for a in 0..30 {
            for b in a + 1..30 {
                let (sa, sb) = (&shapes[a], &shapes[b]);
                let v =
                    2.0 * ((sb.phi - sa.phi) / 2.0).sin().abs() * (1.0 - (kappa * sa.len).cos())
                        / kappa;
                if v > want {
                    (want, at) = (v, (a, b));
                }
            }
        }
        assert!(
            (fast.value - want).abs() < 1e-15,
            "{} vs {want}",
            fast.value
        );
        let w = fast.worst.unwrap();
        assert_eq!((w.k1, w.k2), at);
        assert!((w.s - shapes[at.0].len).abs() < 1e-15);
        assert_eq!((w.t1, w.t2), (times[at.0], times[at.1]));
        // Within the refinement tolerance of the brute force (bit for bit before it had one).
        let brute = ftl_error_brute_force(&shapes, &times, 200);
        assert!(fast.value <= brute.value);
        assert!(brute.value - fast.value <= refinement_tolerance(brute.value));
        for (f, b) in fast.profile.iter().zip(&brute.profile) {
            assert!(*f <= *b && b - f <= refinement_tolerance(*b));
        }
    }

    #[test]
    fn degenerate_inputs() {
        let none: Vec<Arc> = Vec::new();
        let e = ftl_error(&none, &[], 10);
        assert_eq!(
            (e.value, e.worst, e.profile.len(), e.pairs_total),
            (0.0, None, 0, 0)
        );
        let one = [Arc {
            kappa: 1.0,
            phi: 0.0,
            len: 0.1,
        }];
        let e = ftl_error(&one, &[0.5], 10);
        assert_eq!(
            (e.value, e.worst, e.profile.clone(), e.pairs_total),
            (0.0, None, vec![0.0], 0)
        );
        let two = [
            Arc {
                kappa: 1.0,
                phi: 0.0,
                len: 0.1,
            },
            Arc {
                kappa: 2.0,
                phi: 0.0,
                len: 0.0,
            },
        ];
        let e = ftl_error(&two, &[0.5, 1.0], 10);
        assert_eq!((e.value, e.worst, e.pairs_total), (0.0, None, 0));
        // One sample per shape: s = 0, where every shape starts at the origin.
        let pair = [
            Arc {
                kappa: 1.0,
                phi: 0.0,
                len: 0.1,
            },
            Arc {
                kappa: 2.0,
                phi: 1.0,
                len: 0.2,
            },
        ];
        let e = ftl_error(&pair, &[0.5, 1.0], 1);
        assert_eq!(e.value, 0.0);
        assert_eq!(e.pairs_total, 1);
    }
}
