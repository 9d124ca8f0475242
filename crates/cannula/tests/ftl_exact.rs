//! Follow-the-leader analysis: exact cases, broken sequences and approximate FTL (Sec. V–VII).

use cannula::ftl::{analyze, ExactCase, FtlReport};
use cannula::study::{plan, Strategy};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use cannula::{Deployment, Waypoint};
use std::f64::consts::PI;

const STEPS: usize = 40;
const SAMPLES: usize = 200;

fn opts() -> SolverOptions {
    SolverOptions::default()
}

fn pair(k1: f64, k2: f64, tau: f64) -> Robot {
    Robot::new(vec![
        Tube::new(0.3, k1, 1.0, 1.0 / 1.3).with_torsion(tau),
        Tube::new(0.3, k2, 1.0, 1.0 / 1.3).with_torsion(tau),
    ])
    .unwrap()
}

/// A deployment through the given (t, extensions, rotations) waypoints.
fn deployment(points: &[(f64, [f64; 2], [f64; 2])], actuator: bool) -> Deployment {
    Deployment {
        steps: STEPS,
        samples: SAMPLES,
        waypoints: points
            .iter()
            .map(|(t, e, r)| Waypoint {
                t: *t,
                configuration: if actuator {
                    Configuration::with_actuator_rotation(e.to_vec(), r.to_vec())
                } else {
                    Configuration::with_base_rotation(e.to_vec(), r.to_vec())
                },
            })
            .collect(),
    }
}

fn analyse(robot: &Robot, d: &Deployment) -> FtlReport {
    analyze(robot, d, &cannula::Model::Torsion, &opts()).unwrap()
}

/// Fig. 3's sequence: 6 cm overlapped, then the inner tube alone to 12 cm.
fn fig3_sequence(delta: f64) -> Deployment {
    deployment(
        &[
            (0.0, [0.0, 0.0], [0.0, delta]),
            (0.5, [0.06, 0.06], [0.0, delta]),
            (1.0, [0.12, 0.06], [0.0, delta]),
        ],
        false,
    )
}

#[test]
fn coplanar_circular_tubes_follow_the_leader_at_0_and_180_degrees() {
    let robot = pair(12.0, 8.0, 0.0);
    for delta in [0.0, PI] {
        let r = analyse(&robot, &fig3_sequence(delta));
        assert!(
            r.error.value <= 1e-9,
            "Δ = {delta}: E = {:e}",
            r.error.value
        );
        assert!(r.exact.possible, "{}", r.exact.reason);
        assert_eq!(
            r.exact.case,
            Some(ExactCase::CoplanarCircular {
                opposed: delta != 0.0
            })
        );
        assert!(r.exact.eq10_residual < 1e-9, "{}", r.exact.eq10_residual);
        assert!(
            r.run.snaps.is_empty(),
            "{:?} {:?}",
            r.run.snaps,
            r.run
                .solutions
                .iter()
                .map(|s| s.stats().jacobian_determinant)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn helices_of_equal_torsion_follow_the_leader() {
    let robot = pair(12.0, 8.0, 5.0);
    for delta in [0.0, PI] {
        let r = analyse(&robot, &fig3_sequence(delta));
        assert!(
            r.error.value <= 1e-9,
            "Δ = {delta}: E = {:e}",
            r.error.value
        );
        assert!(r.exact.possible, "{}", r.exact.reason);
        assert_eq!(
            r.exact.case,
            Some(ExactCase::EqualTorsionHelices {
                opposed: delta != 0.0
            })
        );
    }
}

#[test]
fn one_straight_tube_follows_the_leader() {
    // The outer tube is straight; the inner one circular, at any angle.
    let robot = Robot::new(vec![
        Tube::new(0.3, 12.0, 1.0, 0.77),
        Tube::new(0.3, 0.0, 2.0, 1.5),
    ])
    .unwrap();
    let r = analyse(&robot, &fig3_sequence(1.0));
    assert!(r.error.value <= 1e-9, "E = {:e}", r.error.value);
    assert!(r.exact.possible, "{}", r.exact.reason);
    assert_eq!(r.exact.case, Some(ExactCase::OneCurved));
}

#[test]
fn a_stopped_tube_that_moves_again_breaks_it() {
    let robot = pair(12.0, 8.0, 0.0);
    let d = deployment(
        &[
            (0.0, [0.0, 0.0], [0.0, PI]),
            (0.4, [0.06, 0.06], [0.0, PI]),
            (0.7, [0.10, 0.06], [0.0, PI]),
            (1.0, [0.10, 0.09], [0.0, PI]),
        ],
        false,
    );
    let r = analyse(&robot, &d);
    assert!(!r.exact.possible);
    assert!(
        r.exact.reason.contains("tube 2 moves"),
        "{}",
        r.exact.reason
    );
    assert!(r.error.value > 1e-3, "E = {:e}", r.error.value);
}

#[test]
fn a_straight_then_curved_tube_whose_transition_enters_breaks_it() {
    let robot = Robot::new(vec![
        Tube::new(0.3, 12.0, 1.0, 0.77).with_curved_length(0.05),
        Tube::new(0.3, 8.0, 1.0, 0.77),
    ])
    .unwrap();
    let d = deployment(
        &[
            (0.0, [0.0, 0.0], [0.0, 0.0]),
            (0.5, [0.04, 0.04], [0.0, 0.0]),
            (1.0, [0.10, 0.04], [0.0, 0.0]),
        ],
        false,
    );
    let r = analyse(&robot, &d);
    assert!(!r.exact.possible);
    assert!(
        r.exact.reason.contains("precurved part inside"),
        "{}",
        r.exact.reason
    );
    assert!(r.error.value > 1e-3, "E = {:e}", r.error.value);
}

#[test]
fn a_helix_advanced_with_its_actuator_held_still_breaks_it() {
    // Actuator input: the helical inner tube's actuator must turn by τ per metre while it
    // advances; holding it still turns ψ(0) and the shape.
    let robot = pair(12.0, 8.0, 5.0);
    let held = deployment(
        &[
            (0.0, [0.0, 0.0], [0.0, 0.0]),
            (0.5, [0.06, 0.06], [0.0, 0.0]),
            (1.0, [0.12, 0.06], [0.0, 0.0]),
        ],
        true,
    );
    let r = analyse(&robot, &held);
    assert!(!r.exact.possible);
    assert!(
        r.exact.reason.contains("angle at s = 0 changes"),
        "{}",
        r.exact.reason
    );
    assert!(r.error.value > 1e-3, "E = {:e}", r.error.value);
    // The plan adds the actuator turn and follows the leader exactly. At the target the two
    // curvatures must lie in one plane: ψ_i(0) = α_i + τ·(curved length behind s = 0), so
    // α₁ − α₂ = τ·(e₁ − e₂) = 0.3.
    let target = Configuration::with_actuator_rotation(vec![0.12, 0.06], vec![0.3, 0.0]);
    let p = plan(
        &robot,
        &target,
        STEPS,
        SAMPLES,
        &cannula::Model::Torsion,
        &opts(),
    )
    .unwrap();
    assert_eq!(p.strategy, Strategy::Sequential);
    assert!(p.report.exact.possible, "{}", p.report.exact.reason);
    assert!(
        p.report.error.value <= 1e-9,
        "E = {:e}",
        p.report.error.value
    );
    // Its final configuration is the target.
    let last = &p.deployment.waypoints.last().unwrap().configuration;
    assert_eq!(last, &target);
}

/// E of both tubes inserted together to `length` at fixed angles (Sec. VII).
fn together(kappa: f64, angle_deg: f64, length: f64) -> FtlReport {
    let robot = pair(kappa, kappa, 0.0);
    let a = angle_deg.to_radians();
    analyse(
        &robot,
        &deployment(
            &[
                (0.0, [0.0, 0.0], [0.0, a]),
                (1.0, [length, length], [0.0, a]),
            ],
            false,
        ),
    )
}

#[test]
fn circular_tubes_not_in_one_plane_stray_more_with_angle_curvature_and_length() {
    let angles = [20.0, 60.0, 100.0, 140.0, 160.0];
    let e: Vec<f64> = angles
        .iter()
        .map(|&a| together(12.0, a, 0.1).error.value)
        .collect();
    for w in e.windows(2) {
        assert!(w[1] > w[0], "E not increasing with angle: {e:?}");
    }
    let r = together(12.0, 160.0, 0.1);
    assert!(!r.exact.possible);
    assert_eq!(
        r.exact.reason,
        "cannot follow the leader: tubes 1 and 2 are circular but 160° apart; only 0° or 180° can"
    );
    assert!(r.exact.eq10_residual > 1e-3);
    // Near 180° it falls back to zero.
    let near = together(12.0, 179.0, 0.1).error.value;
    let at = together(12.0, 180.0, 0.1).error.value;
    assert!(near < e[4] && at <= 1e-9, "{near:e} {at:e}");
    // A few mm over 10 cm at κ = 12, as the paper reports.
    assert!(e[4] > 1e-3 && e[4] < 1e-2, "{:e}", e[4]);
    // Grows with curvature and with insertion length.
    let by_k: Vec<f64> = [4.0, 8.0, 12.0]
        .iter()
        .map(|&k| together(k, 160.0, 0.1).error.value)
        .collect();
    assert!(by_k[0] < by_k[1] && by_k[1] < by_k[2], "{by_k:?}");
    let by_l: Vec<f64> = [0.03, 0.06, 0.1]
        .iter()
        .map(|&l| together(12.0, 160.0, l).error.value)
        .collect();
    assert!(by_l[0] < by_l[1] && by_l[1] < by_l[2], "{by_l:?}");
}

#[test]
fn the_bifurcation_parameter_is_the_papers() {
    // κ = 12, EI = 1, ν = 0.3 (GJ = EI/1.3), 10 cm: λ = 1.872 (Sec. VII).
    let r = together(12.0, 160.0, 0.1);
    let lambda = r.exact.bifurcation_parameter.unwrap();
    assert!((lambda - 1.872).abs() < 5e-4, "λ = {lambda}");
    assert!((r.exact.bifurcation_margin.unwrap() - (PI * PI / 4.0 - lambda)).abs() < 1e-15);
}
