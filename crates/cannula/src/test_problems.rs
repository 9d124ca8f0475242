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

/// The text of `examples/paper-pair.toml`: the paper's pair, its configuration (10 cm at 0 and
/// 160°) and the Fig. 4 deployment.
pub const PAPER_PAIR_TOML: &str = include_str!("../../../examples/paper-pair.toml");

/// `examples/paper-pair.toml`, parsed.
pub fn paper_pair_file() -> crate::io::InputFile {
    crate::io::parse_str(
        PAPER_PAIR_TOML,
        crate::io::Format::Toml,
        "examples/paper-pair.toml",
    )
    .expect("examples/paper-pair.toml is valid")
}

/// The paper's tube pair (Sec. VII) as `examples/paper-pair.toml` gives it: two 0.30-m tubes
/// precurved over their whole length, EI = 1 N·m², GJ = EI/1.3 (ν = 0.3); here with
/// curvature `kappa` (the file has 12 1/m).
pub fn paper_pair(kappa: f64) -> crate::Robot {
    let tubes = paper_pair_file()
        .robot
        .tubes()
        .iter()
        .map(|t| t.clone().with_curvature(kappa))
        .collect();
    crate::Robot::new(tubes).expect("valid tubes")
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

/// Five staggered, precurved tubes with an actuator input: a tube count for which the
/// integrators have no code specialised at compile time.
pub fn five_tubes() -> (crate::Robot, crate::Configuration) {
    let tubes = (0..5)
        .map(|i| {
            let ei = [0.5, 0.8, 1.2, 1.8, 2.5][i];
            crate::Tube::new(0.4 - 0.05 * i as f64, 10.0 - i as f64, ei, 0.75 * ei)
                .with_curved_length(0.05)
        })
        .collect();
    let config = crate::Configuration::with_actuator_rotation(
        (0..5).map(|i| 0.2 - 0.03 * i as f64).collect(),
        vec![0.3, 2.0, -1.0, 1.2, -0.4],
    );
    (crate::Robot::new(tubes).expect("valid tubes"), config)
}

/// A curve that counts its dense evaluations ([`DenseCurve::position`]) in `dense`, so tests
/// and benchmarks can measure how much work the FTL metric does; evenly spaced samples go
/// through the inner curve's own sampler and are not counted.
///
/// [`DenseCurve::position`]: crate::geometry::DenseCurve::position
#[derive(Debug)]
pub struct Counted<'a, C> {
    /// The curve measured.
    pub inner: &'a C,
    /// Dense evaluations so far.
    pub dense: &'a std::sync::atomic::AtomicUsize,
}

impl<'a, C> Counted<'a, C> {
    /// Every curve of `curves`, counting into the one `dense`.
    pub fn all(curves: &'a [C], dense: &'a std::sync::atomic::AtomicUsize) -> Vec<Self> {
        curves
            .iter()
            .map(|inner| Counted { inner, dense })
            .collect()
    }
}

impl<C: crate::geometry::DenseCurve> crate::geometry::DenseCurve for Counted<'_, C> {
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn position(&self, s: f64) -> Vector3<f64> {
        self.dense
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.inner.position(s)
    }
    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        self.inner.sample_positions(count, out)
    }
    fn polynomial_pieces(&self, out: &mut Vec<crate::geometry::PolynomialPiece>) -> bool {
        self.inner.polynomial_pieces(out)
    }
}

/// The loaded benchmarks' tissue-like tip load on the paper pair: 0.2 N sideways, 0.1 N
/// against the tip (base frame).
pub fn pair_tip_load() -> crate::model::Loads {
    crate::model::Loads {
        tip_force: Vector3::new(0.0, 0.2, -0.1),
        ..crate::model::Loads::default()
    }
}

/// [`nitinol_three`] of nitinol (ρ = 6450 kg/m³) under its own weight, gravity across the
/// base axis: the robot, the configuration and the loads.
pub fn heavy_nitinol_three() -> (crate::Robot, crate::Configuration, crate::model::Loads) {
    let (robot, config) = nitinol_three();
    let heavy = crate::Robot::new(
        robot
            .tubes()
            .iter()
            .map(|t| t.clone().with_density(6450.0))
            .collect(),
    )
    .expect("the nitinol tubes with a density");
    let gravity = crate::model::Loads {
        gravity: Vector3::new(0.0, -9.81, 0.0),
        ..crate::model::Loads::default()
    };
    (heavy, config, gravity)
}

/// The optimiser's fast setting of the benchmarks and examples (docs/optimize.md, "Fast
/// setting"): one knot, 80 evaluations, 20 × 100 coarse and 40 × 200 final resolution.
pub fn fast_optimize_settings() -> crate::study::optimize::OptimizeSettings {
    crate::study::optimize::OptimizeSettings {
        knots: 1,
        budget: 80,
        steps: 40,
        samples: 200,
        coarse_steps: 20,
        coarse_samples: 100,
        ..Default::default()
    }
}
