//! A shape sampled once for the branch and bound (item 1 of the algorithm), with the lens
//! radii that pin it down between its samples (item 2).

use nalgebra::Vector3;

use super::tree::LEAF_SHIFT;
use crate::geometry::DenseCurve;

/// Lens radius from the squared effective spacing ((1 + η)h)² and the squared chord: the
/// largest distance between a (1 + η)-Lipschitz curve and its linear interpolant between two
/// of its points, √(H² − c²)/2.
#[inline]
pub(super) fn lens(hh2: f64, c2: f64) -> f64 {
    if hh2 > c2 {
        0.5 * (hh2 - c2).sqrt()
    } else {
        0.0
    }
}

/// A shape prepared for the branch and bound.
pub(super) struct Shape<'a, C> {
    pub(super) curve: &'a C,
    pub(super) len: f64,
    /// (M − 1)/L: sample intervals per unit arc length.
    pub(super) scale: f64,
    pub(super) pts: Vec<Vector3<f64>>,
    /// Per leaf, the smallest squared chord of its sample intervals.
    pub(super) min_chord2: Vec<f64>,
    /// Per leaf, the lens radius of p (largest distance to its linear interpolant there).
    pub(super) rho: Vec<f64>,
    /// The smallest of `rho`: no bound involving this shape as the longer one is below it.
    pub(super) min_rho: f64,
}

impl<'a, C: DenseCurve> Shape<'a, C> {
    /// Samples the curve; with `chords`, also the smallest squared chord per leaf (for the
    /// lens radii) and the largest (chord / spacing)² seen, which it returns (else 0).
    #[inline(never)]
    pub(super) fn new(curve: &'a C, count: usize, chords: bool) -> (Self, f64) {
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

    /// The lens radii of the leaves for the relative Lipschitz slack η, and their smallest.
    pub(super) fn set_slack(&mut self, eta: f64) {
        let hh = (1.0 + eta) * self.len / (self.pts.len() - 1) as f64;
        self.rho = self
            .min_chord2
            .iter()
            .map(|&c2| lens(hh * hh, c2))
            .collect();
        self.min_rho = self.rho.iter().fold(f64::INFINITY, |m, &r| m.min(r));
    }
}
