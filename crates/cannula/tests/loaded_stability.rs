//! The Jacobi test under loads (`mechanics::loaded::stability`) against the torsion model's
//! test at zero load and against Euler's buckling load of a straight cantilever.

use cannula::mechanics::loaded::stability::stability;
use cannula::mechanics::loaded::LoadedSolver;
use cannula::model::Loads;
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Robots and configurations with stable and unstable equilibria (the λ ≈ 27.8 pair at
/// 3.0 rad with the stable search off returns the saddle of docs/stability.md).
fn cases() -> Vec<(String, Robot, Configuration, SolverOptions)> {
    let mut out = Vec::new();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    for name in ["paper-pair", "helical-pair", "nitinol-three-tube"] {
        let file = cannula::io::load(std::path::Path::new(&format!("{root}/{name}.toml"))).unwrap();
        let config = file.configuration.unwrap();
        out.push((
            name.to_string(),
            file.robot,
            config,
            SolverOptions::default(),
        ));
    }
    for angle in [0.0, 1.0, 2.8, PI] {
        out.push((
            format!("paper pair at {angle}"),
            paper_pair(12.0),
            paper_configuration(0.1, angle),
            SolverOptions::default(),
        ));
    }
    let (r, c) = nitinol_three();
    out.push(("nitinol three".into(), r, c, SolverOptions::default()));
    let t = Tube::new(0.3853, 12.0, 1.0, 1.0 / 1.3);
    let pair = Robot::new(vec![t.clone(), t]).unwrap();
    for (angle, prefer_stable) in [(3.0, false), (3.0, true), (PI, false), (2.0, true)] {
        out.push((
            format!("λ = 27.8 pair at {angle}, prefer_stable {prefer_stable}"),
            pair.clone(),
            Configuration::with_base_rotation(vec![0.3853; 2], vec![0.0, angle]),
            SolverOptions {
                prefer_stable,
                ..SolverOptions::default()
            },
        ));
    }
    out
}

/// With zero load the loaded test calls stable exactly the equilibria the torsion test does.
#[test]
fn zero_load_agrees_with_the_torsion_test() {
    let mut unstable = 0;
    for (name, robot, config, options) in cases() {
        let torsion = cannula::solve(&robot, &config, &options).unwrap();
        let sol = LoadedSolver::new(options, Loads::default())
            .unwrap()
            .solve(&robot, &config)
            .unwrap();
        let ours = stability(&sol);
        let theirs = torsion.stability();
        assert_eq!(ours.stable, theirs.stable, "{name}");
        assert_eq!(
            ours.conjugate_points.len(),
            theirs.conjugate_points.len(),
            "{name}"
        );
        unstable += usize::from(!theirs.stable);
    }
    assert!(unstable >= 2, "the cases include unstable equilibria");
}

/// A straight cantilever under a dead axial compression P is stable exactly below Euler's
/// P = π²EI/(4L²).
#[test]
fn euler_buckling_of_a_straight_cantilever() {
    let (l, ei) = (0.3, 1.0);
    let critical = PI * PI * ei / (4.0 * l * l);
    let robot = Robot::new(vec![Tube::new(l, 0.0, ei, ei / 1.3)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.0]);
    for (factor, expect) in [(0.5, true), (0.95, true), (1.05, false), (1.5, false)] {
        let loads = Loads {
            tip_force: Vector3::new(0.0, 0.0, -factor * critical),
            ..Loads::default()
        };
        let sol = LoadedSolver::new(SolverOptions::default(), loads)
            .unwrap()
            .solve(&robot, &config)
            .unwrap();
        let st = stability(&sol);
        assert_eq!(st.stable, expect, "P = {factor} P_cr: {st:?}");
        if !expect {
            // Euler's mode cos(k s), k² = P/EI, has its first zero of θ′ at s = π/(2k):
            // the double conjugate point of both bending planes, listed once.
            let at = PI / 2.0 / (factor * critical / ei).sqrt();
            assert_eq!(st.conjugate_points.len(), 1, "{st:?}");
            assert!(
                (st.conjugate_points[0] - at).abs() < 1e-4,
                "{st:?} against {at}"
            );
        }
    }
}
