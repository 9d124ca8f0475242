//! Properties over random valid robots and deployments (proptest), the invariants that the
//! fuzzing of issue 8 used: no panic or NaN, R orthonormal, |p'| = 1, single tubes on the
//! closed form of a circular arc, and `possible = true` ⇒ E ≤ 1e-9 m on deployments built
//! from the exact families of Sec. V.D–E with their stops anywhere on the path, and on
//! perturbed and broken ones. Sized for CI (a few seconds in release on two cores).

use std::f64::consts::PI;

use cannula::ftl::analyze;
use cannula::{Configuration, Deployment, Robot, SolveError, SolverOptions, Tube, Waypoint};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

fn opts() -> SolverOptions {
    SolverOptions::default()
}

// ---------------------------------------------------------------------------------------
// Random robots and configurations.

/// One tube: 5–40 cm, curved over 20–100 % of it, |κ| ≤ 25 1/m, a helix one time in three,
/// EI in [0.05, 2] N·m², EI/GJ in [0.8, 1.6] (ν from −0.2 to 0.6).
fn tube() -> impl Strategy<Value = Tube> {
    (
        0.05..0.4f64,
        0.2..=1.0f64,
        prop_oneof![Just(0.0), -25.0..25.0f64],
        prop_oneof![2 => Just(0.0), 1 => -15.0..15.0f64],
        0.05..2.0f64,
        0.8..1.6f64,
    )
        .prop_map(|(length, frac, kappa, tau, ei, ratio)| {
            Tube::new(length, kappa, ei, ei / ratio)
                .with_torsion(tau)
                .with_curved_length(length * frac)
        })
}

/// A robot of 1–4 tubes and a configuration of it: each tube out by −5 mm to its length,
/// angles in [−π, π], at s = 0 or at the actuators.
fn robot_and_config() -> impl Strategy<Value = (Robot, Configuration)> {
    proptest::collection::vec(tube(), 1..=4).prop_flat_map(|tubes| {
        let n = tubes.len();
        let ext: Vec<_> = tubes.iter().map(|t| -0.005..=t.length).collect();
        (
            Just(tubes),
            ext,
            proptest::collection::vec(-PI..PI, n),
            any::<bool>(),
        )
            .prop_map(|(tubes, ext, rot, actuator)| {
                let robot = Robot::new(tubes).unwrap();
                let config = if actuator {
                    Configuration::with_actuator_rotation(ext, rot)
                } else {
                    Configuration::with_base_rotation(ext, rot)
                };
                (robot, config)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Every solve either converges to a finite shape with R orthonormal and |p'| = 1, or
    /// fails saying it did not converge; nothing panics.
    #[test]
    fn solves_are_finite_orthonormal_and_unit_speed((robot, config) in robot_and_config()) {
        let sol = match cannula::solve(&robot, &config, &opts()) {
            Ok(sol) => sol,
            Err(SolveError::NotConverged { residual, .. }) => {
                prop_assert!(!residual.is_nan());
                return Ok(());
            }
            Err(other) => return Err(TestCaseError::fail(format!("{other}"))),
        };
        let l = sol.length();
        prop_assert!(sol.position(0.0).norm() == 0.0);
        prop_assert!(sol.stats().residual <= opts().tolerance);
        for i in 0..=40 {
            let s = l * (i as f64 + 0.371) / 41.0;
            let r = sol.frame(s);
            let p = sol.position(s);
            prop_assert!(p.iter().all(|x| x.is_finite()), "p({s}) = {p:?}");
            // The integrator keeps positions within about 1e-12 m over 10 cm (docs/solver.md),
            // so a frame within about 1e-11 rad; these robots are up to 40 cm and 25 1/m.
            let ortho = (r * r.transpose() - Matrix3::identity()).abs().max();
            prop_assert!(ortho < 1e-10, "s = {s}: RRᵀ − I = {ortho:e}");
            prop_assert!((r.determinant() - 1.0).abs() < 1e-10, "s = {s}: det R − 1 = {:e}", r.determinant() - 1.0);
            let h = 1e-6 * l.max(1e-3);
            if s > h && s < l - h {
                let dp = (sol.position(s + h) - sol.position(s - h)) / (2.0 * h);
                prop_assert!((dp.norm() - 1.0).abs() < 1e-6, "s = {s}: |p'| = {}", dp.norm());
                let z: Vector3<f64> = r.column(2).into_owned();
                prop_assert!((dp - z).norm() < 1e-6, "s = {s}: p' = {dp:?}, R e3 = {z:?}");
            }
        }
    }

    /// A single circular tube out by L at base angle θ ends at
    /// ((1 − cos κL)/κ · sin θ, −(1 − cos κL)/κ · cos θ, sin(κL)/κ).
    #[test]
    fn single_tubes_match_the_closed_form(
        kappa in prop_oneof![Just(0.0), -40.0..40.0f64],
        length in 0.001..0.3f64,
        theta in -PI..PI,
        ei in 0.05..2.0f64,
        actuator in any::<bool>(),
    ) {
        let robot = Robot::new(vec![Tube::new(0.3, kappa, ei, ei / 1.3)]).unwrap();
        // A lone circular tube is not twisted: α = ψ(0) either way.
        let config = if actuator {
            Configuration::with_actuator_rotation(vec![length], vec![theta])
        } else {
            Configuration::with_base_rotation(vec![length], vec![theta])
        };
        let sol = cannula::solve(&robot, &config, &opts()).unwrap();
        let kl = kappa * length;
        let (bend, along) = if kappa == 0.0 {
            (0.0, length)
        } else {
            ((1.0 - kl.cos()) / kappa, kl.sin() / kappa)
        };
        let expected = Vector3::new(bend * theta.sin(), -bend * theta.cos(), along);
        let err = (sol.tip_position() - expected).norm();
        prop_assert!(err < 1e-11, "κ = {kappa}, L = {length}, θ = {theta}: error {err:e}");
    }
}

// ---------------------------------------------------------------------------------------
// Deployments: exact families of Sec. V.D–E, then perturbed and broken ones.

/// The kind of tube set of an exact family.
#[derive(Debug, Clone, Copy)]
enum Family {
    /// One precurved tube, the others straight.
    OneCurved,
    /// Circular tubes in one plane (two of them may be opposed).
    Coplanar,
    /// Helices of equal torsion in one plane.
    Helices,
}

/// A deployment of `robot` through waypoints `(t, extensions)` at fixed base angles `rot`.
fn deployment(points: &[(f64, Vec<f64>)], rot: &[f64], steps: usize) -> Deployment {
    Deployment {
        steps,
        samples: 40,
        waypoints: points
            .iter()
            .map(|(t, e)| Waypoint {
                t: *t,
                configuration: Configuration::with_base_rotation(e.clone(), rot.to_vec()),
            })
            .collect(),
    }
}

/// An exact case: robot, base angles, and the Sec. V.E sequence (all tubes together to the
/// outermost's final extension, then the others one after another), its stops at random
/// times (rarely on the step grid).
#[derive(Debug, Clone)]
struct Case {
    robot: Robot,
    rot: Vec<f64>,
    waypoints: Vec<(f64, Vec<f64>)>,
    steps: usize,
}

fn exact_case() -> impl Strategy<Value = Case> {
    (
        prop_oneof![
            Just(Family::OneCurved),
            Just(Family::Coplanar),
            Just(Family::Helices)
        ],
        1usize..=3,
        proptest::collection::vec((2.0..12.0f64, 0.3..1.5f64, any::<bool>()), 3),
        proptest::collection::vec(0.01..0.05f64, 3),
        proptest::collection::vec(0.05..0.95f64, 2),
        -PI..PI,
        3.0..12.0f64,
        8usize..24,
    )
        .prop_map(|(family, n, params, lengths, stops, base, tau, steps)| {
            let n = if matches!(family, Family::OneCurved) {
                n
            } else {
                n.max(2)
            };
            let curved_one = params[0].2 as usize % n;
            let mut tubes = Vec::new();
            let mut rot = Vec::new();
            for (i, &(kappa, ei, flip)) in params.iter().take(n).enumerate() {
                let (k, t, angle) = match family {
                    Family::OneCurved if i == curved_one => (kappa, 0.0, base),
                    Family::OneCurved => (0.0, 0.0, base + 1.3 * i as f64),
                    // Opposed only for two tubes (λ is then small: κ ≤ 12, L ≤ 15 cm).
                    Family::Coplanar => (kappa, 0.0, base + if flip && n == 2 { PI } else { 0.0 }),
                    Family::Helices => (kappa, tau, base + if flip && n == 2 { PI } else { 0.0 }),
                };
                tubes.push(Tube::new(0.3, k, ei, ei / 1.3).with_torsion(t));
                rot.push(angle);
            }
            // Final extensions, non-increasing outwards: tube i adds lengths[i].
            let mut ext = vec![0.0; n];
            for i in (0..n).rev() {
                ext[i] = lengths[i] + if i + 1 < n { ext[i + 1] } else { 0.0 };
            }
            let mut times: Vec<f64> = stops.iter().take(n - 1).copied().collect();
            times.sort_by(f64::total_cmp);
            times.dedup();
            let mut waypoints = vec![(0.0, vec![0.0; n])];
            // Stage j: tubes 0..=j advance to ext[j], the outer ones stay.
            for (j, &t) in (0..n).rev().zip(times.iter().chain([1.0].iter())) {
                let e: Vec<f64> = (0..n)
                    .map(|i| if i <= j { ext[j] } else { ext[i] })
                    .collect();
                waypoints.push((t, e));
            }
            // Stages whose stop times were deduplicated end at t = 1.
            waypoints.last_mut().unwrap().1 = ext.clone();
            waypoints.last_mut().unwrap().0 = 1.0;
            Case {
                robot: Robot::new(tubes).unwrap(),
                rot,
                waypoints,
                steps,
            }
        })
}

/// A way to break (or not) an exact case.
#[derive(Debug, Clone, Copy)]
enum Change {
    /// Keep it.
    None,
    /// Start one tube retracted (behind s = 0) and bring it out with the others' path.
    StartRetracted(usize, f64),
    /// Add a last leg on which one tube moves by `d` (in or out).
    MoveOne(usize, f64),
    /// Jitter every waypoint extension by up to `d`.
    Jitter(f64),
    /// Turn one tube's base angle by `d` on the last waypoint.
    Turn(usize, f64),
    /// Hold one tube retracted (at −1 cm) until the last waypoint, where it is out by `d`:
    /// it comes out behind the tip, possibly within the last step only.
    EmergeLate(usize, f64),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        Just(Change::None),
        (0usize..3, 0.001..0.02f64).prop_map(|(i, d)| Change::StartRetracted(i, d)),
        (0usize..3, -0.01..0.02f64).prop_map(|(i, d)| Change::MoveOne(i, d)),
        (0.0001..0.005f64).prop_map(Change::Jitter),
        (0usize..3, -0.5..0.5f64).prop_map(|(i, d)| Change::Turn(i, d)),
        (0usize..3, 0.0001..0.01f64).prop_map(|(i, d)| Change::EmergeLate(i, d)),
    ]
}

/// Applies `change` to the case's waypoints; returns the deployment (valid by construction).
fn changed(case: &Case, change: Change, seed: u64) -> Deployment {
    let n = case.robot.len();
    let mut points = case.waypoints.clone();
    let mut rot_last = case.rot.clone();
    match change {
        Change::None => {}
        Change::StartRetracted(i, d) => points[0].1[i % n] = -d,
        Change::MoveOne(i, d) => {
            let mut e = points.last().unwrap().1.clone();
            e[i % n] = (e[i % n] + d).min(0.3);
            for p in points.iter_mut() {
                p.0 *= 0.8;
            }
            points.push((1.0, e));
        }
        Change::Jitter(d) => {
            let mut x = seed | 1;
            for p in points.iter_mut().skip(1) {
                for e in p.1.iter_mut() {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                    *e = (*e + d * (2.0 * u - 1.0)).min(0.3);
                }
            }
        }
        Change::Turn(i, d) => rot_last[i % n] += d,
        Change::EmergeLate(i, d) => {
            let last = points.len() - 1;
            for (k, p) in points.iter_mut().enumerate() {
                p.1[i % n] = if k == last { d } else { -0.01 };
            }
        }
    }
    let mut d = deployment(&points, &case.rot, case.steps);
    if let Some(last) = d.waypoints.last_mut() {
        last.configuration =
            Configuration::with_base_rotation(last.configuration.extension.clone(), rot_last);
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// The exact families are judged exact, wherever their stops fall between steps, and
    /// follow the leader: E ≤ 1e-9 m.
    #[test]
    fn exact_families_are_exact(case in exact_case()) {
        let d = changed(&case, Change::None, 0);
        let r = analyze(&case.robot, &d, &cannula::Model::Torsion, &opts()).unwrap();
        prop_assert!(r.error.value <= 1e-9, "E = {:e}: {:?}", r.error.value, case);
        prop_assert!(r.exact.possible, "{}: {:?}", r.exact.reason, case);
        prop_assert!(r.exact.violations.is_empty());
    }

    /// Whatever the deployment, `possible = true` implies E ≤ 1e-9 m, and a verdict of "no"
    /// lists at least one violation whose sentence is the reason.
    #[test]
    fn possible_implies_no_error(case in exact_case(), change in change(), seed in any::<u64>()) {
        let d = changed(&case, change, seed);
        let r = match analyze(&case.robot, &d, &cannula::Model::Torsion, &opts()) {
            Ok(r) => r,
            Err(cannula::ftl::DeploymentError::Step { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        prop_assert!(r.error.value.is_finite());
        if r.exact.possible {
            prop_assert!(
                r.error.value <= 1e-9,
                "possible but E = {:e} ({change:?}): {} {:?}",
                r.error.value,
                r.exact.reason,
                d.waypoints
            );
        } else {
            prop_assert!(!r.exact.violations.is_empty());
            prop_assert_eq!(r.exact.reason.clone(), r.exact.violations[0].to_string());
        }
    }
}

// ---------------------------------------------------------------------------------------
// Deployments of random robots through random waypoints.

/// One tube's joint values at a waypoint: held from the previous waypoint (`None`), or an
/// extension from −1 cm to the tube's length (as a fraction) and a base angle.
fn joint() -> impl Strategy<Value = Option<(f64, f64)>> {
    prop_oneof![
        1 => Just(None),
        2 => (-0.05..=1.0f64, -PI..PI).prop_map(Some),
    ]
}

/// A random robot of 1–3 tubes and a random deployment of it: 2–4 waypoints at random
/// times, each tube either held from the waypoint before or moved anywhere (in, out,
/// behind the tip, turned), 3–14 steps.
fn random_deployment() -> impl Strategy<Value = (Robot, Deployment)> {
    (
        proptest::collection::vec(tube(), 1..=3),
        proptest::collection::vec(proptest::collection::vec(joint(), 3), 2..=4),
        proptest::collection::vec(0.02..0.98f64, 2),
        3usize..15,
    )
        .prop_map(|(tubes, joints, inner_times, steps)| {
            let n = tubes.len();
            let mut times: Vec<f64> = inner_times.into_iter().take(joints.len() - 2).collect();
            times.sort_by(f64::total_cmp);
            times.dedup();
            times.insert(0, 0.0);
            times.push(1.0);
            let mut ext = vec![0.0; n];
            let mut rot = vec![0.0; n];
            let mut waypoints = Vec::new();
            for (k, &t) in times.iter().enumerate() {
                for (i, tube) in tubes.iter().enumerate() {
                    if let Some((frac, angle)) = joints[k.min(joints.len() - 1)][i] {
                        ext[i] = if frac < 0.0 {
                            0.2 * frac
                        } else {
                            frac * tube.length
                        };
                        rot[i] = angle;
                    }
                }
                waypoints.push(Waypoint {
                    t,
                    configuration: Configuration::with_base_rotation(ext.clone(), rot.clone()),
                });
            }
            let robot = Robot::new(tubes).unwrap();
            (
                robot,
                Deployment {
                    steps,
                    samples: 30,
                    waypoints,
                },
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On any deployment of any robot, `possible = true` implies E ≤ 1e-9 m; E is finite;
    /// and a "no" names at least one violation whose sentence is the reason.
    #[test]
    fn possible_implies_no_error_on_random_deployments((robot, d) in random_deployment()) {
        let r = match analyze(&robot, &d, &cannula::Model::Torsion, &opts()) {
            Ok(r) => r,
            Err(cannula::ftl::DeploymentError::Step { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        prop_assert!(r.error.value.is_finite());
        if r.exact.possible {
            prop_assert!(
                r.error.value <= 1e-9,
                "possible but E = {:e}: {} {:?}",
                r.error.value,
                r.exact.reason,
                d.waypoints
            );
        } else {
            prop_assert!(!r.exact.violations.is_empty());
            prop_assert_eq!(r.exact.reason.clone(), r.exact.violations[0].to_string());
        }
    }
}
