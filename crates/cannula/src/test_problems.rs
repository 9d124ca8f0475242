//! Robots with closed-form answers, shared by tests, benchmarks and examples.
//!
//! Where no tube is twisted (u_z = u_z* everywhere: one tube, or tubes whose curvatures lie
//! in one plane with equal torsion), the curvature of the backbone tube's material frame is
//! constant on each segment, so the backbone is a chain of circular arcs or helices with an
//! exact expression: `R(σ) = R₀ exp(σ[u]×)` and
//! `p(σ) = p₀ + R₀ (sin wσ/w · e₃ + (1 − cos wσ)/w · n × e₃ + (σ − sin wσ/w)(n·e₃) n)`,
//! w = |u|, n = u/w. This module evaluates such chains.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A piece of a chain: `length` (m) of constant material-frame curvature `u` (1/m), entered
/// after turning the frame by `turn` (rad) about its z axis (the hand-over to another tube's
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

/// A chain of constant-curvature pieces starting at p = 0 with frame `R(0) = R_z(rotation)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Angle of R(0) about z (rad).
    pub rotation: f64,
    /// The pieces, from s = 0.
    pub pieces: Vec<Piece>,
}

fn rz(a: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), a).into_inner()
}

/// Position and frame after σ along constant curvature `u`, from the identity.
pub fn constant_curvature(u: &Vector3<f64>, sigma: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let w = u.norm();
    let e3 = Vector3::z();
    let r = Rotation3::new(u * sigma).into_inner();
    if w * sigma < 1e-9 {
        // Series to second order: p = σ e₃ + σ²/2 u × e₃.
        return (e3 * sigma + u.cross(&e3) * (sigma * sigma / 2.0), r);
    }
    let n = u / w;
    let (s, c) = (w * sigma).sin_cos();
    let p = e3 * (s / w) + n.cross(&e3) * ((1.0 - c) / w) + n * (n.dot(&e3) * (sigma - s / w));
    (p, r)
}

impl Chain {
    /// Total length (m).
    pub fn length(&self) -> f64 {
        self.pieces.iter().map(|p| p.length).sum()
    }

    /// Position and frame at arc length `s` (clamped to the chain).
    pub fn pose(&self, s: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let mut p = Vector3::zeros();
        let mut r = rz(self.rotation);
        let mut left = s.max(0.0);
        for piece in &self.pieces {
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

    /// Position at `s`.
    pub fn position(&self, s: f64) -> Vector3<f64> {
        self.pose(s).0
    }
}

/// The sign check of one circular tube: tip of curvature κ, base angle θ, length L:
/// `((1 − cos κL)/κ · sin θ, −(1 − cos κL)/κ · cos θ, sin(κL)/κ)`.
pub fn single_arc_tip(kappa: f64, theta: f64, length: f64) -> Vector3<f64> {
    let r = (1.0 - (kappa * length).cos()) / kappa;
    Vector3::new(
        r * theta.sin(),
        -r * theta.cos(),
        (kappa * length).sin() / kappa,
    )
}

/// The paper's tube pair (Sec. VII): two 0.30-m tubes precurved over their whole length with
/// curvature `kappa`, EI = 1 N·m², GJ = EI/1.3 (ν = 0.3).
pub fn paper_pair(kappa: f64) -> crate::Robot {
    let t = crate::Tube::new(0.3, kappa, 1.0, 1.0 / 1.3);
    crate::Robot::new(vec![t.clone(), t]).expect("valid tubes")
}

/// The paper's configuration: both tubes extended by `length` at base angles 0 and `angle`.
pub fn paper_configuration(length: f64, angle: f64) -> crate::Configuration {
    crate::Configuration::with_base_rotation(vec![length, length], vec![0.0, angle])
}

/// The three-tube nitinol robot of `examples/nitinol-three-tube.toml` (E = 50 GPa, ν = 0.33,
/// straight transmissions with precurved tips) and its configuration: extensions 0.15, 0.10,
/// 0.05 m, actuators at 0°, 60° and 120°.
pub fn nitinol_three() -> (crate::Robot, crate::Configuration) {
    let e = 50e9;
    let g = crate::model::shear_modulus(e, 0.33);
    let tubes = vec![
        crate::Tube::from_material(0.40, 15.0, e, g, 0.92e-3, 0.64e-3).with_curved_length(0.10),
        crate::Tube::from_material(0.30, 10.0, e, g, 1.40e-3, 1.06e-3).with_curved_length(0.08),
        crate::Tube::from_material(0.20, 6.0, e, g, 2.00e-3, 1.60e-3).with_curved_length(0.06),
    ];
    let config = crate::Configuration::with_actuator_rotation(
        vec![0.15, 0.10, 0.05],
        vec![0.0, 60f64.to_radians(), 120f64.to_radians()],
    );
    (crate::Robot::new(tubes).expect("valid tubes"), config)
}
