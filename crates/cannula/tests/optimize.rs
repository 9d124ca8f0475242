//! `study::optimize`: the optimised E is never above either baseline (paper pair, a
//! three-tube robot) and beats the all-together insertion; tube sets that can follow the
//! leader exactly reach E ≤ 1e-6 m from a start that does not; the result is the E of
//! `analyze` on the returned deployment; the constraints hold; bad settings are rejected
//! with the key named. Budgets and resolutions are small (CI time): the full paper-pair run is
//! in `benches/optimize.rs` and `docs/optimize.md`.

use cannula::ftl::analyze;
use cannula::io::{load, parse_str, Format};
use cannula::study::optimize::{optimize, optimize_with, OptimizeSettings, Origin};
use cannula::test_problems::paper_pair;
use cannula::{Configuration, Robot, SolverOptions, Tube};

fn small(knots: usize, budget: usize) -> OptimizeSettings {
    OptimizeSettings {
        knots,
        budget,
        steps: 40,
        samples: 200,
        coarse_steps: 20,
        coarse_samples: 100,
        refine_share: 0.1,
        ..OptimizeSettings::default()
    }
}

/// The returned E is `analyze`'s on the returned deployment, bit for bit.
fn check_reported(robot: &Robot, r: &cannula::study::Optimized) {
    let again = analyze(
        robot,
        &r.deployment,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert_eq!(again.error.value, r.ftl_error);
    assert_eq!(r.report.error.value, r.ftl_error);
    assert!(r.report.run.snaps.is_empty());
}

#[test]
fn paper_pair_beats_both_baselines() {
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let r = optimize(
        &robot,
        &target,
        &small(3, 400),
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    let (together, plan) = (r.baseline.together.unwrap(), r.baseline.plan.unwrap());
    assert!(together > 2e-3, "together E = {together}");
    assert!(r.ftl_error <= together && r.ftl_error <= plan);
    // Not just the baseline handed back: the search itself does far better.
    assert_eq!(r.origin, Origin::Search);
    assert!(
        r.ftl_error < 0.4 * together,
        "E = {} vs {together}",
        r.ftl_error
    );
    assert!(r.evaluations <= 400, "{} evaluations", r.evaluations);
    assert!(r.coarse_evaluations < r.evaluations);
    check_reported(&robot, &r);
    let last = r.deployment.waypoints.last().unwrap();
    assert_eq!((last.t, &last.configuration), (1.0, &target));
}

#[test]
fn same_seed_same_result_other_seed_other_path() {
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 2.0]);
    let s = small(1, 60);
    let o = SolverOptions::default();
    let (a, b) = (
        optimize(&robot, &target, &s, &cannula::Model::Torsion, &o).unwrap(),
        optimize(&robot, &target, &s, &cannula::Model::Torsion, &o).unwrap(),
    );
    assert_eq!(a.deployment, b.deployment);
    assert_eq!((a.ftl_error, a.evaluations), (b.ftl_error, b.evaluations));
    let c = optimize(
        &robot,
        &target,
        &OptimizeSettings { seed: 7, ..s },
        &cannula::Model::Torsion,
        &o,
    )
    .unwrap();
    assert_ne!(a.deployment, c.deployment);
}

#[test]
fn three_tube_robot_never_above_the_baselines() {
    let file = load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/nitinol-three-tube.toml"
    )))
    .unwrap();
    let target = file.configuration.unwrap();
    let s = OptimizeSettings {
        max_rotation_excursion: Some(0.5),
        ..small(1, 120)
    };
    let r = optimize(
        &file.robot,
        &target,
        &s,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    for b in [r.baseline.together, r.baseline.plan].into_iter().flatten() {
        assert!(r.ftl_error <= b, "E = {} above a baseline {b}", r.ftl_error);
    }
    check_reported(&file.robot, &r);
    // Insertion only, within [0, target], rotations within the excursion of the line.
    let w = &r.deployment.waypoints;
    assert_eq!(w.last().unwrap().configuration, target);
    for pair in w.windows(2) {
        for i in 0..3 {
            let (a, b) = (
                pair[0].configuration.extension[i],
                pair[1].configuration.extension[i],
            );
            assert!(a <= b && b <= target.extension[i] && a >= 0.0);
        }
    }
    if r.origin == Origin::Search {
        for p in w {
            for (x, y) in p
                .configuration
                .rotation
                .values()
                .iter()
                .zip(target.rotation.values())
            {
                assert!((x - y).abs() < 0.5);
            }
        }
    }
}

/// A coplanar pair of different curvatures, inner tube twice as far out: exact when the
/// tubes move together to the outer's target, then the inner alone (Sec. V.E); inserted
/// together linearly, it does not follow the leader.
#[test]
fn coplanar_circular_pair_is_found_exact() {
    let inner = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let outer = Tube::new(0.3, 6.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![inner, outer]).unwrap();
    let target = Configuration::with_base_rotation(vec![0.1, 0.05], vec![0.0, 0.0]);
    let s = OptimizeSettings {
        steps: 20,
        samples: 50,
        coarse_steps: 20,
        coarse_samples: 50,
        ..small(1, 1500)
    };
    let r = optimize(
        &robot,
        &target,
        &s,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(r.baseline.together.unwrap() > 1e-4);
    assert!(
        r.ftl_error <= 1e-6,
        "E = {} {:?} {:?} {}",
        r.ftl_error,
        r.baseline,
        r.origin,
        r.infeasible
    );
    check_reported(&robot, &r);
}

/// Two helices of equal torsion and different curvatures (10 and 5 1/m), the inner one
/// twice as far out: exact when they move
/// together to the outer's target, then the inner alone; inserted together linearly, they do
/// not follow the leader.
#[test]
fn equal_torsion_helices_are_found_exact() {
    let inner = Tube::new(0.3, 10.0, 1.0, 1.0 / 1.3).with_torsion(8.0);
    let outer = Tube::new(0.3, 5.0, 1.0, 1.0 / 1.3).with_torsion(8.0);
    let robot = Robot::new(vec![inner, outer]).unwrap();
    let target = Configuration::with_base_rotation(vec![0.08, 0.04], vec![0.0, 0.0]);
    let s = OptimizeSettings {
        steps: 20,
        samples: 50,
        coarse_steps: 20,
        coarse_samples: 50,
        ..small(1, 1500)
    };
    let r = optimize(
        &robot,
        &target,
        &s,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(r.baseline.together.unwrap() > 1e-4, "{:?}", r.baseline);
    assert!(
        r.ftl_error <= 1e-6,
        "E = {} {:?} {:?} {}",
        r.ftl_error,
        r.baseline,
        r.origin,
        r.infeasible
    );
    check_reported(&robot, &r);
}

#[test]
fn fixed_rotations_and_a_given_start_are_kept() {
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 2.5]);
    let start = Configuration::with_base_rotation(vec![0.02, 0.0], vec![0.3, 2.5]);
    let s = OptimizeSettings {
        fixed_rotation: vec![1],
        ..small(3, 60)
    };
    let r = optimize_with(
        &robot,
        &target,
        Some(&start),
        &s,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
        &|_| {},
    )
    .unwrap();
    let w = &r.deployment.waypoints;
    assert_eq!(w[0].configuration, start);
    for p in w {
        // Tube 1 on the straight line from 0.3 to 0.
        let line = 0.3 * (1.0 - p.t);
        assert!((p.configuration.rotation.values()[0] - line).abs() < 1e-15);
    }
}

#[test]
fn bad_settings_are_rejected_with_the_key() {
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 2.5]);
    let o = SolverOptions::default();
    for (s, key) in [
        (
            OptimizeSettings {
                knots: 0,
                ..Default::default()
            },
            "optimize.knots",
        ),
        (
            OptimizeSettings {
                budget: 0,
                ..Default::default()
            },
            "optimize.budget",
        ),
        (
            OptimizeSettings {
                samples: 1,
                ..Default::default()
            },
            "optimize.samples",
        ),
        (
            OptimizeSettings {
                refine_share: 1.0,
                ..Default::default()
            },
            "optimize.refine_share",
        ),
        (
            OptimizeSettings {
                max_rotation_excursion: Some(-1.0),
                ..Default::default()
            },
            "optimize.max_rotation_excursion",
        ),
        (
            OptimizeSettings {
                fixed_rotation: vec![3],
                ..Default::default()
            },
            "optimize.fixed_rotation[1]",
        ),
    ] {
        let e = optimize(&robot, &target, &s, &cannula::Model::Torsion, &o)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&format!("{key}: ")), "{e}");
    }
    let beyond = Configuration::with_base_rotation(vec![0.31, 0.1], vec![0.0, 2.5]);
    let e = optimize(&robot, &beyond, &small(1, 10), &cannula::Model::Torsion, &o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("configuration.extension[1]") && e.contains("length"),
        "{e}"
    );
}

const PAIR: &str = "[[tubes]]\nlength = 0.3\ncurvature = 12\nbending_stiffness = 1\n\
    torsional_stiffness = 0.77\n\n[[tubes]]\nlength = 0.3\ncurvature = 12\n\
    bending_stiffness = 1\ntorsional_stiffness = 0.77\n\n[configuration]\n\
    extension = [0.1, 0.1]\nrotation = [0.0, 2.0]\n";

#[test]
fn optimize_table_is_read_and_checked() {
    let text = format!(
        "{PAIR}\n[optimize]\nknots = 5\nbudget = 100\nseed = 3\ninsertion_only = false\n\
         max_rotation_excursion = 0.4\nfixed_rotation = [2]\ncoarse_steps = 10\n"
    );
    let f = parse_str(&text, Format::Toml, "f.toml").unwrap();
    let o = f.optimize.unwrap();
    assert_eq!(
        o,
        OptimizeSettings {
            knots: 5,
            budget: 100,
            seed: 3,
            insertion_only: false,
            max_rotation_excursion: Some(0.4),
            fixed_rotation: vec![2],
            coarse_steps: 10,
            ..OptimizeSettings::default()
        }
    );
    assert_eq!(
        parse_str(PAIR, Format::Toml, "f.toml").unwrap().optimize,
        None
    );
    for (table, message) in [
        ("knots = 0", "f.toml: optimize.knots: must be at least 1"),
        (
            "budget = -5",
            "f.toml: optimize.budget: must be a non-negative integer, got -5",
        ),
        (
            "budget = 1.5",
            "f.toml: optimize.budget: must be a non-negative integer, got 1.5",
        ),
        ("knot = 3", "f.toml: optimize: unknown key `knot`"),
        (
            "fixed_rotation = [0]",
            "f.toml: optimize.fixed_rotation[1]: tube 0 does not exist",
        ),
        (
            "insertion_only = 1",
            "f.toml: optimize.insertion_only: must be a boolean",
        ),
        (
            "max_rotation_excursion = 0",
            "f.toml: optimize.max_rotation_excursion: must be a positive number",
        ),
    ] {
        let e = parse_str(
            &format!("{PAIR}\n[optimize]\n{table}\n"),
            Format::Toml,
            "f.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with(message), "{table}: {e}");
    }
    let e = parse_str(
        &PAIR.replace("[0.1, 0.1]", "[0.1, 0.35]"),
        Format::Toml,
        "f.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("f.toml: configuration.extension[2]: 0.35 is more than"),
        "{e}"
    );
}
