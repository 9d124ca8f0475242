//! Robots with closed-form answers, shared by tests, benchmarks and examples.
//!
//! The closed-form chains of arcs and helices live in [`crate::geometry::helix`]; they are
//! re-exported here for the tests that use them.

use nalgebra::Vector3;

pub use crate::geometry::helix::{constant_curvature, Chain, Piece};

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
