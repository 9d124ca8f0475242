//! The solver against closed-form shapes (circular arcs, helices, coplanar tube pairs).

use cannula::test_problems::{single_arc_tip, Chain, Piece};
use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn solve(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

/// Largest position and frame deviation from the chain over 401 points.
fn compare(sol: &Solution, chain: &Chain) -> (f64, f64) {
    assert!((sol.length() - chain.length()).abs() < 1e-15);
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for i in 0..=400 {
        let s = sol.length() * i as f64 / 400.0;
        let (p, r) = chain.pose(s);
        dp = dp.max((sol.position(s) - p).norm());
        dr = dr.max((sol.frame(s) - r).abs().max());
    }
    (dp, dr)
}

const POS_TOL: f64 = 1e-11;
const ROT_TOL: f64 = 1e-10;

#[test]
fn one_circular_tube_matches_the_sign_check() {
    let (kappa, length) = (12.0, 0.1);
    let robot = Robot::new(vec![Tube::new(0.3, kappa, 1.0, 0.77)]).unwrap();
    for theta in [0.0, 0.7, PI / 2.0, -2.5, PI, 7.0] {
        let sol = solve(
            &robot,
            &Configuration::with_base_rotation(vec![length], vec![theta]),
        );
        let err = (sol.tip_position() - single_arc_tip(kappa, theta, length)).norm();
        assert!(err < 1e-13, "θ = {theta}: tip off by {err:e}");
        let chain = Chain {
            rotation: theta,
            pieces: vec![Piece {
                length,
                u: Vector3::new(kappa, 0.0, 0.0),
                turn: 0.0,
            }],
        };
        let (dp, dr) = compare(&sol, &chain);
        assert!(dp < POS_TOL && dr < ROT_TOL, "θ = {theta}: {dp:e} {dr:e}");
        assert_eq!(sol.stats().iterations, 0);
    }
}

#[test]
fn one_helix() {
    for (kappa, tau, theta) in [(10.0, 5.0, 0.3), (25.0, -12.0, -1.0), (4.0, 30.0, 2.0)] {
        let robot = Robot::new(vec![Tube::new(0.4, kappa, 1.0, 0.77).with_torsion(tau)]).unwrap();
        let sol = solve(
            &robot,
            &Configuration::with_base_rotation(vec![0.15], vec![theta]),
        );
        let chain = Chain {
            rotation: theta,
            pieces: vec![Piece {
                length: 0.15,
                u: Vector3::new(kappa, 0.0, tau),
                turn: 0.0,
            }],
        };
        let (dp, dr) = compare(&sol, &chain);
        assert!(
            dp < POS_TOL && dr < ROT_TOL,
            "κ {kappa} τ {tau}: {dp:e} {dr:e}"
        );
        assert!((sol.twist(0, 0.0).unwrap() - tau).abs() < 1e-12);
    }
}

#[test]
fn straight_then_curved_tube() {
    let robot = Robot::new(vec![
        Tube::new(0.3, 15.0, 1.0, 0.77).with_curved_length(0.05)
    ])
    .unwrap();
    let sol = solve(
        &robot,
        &Configuration::with_base_rotation(vec![0.12], vec![0.4]),
    );
    let chain = Chain {
        rotation: 0.4,
        pieces: vec![
            Piece {
                length: 0.07,
                u: Vector3::zeros(),
                turn: 0.0,
            },
            Piece {
                length: 0.05,
                u: Vector3::new(15.0, 0.0, 0.0),
                turn: 0.0,
            },
        ],
    };
    let (dp, dr) = compare(&sol, &chain);
    assert!(dp < POS_TOL && dr < ROT_TOL, "{dp:e} {dr:e}");
}

/// Two tubes whose curvatures lie in one plane (Δ = 0 or π) and have equal torsion `tau`:
/// nothing twists, and the shape is two pieces of constant curvature.
fn coplanar_pair(delta: f64, tau: f64, e1: f64, e2: f64) {
    let (k1, k2, ei1, ei2) = (12.0, 8.0, 1.0, 2.0);
    let t1 = Tube::new(0.3, k1, ei1, 0.7).with_torsion(tau);
    let t2 = Tube::new(0.3, k2, ei2, 1.9).with_torsion(tau);
    let robot = Robot::new(vec![t1, t2]).unwrap();
    let theta = 0.3;
    let sol = solve(
        &robot,
        &Configuration::with_base_rotation(vec![e1, e2], vec![theta, theta + delta]),
    );
    let ei = ei1 + ei2;
    let overlap = e1.min(e2);
    let both = Vector3::new(
        (ei1 * k1 + ei2 * k2 * delta.cos()) / ei,
        ei2 * k2 * delta.sin() / ei,
        tau,
    );
    let mut pieces = vec![Piece {
        length: overlap,
        u: both,
        turn: 0.0,
    }];
    if e1 > e2 {
        pieces.push(Piece {
            length: e1 - e2,
            u: Vector3::new(k1, 0.0, tau),
            turn: 0.0,
        });
    } else if e2 > e1 {
        pieces.push(Piece {
            length: e2 - e1,
            u: Vector3::new(k2, 0.0, tau),
            turn: delta,
        });
    }
    let chain = Chain {
        rotation: theta,
        pieces,
    };
    let (dp, dr) = compare(&sol, &chain);
    assert!(
        dp < POS_TOL && dr < ROT_TOL,
        "Δ {delta} τ {tau} e {e1},{e2}: {dp:e} {dr:e}"
    );
    for s in [0.0, overlap / 2.0, overlap] {
        let d = sol.psi(1, s).unwrap() - sol.psi(0, s).unwrap();
        assert!((d - delta).abs() < 1e-10, "ψ₂ − ψ₁ = {d} at s = {s}");
    }
}

#[test]
fn coplanar_circular_pairs() {
    for delta in [0.0, PI] {
        coplanar_pair(delta, 0.0, 0.1, 0.1);
        coplanar_pair(delta, 0.0, 0.12, 0.06);
        coplanar_pair(delta, 0.0, 0.05, 0.1);
    }
}

#[test]
fn helices_of_equal_torsion() {
    for delta in [0.0, PI] {
        coplanar_pair(delta, 5.0, 0.12, 0.06);
        coplanar_pair(delta, -7.0, 0.1, 0.1);
        coplanar_pair(delta, 5.0, 0.04, 0.09);
    }
}

#[test]
fn a_tube_retracted_behind_the_base_changes_nothing() {
    let t1 = Tube::new(0.3, 12.0, 1.0, 0.77);
    let t2 = Tube::new(0.25, 8.0, 1.5, 1.1).with_torsion(3.0);
    let t3 = Tube::new(0.2, 5.0, 3.0, 2.2);
    let two = Robot::new(vec![t1.clone(), t2.clone()]).unwrap();
    let three = Robot::new(vec![t1.clone(), t2.clone(), t3.clone()]).unwrap();
    let a = solve(
        &two,
        &Configuration::with_base_rotation(vec![0.1, 0.07], vec![0.0, 2.0]),
    );
    for e3 in [0.0, -0.05] {
        let b = solve(
            &three,
            &Configuration::with_base_rotation(vec![0.1, 0.07, e3], vec![0.0, 2.0, 1.0]),
        );
        for i in 0..=100 {
            let s = 0.1 * i as f64 / 100.0;
            assert!((a.position(s) - b.position(s)).norm() < 1e-15);
        }
        assert_eq!(b.base_twist()[2], None);
    }
    // The innermost tube retracted: the shape is that of the outer two alone.
    let outer = Robot::new(vec![t2.clone(), t3.clone()]).unwrap();
    let c = solve(
        &outer,
        &Configuration::with_base_rotation(vec![0.07, 0.05], vec![2.0, 1.0]),
    );
    let d = solve(
        &three,
        &Configuration::with_base_rotation(vec![-0.02, 0.07, 0.05], vec![0.0, 2.0, 1.0]),
    );
    for i in 0..=100 {
        let s = 0.07 * i as f64 / 100.0;
        assert!((c.position(s) - d.position(s)).norm() < 1e-15);
        assert!((c.frame(s) - d.frame(s)).abs().max() < 1e-15);
    }
}

#[test]
fn actuator_rotation_of_a_helix_through_a_straight_transmission() {
    // One tube: nothing loads it in torsion, so ψ(0) = α + τ·(curved length behind s = 0).
    let (kappa, tau, alpha) = (10.0, 6.0, 0.5);
    let tube = Tube::new(0.4, kappa, 1.0, 0.77)
        .with_torsion(tau)
        .with_curved_length(0.2);
    let robot = Robot::new(vec![tube]).unwrap();
    let sol = solve(
        &robot,
        &Configuration::with_actuator_rotation(vec![0.15], vec![alpha]),
    );
    let psi0 = alpha + tau * 0.05;
    assert!((sol.psi(0, 0.0).unwrap() - psi0).abs() < 1e-13);
    let chain = Chain {
        rotation: psi0,
        pieces: vec![Piece {
            length: 0.15,
            u: Vector3::new(kappa, 0.0, tau),
            turn: 0.0,
        }],
    };
    let (dp, dr) = compare(&sol, &chain);
    assert!(dp < POS_TOL && dr < ROT_TOL, "{dp:e} {dr:e}");
}
