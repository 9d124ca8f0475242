//! The checks a measured centreline must pass before it is fitted, and its chord-length
//! parameters.

use nalgebra::Vector3;

use super::FitError;

/// Fewest points a fit takes.
pub const MIN_POINTS: usize = 4;
/// A point closer than this fraction of the mean spacing to the one before it repeats it.
pub const REPEAT_FRACTION: f64 = 1e-6;
/// Largest turn (degrees) of the centreline between consecutive chords. A curve sampled
/// finely enough for its curvature to be fitted turns by far less between samples (by κh
/// rad for curvature κ and spacing h), so a larger turn means points out of order.
pub const MAX_TURN_DEGREES: f64 = 120.0;

/// Checks the points (count, finite coordinates, no repeats, no turning back) and returns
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
        if !(c.norm() > REPEAT_FRACTION * mean) {
            return Err(FitError::Repeated {
                point: i + 1,
                distance: c.norm(),
                mean_spacing: mean,
            });
        }
    }
    for (i, w) in chords.windows(2).enumerate() {
        let cos = w[0].dot(&w[1]) / (w[0].norm() * w[1].norm());
        let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
        if angle > MAX_TURN_DEGREES {
            return Err(FitError::TurnsBack {
                point: i + 1,
                angle_degrees: angle,
            });
        }
    }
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
