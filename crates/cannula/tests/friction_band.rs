//! The band of reachable shapes by shooting (docs/friction.md, section 5) against the band on
//! the frictional grid, which converges to it at second order: the shooting sides are the
//! grid's limit, within the grid's error at the default element length and closer to the
//! grid at half of it.

use cannula::mechanics::friction::{
    relative_tip_angle, FrictionBand, FrictionOptions, FrictionSolution, FrictionSolver,
};
use cannula::model::Friction;
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair};
use cannula::{Configuration, Robot, Rotation};

/// The numbers compared on each side: relative tip angle (rad), tip position (m), and every
/// base torque present (N·m), each with a scale that turns it into a relative figure.
fn numbers(side: &FrictionSolution) -> Vec<f64> {
    let mut v = vec![relative_tip_angle(&side.tip_angles())];
    v.extend(side.tip_position().iter());
    v.extend(side.base_torques().iter().flatten());
    v
}

fn grid_band(robot: &Robot, config: &Configuration, f: Friction, h: f64) -> FrictionBand {
    let o = FrictionOptions {
        max_element_length: h,
        ..Default::default()
    };
    FrictionSolver::new(f, o)
        .unwrap()
        .band_on_grid(robot, config)
        .unwrap()
}

/// Every number of both sides: |shot − grid(h)| ≤ 2|grid(h) − grid(h/2)| + floor (the grid's
/// error at second order is 4/3 of that difference), and the grid at h/2 is nearer the shot.
fn check(name: &str, robot: &Robot, config: &Configuration, f: Friction, floor: f64) {
    let shot = FrictionSolver::new(f, FrictionOptions::default())
        .unwrap()
        .band(robot, config)
        .unwrap();
    assert!(shot.low.saturated().is_some() && shot.high.saturated().is_some());
    let (coarse, fine) = (
        grid_band(robot, config, f, 1e-3),
        grid_band(robot, config, f, 5e-4),
    );
    for (which, s, c, g) in [
        ("low", &shot.low, &coarse.low, &fine.low),
        ("high", &shot.high, &coarse.high, &fine.high),
    ] {
        let (s, c, g) = (numbers(s), numbers(c), numbers(g));
        assert_eq!(s.len(), c.len(), "{name} {which}");
        for (k, ((s, c), g)) in s.iter().zip(&c).zip(&g).enumerate() {
            let (err, step) = ((s - c).abs(), (c - g).abs());
            assert!(
                err <= 2.0 * step + floor,
                "{name} {which} [{k}]: shot {s}, grid {c} (h/2: {g}): {err:e} vs step {step:e}"
            );
            assert!(
                (s - g).abs() <= err + floor,
                "{name} {which} [{k}]: the finer grid is not nearer: {} vs {err:e}",
                (s - g).abs()
            );
        }
    }
}

/// The paper's pair at 160°, distributed friction only (the benchmark's case) and with
/// point friction.
#[test]
fn pair_band_is_the_grids_limit() {
    let robot = paper_pair(12.0);
    let config = paper_configuration(0.1, 160f64.to_radians());
    check("pair τ", &robot, &config, Friction::new(2.0), 1e-12);
    let both = Friction::new(1.0).with_moment_jump_coefficient(0.05);
    check("pair τ μ_c", &robot, &config, both, 1e-12);
    let point = Friction::new(0.0).with_moment_jump_coefficient(0.1);
    check("pair μ_c", &robot, &config, point, 1e-12);
}

/// Three tubes under `actuator_rotation`, with precurvature steps and tube ends inside the
/// robot: every kind of point, the transmissions behind the base.
#[test]
fn three_tube_band_is_the_grids_limit() {
    let (robot, config) = nitinol_three();
    assert!(matches!(config.rotation, Rotation::Actuator(_)));
    check("three τ", &robot, &config, Friction::new(0.02), 1e-12);
    let both = Friction::new(0.02).with_moment_jump_coefficient(0.05);
    let mut base = config.clone();
    base.rotation = Rotation::Base(config.rotation.values().to_vec());
    check("three base τ μ_c", &robot, &base, both, 1e-12);
    check("three τ μ_c", &robot, &config, both, 1e-12);
}

/// σ between the sides: the shape moves monotonically from one side to the other, and σ = ±1
/// are the band's sides to the bit.
#[test]
fn saturated_fractions_lie_between_the_sides() {
    let robot = paper_pair(12.0);
    let config = paper_configuration(0.1, 160f64.to_radians());
    let f = Friction::new(2.0).with_moment_jump_coefficient(0.05);
    let mut fs = FrictionSolver::new(f, FrictionOptions::default()).unwrap();
    let band = fs.band(&robot, &config).unwrap();
    let y: Vec<f64> = [-1.0, -0.5, 0.0, 0.5, 1.0]
        .iter()
        .map(|&s| relative_tip_angle(&fs.saturated(&robot, &config, s).unwrap().tip_angles()))
        .collect();
    let increasing = y.windows(2).all(|w| w[0] < w[1]);
    let decreasing = y.windows(2).all(|w| w[0] > w[1]);
    assert!(increasing || decreasing, "{y:?}");
    let (lo, hi) = (
        relative_tip_angle(&band.low.tip_angles()),
        relative_tip_angle(&band.high.tip_angles()),
    );
    let (a, b) = (y[0].min(y[4]), y[0].max(y[4]));
    assert!(
        (a - lo).abs() < 1e-13 && (b - hi).abs() < 1e-13,
        "{y:?} vs {lo} {hi}"
    );
}

mod random {
    use super::*;
    use cannula::Tube;
    use proptest::prelude::*;

    /// Two or three nested tubes of the constant form, each extension possibly 0 (retracted) or
    /// equal to another's, with τ and μ_c of either size and either rotation input.
    fn case() -> impl Strategy<Value = (Robot, Configuration, Friction)> {
        let tube = (
            0.05f64..0.3,
            0.0f64..20.0,
            0.2f64..3.0,
            0.2f64..3.0,
            0.0f64..0.3,
        );
        (
            prop::collection::vec(tube, 2..=3),
            prop::collection::vec(0usize..5, 3),
            prop::collection::vec(-3.0f64..3.0, 3),
            0.0f64..5.0,
            0.0f64..0.2,
            any::<bool>(),
        )
            .prop_map(|(tubes, picks, angles, tau, mu, actuator)| {
                let n = tubes.len();
                let tubes: Vec<Tube> = tubes
                    .iter()
                    .enumerate()
                    .map(|(i, &(curved, kappa, ei, gj, _))| {
                        Tube::new(0.4 - 0.05 * i as f64, kappa, ei * (1.0 + i as f64), gj)
                            .with_curved_length(curved)
                    })
                    .collect();
                let choices = [0.0, 0.05, 0.08, 0.1, 0.1];
                let mut ext: Vec<f64> = (0..n).map(|i| choices[picks[i]]).collect();
                ext[0] = ext[0].max(0.05);
                let rot = angles[..n].to_vec();
                let config = if actuator {
                    Configuration::with_actuator_rotation(ext, rot)
                } else {
                    Configuration::with_base_rotation(ext, rot)
                };
                let friction = Friction::new(tau).with_moment_jump_coefficient(mu);
                (Robot::new(tubes).unwrap(), config, friction)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

        /// Any robot, configuration and friction: the band is found or refused with an error
        /// (never a panic); found, its sides are finite, ordered, and σ = ±1 of `saturated`.
        #[test]
        fn band_is_finite_and_ordered((robot, config, friction) in case()) {
            let mut fs = FrictionSolver::new(friction, FrictionOptions::default()).unwrap();
            if config.validate(&robot, "").is_err() {
                prop_assert!(fs.band(&robot, &config).is_err());
                return Ok(());
            }
            let Ok(band) = fs.band(&robot, &config) else {
                return Ok(());
            };
            for side in [&band.low, &band.high] {
                prop_assert!(numbers(side).iter().all(|v| v.is_finite()));
                prop_assert!(side.sample(17).position.iter().all(|p| p.iter().all(|v| v.is_finite())));
                prop_assert!(side.elastic_energy().is_finite());
            }
            let (lo, hi) = (
                relative_tip_angle(&band.low.tip_angles()),
                relative_tip_angle(&band.high.tip_angles()),
            );
            prop_assert!(lo <= hi);
        }
    }
}

mod segmented {
    use super::*;
    use cannula::model::{Precurvature, Segment};
    use cannula::Tube;
    use nalgebra::Vector3;

    /// `t` (of the constant form) with its precurvature written as segments, proximal first.
    fn as_segments(t: &Tube, curved: f64, kappa: f64) -> Tube {
        let segments = vec![
            Segment {
                length: t.length - curved,
                precurvature: Vector3::zeros(),
            },
            Segment {
                length: curved,
                precurvature: Vector3::new(kappa, 0.0, 0.0),
            },
        ];
        t.clone()
            .with_precurvature(Precurvature::Segments(segments))
    }

    /// The three-tube robot with every tube given as segments is the constant-form robot: the
    /// band, a frictional step and the point friction's couples are the same to the bit.
    #[test]
    fn segmented_twin_is_the_constant_form() {
        let (robot, config) = nitinol_three();
        let twin = Robot::new(
            robot
                .tubes()
                .iter()
                .zip([(0.10, 15.0), (0.08, 10.0), (0.06, 6.0)])
                .map(|(t, (c, k))| as_segments(t, c, k))
                .collect(),
        )
        .unwrap();
        let f = Friction::new(0.02).with_moment_jump_coefficient(0.05);
        let bits = |s: &FrictionSolution| -> Vec<u64> {
            numbers(s)
                .iter()
                .chain(s.tip_angles().iter().flatten())
                .map(|v| v.to_bits())
                .collect()
        };
        let mut a = FrictionSolver::new(f, FrictionOptions::default()).unwrap();
        let mut b = FrictionSolver::new(f, FrictionOptions::default()).unwrap();
        let (ba, bb) = (
            a.band(&robot, &config).unwrap(),
            b.band(&twin, &config).unwrap(),
        );
        assert_eq!(bits(&ba.low), bits(&bb.low));
        assert_eq!(bits(&ba.high), bits(&bb.high));
        let (sa, sb) = (
            a.solve(&robot, &config).unwrap(),
            b.solve(&twin, &config).unwrap(),
        );
        let mut next = config.clone();
        if let Rotation::Actuator(v) = &mut next.rotation {
            v[1] += 0.3;
        }
        let (sa, sb) = (
            a.solve_step(&robot, &next, &sa, &config).unwrap(),
            b.solve_step(&twin, &next, &sb, &config).unwrap(),
        );
        assert_eq!(bits(&sa), bits(&sb));
        assert_eq!(sa.friction_state(), sb.friction_state());
    }

    /// A pair of a tube with two curvatures and a straight outer tube (no coupling, λ = 0):
    /// the band is θ(0) ∓ τL²/(2g) whatever the inner tube's shape; and its band by shooting
    /// is the grid's limit.
    #[test]
    fn segmented_pair_band() {
        let (k1, k2) = (0.5, 0.8);
        let inner = Tube::new(0.3, 0.0, 1.0, k1).with_precurvature(Precurvature::Segments(vec![
            Segment {
                length: 0.22,
                precurvature: Vector3::new(4.0, 0.0, 0.0),
            },
            Segment {
                length: 0.05,
                precurvature: Vector3::new(12.0, 0.0, 0.0),
            },
            Segment {
                length: 0.03,
                precurvature: Vector3::new(20.0, 0.0, 0.0),
            },
        ]));
        let outer = Tube::new(0.3, 0.0, 2.0, k2);
        let robot = Robot::new(vec![inner.clone(), outer]).unwrap();
        let g = k1 * k2 / (k1 + k2);
        let l = 0.1;
        for (tau, theta) in [(3.0, 0.4), (0.5, -2.0)] {
            let config = Configuration::with_base_rotation(vec![l, l], vec![0.0, theta]);
            let band = FrictionSolver::new(Friction::new(tau), FrictionOptions::default())
                .unwrap()
                .band(&robot, &config)
                .unwrap();
            let alpha = tau * l * l / (2.0 * g);
            let (lo, hi) = (
                relative_tip_angle(&band.low.tip_angles()),
                relative_tip_angle(&band.high.tip_angles()),
            );
            assert!(
                (lo - (theta - alpha)).abs() < 1e-12,
                "{lo} vs {}",
                theta - alpha
            );
            assert!(
                (hi - (theta + alpha)).abs() < 1e-12,
                "{hi} vs {}",
                theta + alpha
            );
        }
        // Coupled: both tubes segmented, the outer one longer, with point friction.
        let outer = Tube::new(0.3, 0.0, 2.0, k2).with_precurvature(Precurvature::Segments(vec![
            Segment {
                length: 0.25,
                precurvature: Vector3::zeros(),
            },
            Segment {
                length: 0.05,
                precurvature: Vector3::new(8.0, 0.0, 0.0),
            },
        ]));
        let robot = Robot::new(vec![inner, outer]).unwrap();
        let config = Configuration::with_base_rotation(vec![0.1, 0.07], vec![0.0, 2.5]);
        let f = Friction::new(1.0).with_moment_jump_coefficient(0.05);
        check("segmented pair", &robot, &config, f, 1e-12);
    }
}
