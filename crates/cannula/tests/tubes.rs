//! Tubes as they are made (docs/tubes.md): precurvature segments, sampled profiles and keyed
//! tubes, checked against closed forms and against equivalent robots of the constant form
//! that the classic equations solve.

use std::f64::consts::PI;

use cannula::model::{Precurvature, Profile, Segment};
use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::{Matrix3, Rotation3, Vector3};

fn solve(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

fn seg(length: f64, u: [f64; 3]) -> Segment {
    Segment {
        length,
        precurvature: Vector3::from(u),
    }
}

fn segmented(length: f64, segments: Vec<Segment>, ei: f64, gj: f64) -> Tube {
    Tube::new(length, 0.0, ei, gj).with_precurvature(Precurvature::Segments(segments))
}

fn skew(u: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0)
}

/// The pose after a length `h` of constant body-frame curvature `u` from (p, R), in closed
/// form (Rodrigues): R exp(h[u]×) and p + R ∫₀ʰ exp(t[u]×) e₃ dt.
fn arc(p: Vector3<f64>, r: Matrix3<f64>, u: Vector3<f64>, h: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let k = u.norm();
    let w = skew(&u);
    if k == 0.0 {
        return (p + r * Vector3::z() * h, r);
    }
    let th = k * h;
    let exp = Matrix3::identity() + w * (th.sin() / k) + w * w * ((1.0 - th.cos()) / (k * k));
    let int = Matrix3::identity() * h
        + w * ((1.0 - th.cos()) / (k * k))
        + w * w * ((h - th.sin() / k) / (k * k));
    (p + r * int * Vector3::z(), r * exp)
}

/// A free tube's shape: its pieces from s = 0 (the part behind s = 0 held straight), each of
/// constant u*; returns the tip pose.
fn chain(pieces: &[(f64, [f64; 3])], psi0: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let mut p = Vector3::zeros();
    let mut r = Rotation3::from_axis_angle(&Vector3::z_axis(), psi0).into_inner();
    for &(h, u) in pieces {
        (p, r) = arc(p, r, Vector3::from(u), h);
    }
    (p, r)
}

#[test]
fn one_segmented_tube_is_a_chain_of_helices() {
    // CONVENTIONS' example tube, fully extended and 6 cm retracted, at two base angles.
    let tube = segmented(
        0.30,
        vec![
            seg(0.20, [0.0, 0.0, 0.0]),
            seg(0.06, [10.0, 0.0, 0.0]),
            seg(0.04, [3.0, -8.0, 20.0]),
        ],
        1.0,
        0.77,
    );
    let robot = Robot::new(vec![tube]).unwrap();
    for (e, psi0) in [(0.30, 0.0), (0.30, 1.1), (0.24, -0.4), (0.05, 0.3)] {
        let sol = solve(
            &robot,
            &Configuration::with_base_rotation(vec![e], vec![psi0]),
        );
        // On the backbone, σ = s + (length − e): the exposed pieces from s = 0.
        let hidden = 0.30 - e;
        let mut pieces = Vec::new();
        let mut start = 0.0;
        for (len, u) in [
            (0.20, [0.0, 0.0, 0.0]),
            (0.06, [10.0, 0.0, 0.0]),
            (0.04, [3.0, -8.0, 20.0]),
        ] {
            let (a, b) = (start, start + len);
            start = b;
            let visible = (b - hidden.max(a)).max(0.0);
            if visible > 0.0 {
                pieces.push((visible, u));
            }
        }
        let (p, r) = chain(&pieces, psi0);
        let dp = (sol.tip_position() - p).norm();
        let dr = (sol.tip_rotation() - r).norm();
        assert!(
            dp < 1e-12,
            "e = {e}: tip {:?} vs {p:?} ({dp:e})",
            sol.tip_position()
        );
        assert!(dr < 1e-11, "e = {e}: frame differs by {dr:e}");
        // u_z = u*_z: the free tube does not twist.
        assert!((sol.twist(0, e * 0.999).unwrap() - 20.0).abs() < 1e-9);
    }
}

/// A tube precurved with u* = κ(cos φ, sin φ, 0) at material angle ψ is a circular tube at
/// ψ + φ: the general equations against the classic ones, with a second tube coupled to it.
#[test]
fn a_turned_precurvature_is_a_turned_circular_tube() {
    let (k1, k2, phi): (f64, f64, f64) = (9.0, 6.0, 0.7);
    let general =
        Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Segments(vec![seg(
            0.3,
            [k1 * phi.cos(), k1 * phi.sin(), 0.0],
        )]));
    let circular = Tube::new(0.3, k1, 1.0, 0.8);
    let outer = Tube::new(0.3, k2, 1.4, 1.1);
    let ext = vec![0.12, 0.08];
    for rot in [[0.0, 1.0], [0.3, 2.9], [-1.0, 0.2]] {
        let a = solve(
            &Robot::new(vec![general.clone(), outer.clone()]).unwrap(),
            &Configuration::with_base_rotation(ext.clone(), vec![rot[0], rot[1]]),
        );
        let b = solve(
            &Robot::new(vec![circular.clone(), outer.clone()]).unwrap(),
            &Configuration::with_base_rotation(ext.clone(), vec![rot[0] + phi, rot[1]]),
        );
        for m in 0..=20 {
            let s = 0.12 * m as f64 / 20.0;
            let d = (a.position(s) - b.position(s)).norm();
            assert!(d < 1e-12, "rot {rot:?}, s = {s}: {d:e}");
        }
        // The material frame of the general tube is the circular one's turned back by φ.
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), -phi).into_inner();
        let dr = (a.tip_rotation() - b.tip_rotation() * rz).norm();
        assert!(dr < 1e-11, "frames differ by {dr:e}");
        let ta = a.base_twist();
        let tb = b.base_twist();
        assert!((ta[1].unwrap() - tb[1].unwrap()).abs() < 1e-9);
    }
}

/// Segments equal to the constant form give the constant form's shape, and a profile of
/// constant samples the segments'.
#[test]
fn the_three_forms_agree_where_they_describe_one_tube() {
    let constant = Tube::new(0.3, 11.0, 1.0, 0.8)
        .with_curved_length(0.1)
        .with_torsion(5.0);
    let segments = Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Segments(vec![
        seg(0.2, [0.0; 3]),
        seg(0.1, [11.0, 0.0, 5.0]),
    ]));
    let outer = Tube::new(0.25, 7.0, 1.5, 1.2);
    let config = Configuration::with_base_rotation(vec![0.15, 0.09], vec![0.2, 2.0]);
    let a = solve(&Robot::new(vec![constant, outer.clone()]).unwrap(), &config);
    let b = solve(&Robot::new(vec![segments, outer.clone()]).unwrap(), &config);
    for m in 0..=30 {
        let s = 0.15 * m as f64 / 30.0;
        assert!((a.position(s) - b.position(s)).norm() < 1e-13);
    }
    // A profile: constant between its samples where the segments are constant.
    let rows = [[0.0; 3], [0.0; 3], [9.0, 2.0, 3.0], [9.0, 2.0, 3.0]];
    let profile = Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Profile(Profile {
        arc_length: vec![0.0, 0.2, 0.2 + 1e-9, 0.3],
        precurvature: rows.iter().map(|&r| Vector3::from(r)).collect(),
    }));
    let segs = Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Segments(vec![
        seg(0.2, [0.0; 3]),
        seg(1e-9, [4.5, 1.0, 1.5]),
        seg(0.1 - 1e-9, [9.0, 2.0, 3.0]),
    ]));
    let p = solve(&Robot::new(vec![profile, outer.clone()]).unwrap(), &config);
    let q = solve(&Robot::new(vec![segs, outer]).unwrap(), &config);
    let d = (p.tip_position() - q.tip_position()).norm();
    assert!(d < 1e-12, "profile and segments differ by {d:e}");
}

/// A linear profile converges to the tube it samples: the same helix-free ramp given by
/// finer and finer segments (their midpoint values) approaches the profile's shape as h².
#[test]
fn a_profile_is_the_limit_of_fine_segments() {
    let ramp = |sigma: f64| Vector3::new(20.0 * sigma, 6.0 - 10.0 * sigma, 4.0);
    let profile = Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Profile(Profile {
        arc_length: vec![0.0, 0.3],
        precurvature: vec![ramp(0.0), ramp(0.3)],
    }));
    let outer = Tube::new(0.3, 5.0, 1.3, 1.0);
    let config = Configuration::with_base_rotation(vec![0.3, 0.2], vec![0.0, 1.5]);
    let exact = solve(&Robot::new(vec![profile, outer.clone()]).unwrap(), &config).tip_position();
    let mut errors = Vec::new();
    for m in [8usize, 16, 32] {
        let h = 0.3 / m as f64;
        let segments = (0..m)
            .map(|i| Segment {
                length: h,
                precurvature: ramp((i as f64 + 0.5) * h),
            })
            .collect();
        let t = Tube::new(0.3, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Segments(segments));
        let tip = solve(&Robot::new(vec![t, outer.clone()]).unwrap(), &config).tip_position();
        errors.push((tip - exact).norm());
    }
    // Midpoint segments approximate the linear profile to second order.
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.5..4.5).contains(&ratio), "errors {errors:?}");
    }
}

/// Keyed circular tubes with no twist make the composite arc: over the overlap the curvature
/// |E₁I₁κ₁e^{iθ} + E₂I₂κ₂| / (E₁I₁ + E₂I₂) in the direction of that sum, beyond it the inner
/// tube's own.
#[test]
fn keyed_circular_tubes_make_the_composite_arc() {
    let (k1, k2, ei1, ei2, theta): (f64, f64, f64, f64, f64) = (14.0, 6.0, 0.6, 1.4, 0.9);
    let inner = Tube::new(0.3, k1, ei1, 0.5).with_key(theta);
    let outer = Tube::new(0.3, k2, ei2, 1.1);
    let robot = Robot::new(vec![inner, outer]).unwrap();
    let psi = 0.4;
    let config = Configuration::with_base_rotation(vec![0.11, 0.07], vec![psi + theta, psi]);
    let sol = solve(&robot, &config);
    // The overlap: the sum turned into the outer (root) tube's frame, then the backbone frame is
    // the inner tube's, at ψ + θ.
    let kx = ei1 * k1 * theta.cos() + ei2 * k2;
    let ky = ei1 * k1 * theta.sin();
    let ei = ei1 + ei2;
    // In the inner tube's material frame the sum is turned back by θ.
    let (c, s) = (theta.cos(), theta.sin());
    let u_overlap = [(c * kx + s * ky) / ei, (-s * kx + c * ky) / ei, 0.0];
    let (p, r) = chain(&[(0.07, u_overlap), (0.04, [k1, 0.0, 0.0])], psi + theta);
    let dp = (sol.tip_position() - p).norm();
    assert!(dp < 1e-12, "tip {:?} vs {p:?}: {dp:e}", sol.tip_position());
    assert!((sol.tip_rotation() - r).norm() < 1e-11);
    // No twist: u_z = 0 along both tubes, and the key holds.
    for m in 0..=10 {
        let s = 0.07 * m as f64 / 10.0;
        let (a, b) = (sol.psi(0, s).unwrap(), sol.psi(1, s).unwrap());
        assert!(
            (a - b - theta).abs() < 1e-12,
            "ψ₁ − ψ₂ = {} at s = {s}",
            a - b
        );
        assert!(sol.twist(0, s).unwrap().abs() < 1e-9);
    }
}

/// A keyed chain with a third, unkeyed tube equals the robot where the chain is one tube of
/// the summed stiffness and precurvature moment (the chain's members end together).
#[test]
fn a_keyed_chain_turns_as_one_tube() {
    let (k1, k2, ei1, ei2, gj1, gj2, theta): (f64, f64, f64, f64, f64, f64, f64) =
        (12.0, 8.0, 0.7, 1.2, 0.5, 0.9, 2.0);
    let chain = Robot::new(vec![
        Tube::new(0.3, k1, ei1, gj1).with_key(theta),
        Tube::new(0.3, k2, ei2, gj2),
        Tube::new(0.3, 6.0, 2.0, 1.6),
    ])
    .unwrap();
    // The root's frame: K = E₂I₂κ₂ + E₁I₁κ₁e^{iθ}; one tube with E I = E₁I₁ + E₂I₂, G J summed.
    let kx = ei2 * k2 + ei1 * k1 * theta.cos();
    let ky = ei1 * k1 * theta.sin();
    let ei = ei1 + ei2;
    let one =
        Tube::new(0.3, 0.0, ei, gj1 + gj2).with_precurvature(Precurvature::Segments(vec![seg(
            0.3,
            [kx / ei, ky / ei, 0.0],
        )]));
    let single = Robot::new(vec![one, Tube::new(0.3, 6.0, 2.0, 1.6)]).unwrap();
    for rot in [0.0, 1.3, PI - 0.1] {
        let a = solve(
            &chain,
            &Configuration::with_base_rotation(vec![0.1, 0.1, 0.06], vec![theta, 0.0, rot]),
        );
        let b = solve(
            &single,
            &Configuration::with_base_rotation(vec![0.1, 0.06], vec![0.0, rot]),
        );
        for m in 0..=20 {
            let s = 0.1 * m as f64 / 20.0;
            let d = (a.position(s) - b.position(s)).norm();
            assert!(d < 1e-12, "rot {rot}, s = {s}: {d:e}");
        }
        let (ta, tb) = (a.base_twist(), b.base_twist());
        assert!((ta[0].unwrap() - tb[0].unwrap()).abs() < 1e-9);
        assert_eq!(ta[0], ta[1], "the chain twists as one");
        assert!((ta[2].unwrap() - tb[1].unwrap()).abs() < 1e-9);
        // The Jacobi test takes the chain as one unknown: the same verdict.
        assert_eq!(a.stability().stable, b.stability().stable);
        assert!((a.stability().measure - b.stability().measure).abs() < 1e-8);
    }
}

#[test]
fn rotations_must_agree_with_keys() {
    let robot = Robot::new(vec![
        Tube::new(0.3, 10.0, 1.0, 0.8).with_key(0.5),
        Tube::new(0.3, 5.0, 1.0, 0.8),
    ])
    .unwrap();
    let bad = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 0.0]);
    let e = cannula::solve(&robot, &bad, &SolverOptions::default()).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("rotation") && m.contains("tubes[1]") && m.contains("tubes[2]"),
        "{m}"
    );
    let actuator = Configuration::with_actuator_rotation(vec![0.1, 0.1], vec![0.5, 0.0]);
    let m = cannula::solve(&robot, &actuator, &SolverOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("actuator_rotation") && m.contains("keyed"),
        "{m}"
    );
    // The outermost tube cannot be keyed.
    let e = Robot::new(vec![Tube::new(0.3, 1.0, 1.0, 1.0).with_key(0.0)]).unwrap_err();
    assert!(e.to_string().contains("tubes[1].keyed"), "{e}");
}
