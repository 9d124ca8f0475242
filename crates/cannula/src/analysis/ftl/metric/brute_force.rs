//! The FTL error E of eq. 14 by its definition: the reference of the fast path.

use nalgebra::Vector3;

use super::result::{active, assemble, FtlMetric, StepBest};
use super::sample_arc_length;
use crate::geometry::DenseCurve;

/// The FTL error E of eq. 14 by its definition: every pair, every sample of the shorter shape,
/// one dense evaluation of the longer — K(K−1)/2·M evaluations, sequential. The reference for
/// [`ftl_error`](super::ftl_error); see the [module documentation](super).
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
