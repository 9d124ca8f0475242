//! The deviation of each shape of a deployment from the earlier ones, point by point along s:
//! the distance that the follow-the-leader error of eq. 14 maximises, before the maximum over
//! arc length is taken.

use crate::geometry::{sample_arc_length, DenseCurve};
use crate::numerics::parallel;

/// Per-point deviation of every shape from the shapes before it (eq. 14 along s).
///
/// For shape k, at its `points` evenly spaced arc lengths s_m = [`sample_arc_length`]`(L_k, m,
/// points)`, m = 0..points:
///
/// d_k(s) = max { |p_k(s) − p_i(s)| : i < k, L_i > 0, s ≤ L_i },
///
/// both positions evaluated densely ([`DenseCurve::position`]); 0 where no earlier shape
/// reaches s (the part just grown, and every point of the first shape). This is the distance
/// of eq. 14 between shape k and each earlier shape over their common arc length
/// 0 ≤ s ≤ min(L_i, L_k), as a function of s on shape k, so where the arc lengths of the
/// pair coincide (always at s = 0; everywhere when the lengths are equal) it takes the
/// values the error compares, and the profile d(t_k) of [`ftl_error`](super::ftl_error) is
/// its maximum over the shorter shapes' sample arc lengths.
///
/// Returns one vector of `points` values (m) per shape; a shape of zero length gets zeros.
/// Cost: Σ_k k·`points` dense evaluations, the steps in parallel (rayon, behind the `parallel` feature).
pub fn deviation_along<C: DenseCurve>(shapes: &[C], points: usize) -> Vec<Vec<f64>> {
    parallel::map_range(0..shapes.len(), |k| {
        let lk = shapes[k].length();
        let s: Vec<f64> = (0..points)
            .map(|m| sample_arc_length(lk, m, points))
            .collect();
        deviation_at(shapes, k, &s)
    })
}

/// d_k(s) of [`deviation_along`] at the given arc lengths `s` of shape `k` (m): the largest
/// distance |p_k(s) − p_i(s)| over the earlier shapes i < k of non-zero length that reach s
/// (s ≤ L_i), 0 where none does, and 0 for every s when shape k has zero length or s is not
/// in [0, L_k].
///
/// # Panics
/// If `k` is not an index of `shapes`.
pub fn deviation_at<C: DenseCurve>(shapes: &[C], k: usize, s: &[f64]) -> Vec<f64> {
    let lk = shapes[k].length();
    let reaches = |l: f64, s: f64| l > 0.0 && l.is_finite() && (0.0..=l).contains(&s);
    s.iter()
        .map(|&s| {
            if !reaches(lk, s) {
                return 0.0;
            }
            let p = shapes[k].position(s);
            shapes[..k]
                .iter()
                .filter(|c| reaches(c.length(), s))
                .map(|c| (p - c.position(s)).norm())
                .fold(0.0, f64::max)
        })
        .collect()
}
