//! What [`ftl_error`](super::ftl_error) returns — E of eq. 14, where it is reached and the
//! per-step profile — and its assembly from the steps' maxima.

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
pub(super) fn active(l: f64) -> bool {
    l > 0.0 && l.is_finite()
}

/// The outcome of one step: (d(t_k), (partner as an index of the active shapes, sample arc
/// length) of the maximum, pairs examined sample by sample).
pub(super) type StepBest = (f64, Option<(usize, f64)>, usize);

/// Assemble the result from per-step maxima (index into the active list, step best).
pub(super) fn assemble(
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
