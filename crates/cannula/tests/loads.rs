//! The loaded model (Cosserat rod of concentric tubes) against the torsion model at zero load
//! and against closed forms: the Euler elastica cantilever and pure tip moments on arcs.

use cannula::mechanics::loaded::{LoadedSolution, LoadedSolver};
use cannula::model::{Loads, PointForce};
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair, single_arc_tip};
use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn loaded(robot: &Robot, config: &Configuration, loads: Loads) -> LoadedSolution {
    LoadedSolver::new(SolverOptions::default(), loads)
        .unwrap()
        .solve(robot, config)
        .unwrap()
}

fn torsion(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

/// Largest position and frame difference over 201 arc lengths, and of the tip angles.
fn difference(a: &LoadedSolution, b: &Solution) -> (f64, f64, f64) {
    assert_eq!(a.length(), b.length());
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for i in 0..=200 {
        let s = a.length() * i as f64 / 200.0;
        dp = dp.max((a.position(s) - b.position(s)).norm());
        dr = dr.max((a.frame(s) - b.frame(s)).abs().max());
    }
    let mut da = 0.0f64;
    for (x, y) in a.tip_angles().iter().zip(b.tip_angles()) {
        if let (Some(x), Some(y)) = (x, y) {
            da = da.max((x - y).abs());
        }
    }
    (dp, dr, da)
}

fn test_robots() -> Vec<(String, Robot, Configuration)> {
    let mut out = Vec::new();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    for name in ["paper-pair", "helical-pair", "nitinol-three-tube"] {
        let file = cannula::io::load(std::path::Path::new(&format!("{root}/{name}.toml"))).unwrap();
        out.push((name.to_string(), file.robot, file.configuration.unwrap()));
    }
    for angle in [0.0, 1.0, 2.792526803190927, PI] {
        out.push((
            format!("paper pair at {angle}"),
            paper_pair(12.0),
            paper_configuration(0.1, angle),
        ));
    }
    let (r, c) = nitinol_three();
    out.push(("nitinol three".into(), r, c));
    // Tubes ending at different arc lengths, straight parts, a helix, actuator rotation.
    let tubes = vec![
        Tube::new(0.35, 14.0, 0.8, 0.6).with_curved_length(0.08),
        Tube::new(0.3, 8.0, 1.5, 1.1).with_torsion(3.0).with_curved_length(0.12),
        Tube::new(0.2, 4.0, 2.5, 2.0).with_curved_length(0.05),
    ];
    let robot = Robot::new(tubes).unwrap();
    out.push((
        "staggered, base rotation".into(),
        robot.clone(),
        Configuration::with_base_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
    ));
    out.push((
        "staggered, actuator rotation".into(),
        robot.clone(),
        Configuration::with_actuator_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
    ));
    out.push((
        "tied extensions, one retracted".into(),
        robot,
        Configuration::with_base_rotation(vec![0.12, 0.12, -0.01], vec![0.0, 1.5, 0.0]),
    ));
    out
}

#[test]
fn zero_load_equals_the_torsion_model() {
    for (name, robot, config) in test_robots() {
        let a = loaded(&robot, &config, Loads::default());
        let b = torsion(&robot, &config);
        let (dp, dr, da) = difference(&a, &b);
        assert!(dp <= 1e-12, "{name}: positions differ by {dp:e} m");
        assert!(dr <= 1e-11, "{name}: frames differ by {dr:e}");
        assert!(da <= 1e-10, "{name}: tip angles differ by {da:e} rad");
        assert!(a.base_force().norm() < 1e-12 && a.base_moment().norm() < 1e-12);
        assert_eq!(a.stats().load_steps, 0);
    }
}

fn straight(length: f64, ei: f64) -> Tube {
    Tube::new(length, 0.0, ei, ei / 1.3)
}

/// Tip of the cantilever elastica for α = F L²/EI = 1, force perpendicular to the base
/// tangent (classical values).
fn check_elastica(robot: &Robot, config: &Configuration, ei: f64, l: f64) {
    let f = ei / (l * l);
    let loads = Loads {
        tip_force: Vector3::new(0.0, f, 0.0),
        ..Loads::default()
    };
    let sol = loaded(robot, config, loads);
    let tip = sol.tip_position();
    let t = sol.tip_rotation().column(2).into_owned();
    let angle = t[1].atan2(t[2]);
    assert!((tip[1] / l - 0.3017208).abs() < 1e-7, "y/L = {}", tip[1] / l);
    assert!((tip[2] / l - 0.9435668).abs() < 1e-7, "x/L = {}", tip[2] / l);
    assert!((angle - 0.4613520).abs() < 1e-7, "tip angle {angle}");
    assert!(tip[0].abs() < 1e-14);
    // The base carries the whole force and its moment about the base.
    assert!((sol.base_force() - Vector3::new(0.0, f, 0.0)).norm() < 1e-9 * f);
    let moment = tip.cross(&Vector3::new(0.0, f, 0.0));
    assert!((sol.base_moment() - moment).norm() < 1e-9 * f * l);
}

#[test]
fn elastica_one_straight_tube() {
    let (l, ei) = (0.12, 0.7);
    let robot = Robot::new(vec![straight(0.3, ei)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.4]);
    check_elastica(&robot, &config, ei, l);
}

#[test]
fn elastica_several_straight_tubes_with_their_stiffness_summed() {
    let l = 0.1;
    let robot = Robot::new(vec![straight(0.3, 0.5), straight(0.25, 1.2), straight(0.2, 2.0)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l, l, l], vec![0.0, 1.0, 2.0]);
    check_elastica(&robot, &config, 3.7, l);
}

/// Largest distance of the backbone from the arc of curvature `kappa` in the plane of angle θ.
fn arc_deviation(sol: &LoadedSolution, kappa: f64, theta: f64) -> f64 {
    (0..=100)
        .map(|i| {
            let s = sol.length() * i as f64 / 100.0;
            (sol.position(s) - single_arc_tip(kappa, theta, s)).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn pure_tip_moment_bends_an_arc_by_m_over_ei() {
    let (kappa, ei, l, theta) = (10.0, 0.8, 0.15, 0.7);
    let robot = Robot::new(vec![Tube::new(0.3, kappa, ei, ei / 1.3)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![theta]);
    for m in [-3.0, 1.5, 6.0] {
        let axis = Vector3::new(theta.cos(), theta.sin(), 0.0);
        let sol = loaded(&robot, &config, Loads { tip_moment: axis * m, ..Loads::default() });
        let dev = arc_deviation(&sol, kappa + m / ei, theta);
        assert!(dev < 1e-12, "M = {m}: off the arc by {dev:e} m");
    }
}

#[test]
fn pure_tip_moment_on_coplanar_tubes() {
    let (ei1, ei2, k1, k2, l) = (0.6, 1.4, 14.0, 5.0, 0.1);
    let robot = Robot::new(vec![Tube::new(0.3, k1, ei1, 0.5), Tube::new(0.25, k2, ei2, 1.1)]).unwrap();
    let m = 0.9;
    for (second, sign) in [(0.0, 1.0), (PI, -1.0)] {
        let config = Configuration::with_base_rotation(vec![l, l], vec![0.0, second]);
        let sol = loaded(&robot, &config, Loads { tip_moment: Vector3::new(m, 0.0, 0.0), ..Loads::default() });
        let kappa = (ei1 * k1 + sign * ei2 * k2 + m) / (ei1 + ei2);
        let dev = arc_deviation(&sol, kappa, 0.0);
        assert!(dev < 1e-12, "second tube at {second}: off the arc by {dev:e} m");
    }
}

#[test]
fn point_force_at_the_tip_equals_a_tip_force() {
    let robot = paper_pair(12.0);
    let config = paper_configuration(0.1, 1.0);
    let f = Vector3::new(0.3, -0.2, 0.1);
    let a = loaded(&robot, &config, Loads { tip_force: f, ..Loads::default() });
    let b = loaded(
        &robot,
        &config,
        Loads { point_forces: vec![PointForce { s: 0.1, force: f }], ..Loads::default() },
    );
    assert!((a.tip_position() - b.tip_position()).norm() < 1e-14);
    // Halfway, the force is carried on the proximal half only: n jumps by −F there.
    let c = loaded(
        &robot,
        &config,
        Loads { point_forces: vec![PointForce { s: 0.05, force: f }], ..Loads::default() },
    );
    assert!((c.internal_force(0.02) - f).norm() < 1e-9);
    assert!(c.internal_force(0.08).norm() < 1e-9);
}

#[test]
fn uniform_load_on_a_straight_cantilever_matches_small_deflection_theory() {
    // w L⁴/(8 EI) for a small distributed load; the gravity path gives the same shape.
    let (l, ei) = (0.1, 2.0);
    let robot = Robot::new(vec![straight(0.3, ei)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.0]);
    let w = 1e-3;
    let sol = loaded(&robot, &config, Loads { distributed_force: Vector3::new(w, 0.0, 0.0), ..Loads::default() });
    let expected = w * l.powi(4) / (8.0 * ei);
    let got = sol.tip_position()[0];
    assert!((got - expected).abs() < 1e-6 * expected, "{got} vs {expected}");
    let tube = straight(0.3, ei).with_diameters(2e-3, 1e-3).with_density(6450.0);
    let area = tube.area().unwrap();
    let robot = Robot::new(vec![tube]).unwrap();
    let g = w / (6450.0 * area);
    let sol_g = loaded(&robot, &config, Loads { gravity: Vector3::new(g, 0.0, 0.0), ..Loads::default() });
    assert!((sol_g.tip_position() - sol.tip_position()).norm() < 1e-15);
}
