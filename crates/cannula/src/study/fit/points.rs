//! The checks a measured centreline must pass: before it is fitted (count, finite
//! coordinates, no repeats) with its chord-length parameters, and after (the order of its
//! points along the fitted curve).

use nalgebra::Vector3;

use super::FitError;

/// Fewest points a fit takes.
pub const MIN_POINTS: usize = 4;
/// A point closer than this fraction of the mean spacing to the one before it repeats it.
pub const REPEAT_FRACTION: f64 = 1e-6;
/// Largest turn (degrees) of the centreline at a point, between the chords to the points
/// a stride k before and after it. A curve sampled finely enough for its curvature to be
/// fitted turns by far less over a stride (by κkh rad for curvature κ and spacing h), so a
/// larger turn means points out of order.
pub const MAX_TURN_DEGREES: f64 = 120.0;
/// The stride k is the fewest points whose chord kh̄ is this many times the noise σ̂₀
/// (h̄ the mean spacing), so that the noise turns a stride's chord by a few degrees at most
/// and noise heavier than the spacing is not taken for points out of order.
pub const STRIDE_NOISES: f64 = 10.0;
/// Median of the length of a standard normal vector in three dimensions (the χ distribution
/// with 3 degrees of freedom).
const CHI3_MEDIAN: f64 = 1.538_172_254_455_638;

/// Checks the points (count, finite coordinates, no repeats, in order) and returns
/// t_i = L c_i / C, the cumulative chord length c_i scaled to the tube's length L (C the
/// whole chord length).
pub(super) fn parameters(points: &[Vector3<f64>], length: f64) -> Result<Vec<f64>, FitError> {
    if points.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints {
            count: points.len(),
        });
    }
    for (point, p) in points.iter().enumerate() {
        if let Some(axis) = (0..3).find(|&i| !p[i].is_finite()) {
            return Err(FitError::NotFinite {
                point,
                axis: ["x", "y", "z"][axis],
                value: p[axis],
            });
        }
    }
    let chords: Vec<Vector3<f64>> = points.windows(2).map(|w| w[1] - w[0]).collect();
    let total: f64 = chords.iter().map(|c| c.norm()).sum();
    let mean = total / chords.len() as f64;
    for (i, c) in chords.iter().enumerate() {
        if c.norm() <= REPEAT_FRACTION * mean {
            return Err(FitError::Repeated {
                point: i + 1,
                distance: c.norm(),
                mean_spacing: mean,
            });
        }
    }
    check_turns(points, mean)?;
    let mut t = Vec::with_capacity(points.len());
    let mut c = 0.0;
    t.push(0.0);
    for (i, chord) in chords.iter().enumerate() {
        c += chord.norm();
        t.push(if i + 1 == chords.len() {
            length
        } else {
            length * c / total
        });
    }
    Ok(t)
}

/// σ̂₀, a robust estimate of the noise of one coordinate from the second differences
/// D_i = P_{i+1} − 2P_i + P_{i−1}: for noise alone D_i ~ N(0, 6σ²) in each coordinate, so
/// σ̂₀ = median |D_i| / (√6 · median χ₃). The curve's own curvature adds h²κ to D_i, which
/// only makes σ̂₀ larger (the stride longer). The median ignores a few points out of order.
fn robust_noise(points: &[Vector3<f64>]) -> f64 {
    let mut d: Vec<f64> = points
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).norm())
        .collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2] / (6f64.sqrt() * CHI3_MEDIAN)
}

/// Checks that the centreline does not turn back: at each point, the chords to the points a
/// stride k before and after it (k from [`STRIDE_NOISES`]) turn by at most
/// [`MAX_TURN_DEGREES`].
fn check_turns(points: &[Vector3<f64>], mean_spacing: f64) -> Result<(), FitError> {
    let n = points.len();
    let stride = (STRIDE_NOISES * robust_noise(points) / mean_spacing).ceil() as usize;
    let stride = stride.clamp(1, (n - 1) / 2);
    for i in stride..n - stride {
        let (a, b) = (
            points[i] - points[i - stride],
            points[i + stride] - points[i],
        );
        let angle = a.angle(&b).to_degrees();
        if angle > MAX_TURN_DEGREES {
            return Err(FitError::TurnsBack {
                point: i,
                angle_degrees: angle,
                stride,
            });
        }
    }
    Ok(())
}
