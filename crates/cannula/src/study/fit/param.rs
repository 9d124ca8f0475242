//! Parameter correction: the points' parameters t_i taken from the fitted curve itself.
//!
//! The first fit parametrises the points by their chord length. With noise, the chords are
//! lengthened by the noise across the curve (by about 2σ²/h each, h the spacing) and that
//! error builds up along the curve like a random walk, so the fit would have to follow
//! parameters that wander by more than σ. Each correction pass sets t_i to the arc length
//! (scaled to L) of the point of the fitted curve closest to P_i, its **foot** (Hoschek's
//! parameter correction), and fits again; then only the noise across the curve is left in
//! the residuals, and the chord-length error is gone.

use nalgebra::Vector3;

use super::bspline::Spline;
use super::frame::ArcLength;

/// Most Newton steps to a foot.
const FOOT_STEPS: usize = 30;

/// The parameter of the point of `spline` closest to `p`, by Newton's method on
/// g(t) = (x(t) − P)·x′(t) = 0, g′ = |x′|² + (x − P)·x″, from `start`, within [0, L].
fn foot(spline: &Spline, p: &Vector3<f64>, start: f64, length: f64) -> f64 {
    let mut t = start.clamp(0.0, length);
    for _ in 0..FOOT_STEPS {
        let [x, dx, ddx, _] = spline.eval(t);
        let g = (x - p).dot(&dx);
        let dg = dx.norm_squared() + (x - p).dot(&ddx);
        // Where g′ ≤ 0 (far from the curve, near a point of high curvature) Newton's step
        // would climb: step along −g instead, by the speed alone.
        let step = if dg > 0.0 {
            g / dg
        } else {
            g / dx.norm_squared().max(f64::MIN_POSITIVE)
        };
        let next = (t - step).clamp(0.0, length);
        let done = (next - t).abs() <= 1e-14 * length;
        t = next;
        if done {
            break;
        }
    }
    t
}

/// The corrected parameters: for each point, the arc length of its foot on the curve
/// scaled to L, L λ(t_foot)/Λ, the foot searched from the point's current parameter.
pub(super) fn corrected(
    spline: &Spline,
    points: &[Vector3<f64>],
    t: &[f64],
    length: f64,
) -> Vec<f64> {
    let arc = ArcLength::new(spline, length);
    let scale = length / arc.total();
    points
        .iter()
        .zip(t)
        .map(|(p, &ti)| (arc.at(foot(spline, p, ti, length)) * scale).clamp(0.0, length))
        .collect()
}
