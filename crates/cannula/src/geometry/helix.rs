//! Closed-form kinematics of chains of constant-curvature, constant-torsion segments (circular
//! arcs and helices).
//!
//! Where no tube is twisted (u_z = u_z* everywhere: one tube, or tubes whose curvatures lie
//! in one plane with equal torsion, Sec. V.D), the curvature of the backbone's frame is
//! constant on each segment, so the backbone is a chain of circular arcs or helices with an
//! exact expression (eq. 1 integrated in closed form): `R(σ) = R₀ exp(σ[u]×)` and
//! `p(σ) = p₀ + R₀ (sin wσ/w · e₃ + (1 − cos wσ)/w · n × e₃ + (σ − sin wσ/w)(n·e₃) n)`,
//! w = |u|, n = u/w. A segment with `u = [κ, 0, τ]` is a helix of curvature κ and torsion τ
//! (an arc when τ = 0).

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A piece of a chain: `length` (m) of constant frame curvature `u` (1/m), entered after
/// turning the frame by `turn` (rad) about its z axis (the hand-over to another tube's
/// material frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Arc length of the piece (m).
    pub length: f64,
    /// Curvature vector in the frame (1/m).
    pub u: Vector3<f64>,
    /// Turn about z before the piece (rad).
    pub turn: f64,
}

impl Piece {
    /// A helix segment of curvature `kappa` and torsion `tau`, `u = [κ, 0, τ]`, no turn.
    pub fn helix(length: f64, kappa: f64, tau: f64) -> Piece {
        Piece {
            length,
            u: Vector3::new(kappa, 0.0, tau),
            turn: 0.0,
        }
    }
}

/// A chain of constant-curvature pieces starting at p = 0 with frame `R(0) = R_z(rotation)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Angle of R(0) about z (rad).
    pub rotation: f64,
    /// The pieces, from s = 0.
    pub pieces: Vec<Piece>,
}

/// `R_z(a)`, the rotation by `a` about z.
pub fn rz(a: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), a).into_inner()
}

/// Position and frame after σ along constant curvature `u`, from the identity (the
/// closed form in the module documentation).
pub fn constant_curvature(u: &Vector3<f64>, sigma: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let w = u.norm();
    let e3 = Vector3::z();
    let r = Rotation3::new(u * sigma).into_inner();
    if w * sigma.abs() < 1e-9 {
        // Series to second order: p = σ e₃ + σ²/2 u × e₃.
        return (e3 * sigma + u.cross(&e3) * (sigma * sigma / 2.0), r);
    }
    let n = u / w;
    let (s, c) = (w * sigma).sin_cos();
    let p = e3 * (s / w) + n.cross(&e3) * ((1.0 - c) / w) + n * (n.dot(&e3) * (sigma - s / w));
    (p, r)
}

/// Position and frame at arc length `s` of the chain of `pieces` from `R(0) = R_z(rotation)`
/// (clamped to `[0, Σ length]`).
pub fn chain_pose(rotation: f64, pieces: &[Piece], s: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let mut p = Vector3::zeros();
    let mut r = rz(rotation);
    let mut left = s.max(0.0);
    for piece in pieces {
        r *= rz(piece.turn);
        let sigma = left.min(piece.length);
        let (dp, dr) = constant_curvature(&piece.u, sigma);
        p += r * dp;
        r *= dr;
        left -= sigma;
        if left <= 0.0 {
            break;
        }
    }
    (p, r)
}

/// Tip position and frame of the whole chain, and the derivative of the tip position with
/// respect to each piece's length: growing piece j at its end moves the rest rigidly, so
/// `∂p_tip/∂ℓ_j = t_j + ω_j × (p_tip − p_j)` with `t_j = R_j e₃`, `ω_j = R_j u_j` at the
/// piece's end (p_j, R_j). `derivatives` gets one entry per piece.
pub fn chain_tip_derivatives(
    rotation: f64,
    pieces: &[Piece],
    derivatives: &mut [Vector3<f64>],
) -> (Vector3<f64>, Matrix3<f64>) {
    let total: f64 = pieces.iter().map(|q| q.length).sum();
    let (tip, tip_frame) = chain_pose(rotation, pieces, total);
    let mut p = Vector3::zeros();
    let mut r = rz(rotation);
    for (piece, d) in pieces.iter().zip(derivatives.iter_mut()) {
        r *= rz(piece.turn);
        let (dp, dr) = constant_curvature(&piece.u, piece.length);
        p += r * dp;
        r *= dr;
        *d = r * Vector3::z() + (r * piece.u).cross(&(tip - p));
    }
    (tip, tip_frame)
}

impl Chain {
    /// Total length (m).
    pub fn length(&self) -> f64 {
        self.pieces.iter().map(|p| p.length).sum()
    }

    /// Position and frame at arc length `s` (clamped to the chain).
    pub fn pose(&self, s: f64) -> (Vector3<f64>, Matrix3<f64>) {
        chain_pose(self.rotation, &self.pieces, s)
    }

    /// Position at `s`.
    pub fn position(&self, s: f64) -> Vector3<f64> {
        self.pose(s).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helix_closed_form() {
        // A helix of curvature κ and torsion τ about the axis n = u/|u|: radius κ/w², pitch
        // per radian τ/w²; after one full turn (σ = 2π/w) it has advanced 2πτ/w² along n.
        let (k, t) = (12.0, 5.0);
        let u = Vector3::new(k, 0.0, t);
        let w = u.norm();
        let (p, r) = constant_curvature(&u, 2.0 * std::f64::consts::PI / w);
        let n = u / w;
        let expected = n * (2.0 * std::f64::consts::PI * t / (w * w));
        assert!((p - expected).norm() < 1e-14, "{p} vs {expected}");
        assert!((r - Matrix3::identity()).norm() < 1e-13);
    }

    #[test]
    fn derivatives_match_central_differences() {
        let pieces = [
            Piece::helix(0.05, 8.0, 3.0),
            Piece::helix(0.03, -4.0, 3.0),
            Piece::helix(0.02, 0.0, 0.0),
        ];
        let mut d = [Vector3::zeros(); 3];
        let (tip, _) = chain_tip_derivatives(0.4, &pieces, &mut d);
        assert!((tip - chain_pose(0.4, &pieces, 1.0).0).norm() < 1e-15);
        let h = 1e-6;
        for j in 0..3 {
            let mut a = pieces;
            let mut b = pieces;
            a[j].length += h;
            b[j].length -= h;
            let fd = (chain_pose(0.4, &a, 1.0).0 - chain_pose(0.4, &b, 1.0).0) / (2.0 * h);
            assert!((fd - d[j]).norm() < 1e-8, "piece {j}: {fd} vs {}", d[j]);
        }
    }
}
