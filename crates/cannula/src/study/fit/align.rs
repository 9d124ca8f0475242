//! The residual of a fit: the distances of the measured points from the fitted tube's free
//! shape after the rigid motion that brings them closest (the points may be in any frame).
//!
//! The motion is found by iterating closest points (ICP): start from the points' own arc
//! lengths on the fit, take the best rotation and translation for these pairs (Kabsch: the
//! SVD of the cross-covariance), move every point's partner to the closest point of the
//! shape, and repeat while the RMS distance falls. Each pass lowers it (the motion is best for
//! the pairs, the partners are closest for the motion), so it ends at a local minimum.

use nalgebra::{Matrix3, Vector3};

use crate::mechanics::torsion::Solution;

/// Most passes of closest points.
const MAX_PASSES: usize = 100;
/// Most Gauss–Newton steps to a point's closest point on the shape.
const FOOT_STEPS: usize = 30;

/// How closely the fitted tube's free shape reproduces the points.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Root-mean-square distance of the points from the shape (m), after the alignment.
    pub rms: f64,
    /// Largest distance of a point from the shape (m), after the alignment.
    pub max: f64,
    /// Index (0-based) of the point at the largest distance.
    pub worst: usize,
    /// Rotation of the alignment: point P goes to `rotation · P + translation`, in the frame
    /// of the tube's free shape (p(0) = 0, leaving along +z, material x axis along +x).
    pub rotation: Matrix3<f64>,
    /// Translation of the alignment (m).
    pub translation: Vector3<f64>,
    /// The arc length σ (m) of each point's closest point on the shape.
    pub arc_length: Vec<f64>,
}

/// The rotation R and translation c minimising Σ |R a_i + c − b_i|² (Kabsch).
fn best_motion(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> (Matrix3<f64>, Vector3<f64>) {
    let n = a.len() as f64;
    let ca = a.iter().sum::<Vector3<f64>>() / n;
    let cb = b.iter().sum::<Vector3<f64>>() / n;
    let h: Matrix3<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p - ca) * (q - cb).transpose())
        .sum();
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (Matrix3::identity(), cb - ca);
    };
    let v = vt.transpose();
    let sign = if (v * u.transpose()).determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, sign)) * u.transpose();
    (r, cb - r * ca)
}

/// The arc length of the point of `shape` closest to `q`, by Gauss–Newton from `s`:
/// σ ← σ + (q − p(σ))·T(σ), clamped to the shape.
fn foot(shape: &Solution, q: &Vector3<f64>, mut s: f64) -> f64 {
    let length = shape.length();
    for _ in 0..FOOT_STEPS {
        let (p, r) = shape.pose(s);
        let next = (s + (q - p).dot(&r.column(2).into_owned())).clamp(0.0, length);
        let done = (next - s).abs() <= 1e-15 * length;
        s = next;
        if done {
            break;
        }
    }
    s
}

/// The residual of `points` from `shape`, starting from the arc lengths `sigma` (one per
/// point).
pub(super) fn residual(points: &[Vector3<f64>], shape: &Solution, mut sigma: Vec<f64>) -> Residual {
    let mut best: Option<Residual> = None;
    for _ in 0..MAX_PASSES {
        let partners: Vec<Vector3<f64>> = sigma.iter().map(|&s| shape.position(s)).collect();
        let (rotation, translation) = best_motion(points, &partners);
        let mut sum = 0.0;
        let (mut max, mut worst) = (0.0, 0);
        for (i, p) in points.iter().enumerate() {
            let q = rotation * p + translation;
            sigma[i] = foot(shape, &q, sigma[i]);
            let d = (q - shape.position(sigma[i])).norm();
            sum += d * d;
            if d > max {
                (max, worst) = (d, i);
            }
        }
        let rms = (sum / points.len() as f64).sqrt();
        let improved = best.as_ref().map_or(true, |b| rms < b.rms * (1.0 - 1e-12));
        if !improved {
            break;
        }
        best = Some(Residual {
            rms,
            max,
            worst,
            rotation,
            translation,
            arc_length: sigma.clone(),
        });
    }
    best.expect("at least one pass")
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn the_best_motion_undoes_a_rigid_motion() {
        let a: Vec<Vector3<f64>> = (0..7)
            .map(|i| {
                let t = i as f64;
                Vector3::new(t.sin(), 0.3 * t, (0.7 * t).cos())
            })
            .collect();
        let r = Rotation3::from_euler_angles(0.4, -1.2, 2.5).into_inner();
        let c = Vector3::new(0.1, -2.0, 0.5);
        let b: Vec<Vector3<f64>> = a.iter().map(|p| r * p + c).collect();
        let (rr, cc) = best_motion(&a, &b);
        assert!((rr - r).norm() < 1e-12);
        assert!((cc - c).norm() < 1e-12);
        // A mirror image is not a rigid motion: the result stays a rotation.
        let m: Vec<Vector3<f64>> = b.iter().map(|p| Vector3::new(-p.x, p.y, p.z)).collect();
        let (rm, _) = best_motion(&a, &m);
        assert!((rm.determinant() - 1.0).abs() < 1e-12);
    }
}
