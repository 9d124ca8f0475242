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
//!
//! # Files
//!
//! One concept each: `result.rs` (what is returned, [`FtlMetric`] and [`WorstPair`], and its
//! assembly from the steps' maxima), `brute_force.rs` (the definition), `shape.rs` (a shape
//! sampled once, with its lens radii), `tree.rs` (the bounding trees' nodes and levels),
//! `sampled.rs` (trees with the sample bounds), `polynomial.rs` (trees with the exact bounds
//! on polynomial pieces), `context.rs` (the reference groups and their trees, shared by the
//! steps), `search.rs` (the best-first, then depth-first search of one step) and `leaf.rs`
//! (the exact candidates of one leaf).

mod brute_force;
mod context;
mod leaf;
mod polynomial;
mod result;
mod sampled;
mod search;
mod shape;
mod tree;

use crate::geometry::DenseCurve;
use crate::numerics::parallel;

pub use crate::geometry::sample_arc_length;
pub use brute_force::ftl_error_brute_force;
pub use result::{FtlMetric, WorstPair};

use context::Context;
use result::{active, assemble, StepBest};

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

#[cfg(test)]
mod tests {
    use super::context::{step_groups, GROUP_RATIO, LIPSCHITZ_SLACK};
    use super::sampled::{build_tree, Reference};
    use super::shape::{lens, Shape};
    use super::tree::LEAF_SHIFT;
    use super::*;
    use nalgebra::Vector3;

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
