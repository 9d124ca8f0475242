//! Continuation, stable-branch restarts and honest failure.

use cannula::{Configuration, Robot, Solution, SolveError, SolverOptions};

fn pair(kappa: f64) -> Robot {
    cannula::test_problems::paper_pair(kappa)
}

fn config(angle_deg: f64) -> Configuration {
    Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, angle_deg.to_radians()])
}

/// The equilibrium conditions, checked on the returned shape.
fn assert_equilibrium(sol: &Solution, angle_deg: f64) {
    for i in 0..2 {
        assert!(sol.torsional_strain(i, 0.1).unwrap().abs() < 1e-10);
    }
    let d = sol.psi(1, 0.0).unwrap() - sol.psi(0, 0.0).unwrap();
    assert!((d - angle_deg.to_radians()).abs() < 1e-10);
    for k in 0..=20 {
        let s = 0.1 * k as f64 / 20.0;
        let m = sol.torsional_strain(0, s).unwrap() + sol.torsional_strain(1, s).unwrap();
        assert!(m.abs() < 1e-10);
    }
}

#[test]
fn continuation_rescues_a_hard_start() {
    // λ = 2.93 > π²/4: Newton from the untwisted start fails at 150°; continuation in the
    // torsional coupling reaches the equilibrium.
    let robot = pair(15.0);
    let no_cont = SolverOptions {
        continuation: false,
        ..SolverOptions::default()
    };
    assert!(cannula::solve(&robot, &config(150.0), &no_cont).is_err());
    let sol = cannula::solve(&robot, &config(150.0), &SolverOptions::default()).unwrap();
    assert!(sol.stats().continuation_stages > 0, "{:?}", sol.stats());
    assert!(sol.stats().jacobian_determinant.unwrap() > 0.0);
    assert_equilibrium(&sol, 150.0);
}

#[test]
fn beyond_the_bifurcation_the_stable_equilibrium_is_preferred() {
    // λ = 5.2: at 170° Newton from the untwisted start finds the unstable branch (det < 0).
    let robot = pair(20.0);
    let plain = SolverOptions {
        prefer_stable: false,
        ..SolverOptions::default()
    };
    let unstable = cannula::solve(&robot, &config(170.0), &plain).unwrap();
    assert!(unstable.stats().jacobian_determinant.unwrap() < 0.0);
    assert_equilibrium(&unstable, 170.0);
    let stable = cannula::solve(&robot, &config(170.0), &SolverOptions::default()).unwrap();
    assert!(stable.stats().restarts > 0);
    assert!(stable.stats().jacobian_determinant.unwrap() > 0.0);
    assert_equilibrium(&stable, 170.0);
    // Two different equilibria of the same inputs.
    assert!((stable.tip_position() - unstable.tip_position()).norm() > 1e-3);
}

#[test]
fn a_solve_that_does_not_converge_says_so_with_its_residual_and_lambda() {
    let robot = pair(12.0);
    let options = SolverOptions {
        max_iterations: 1,
        continuation: false,
        ..SolverOptions::default()
    };
    match cannula::solve(&robot, &config(160.0), &options) {
        Err(SolveError::NotConverged {
            iterations,
            residual,
            lambda,
        }) => {
            assert!(iterations >= 1);
            assert!(residual.is_finite() && residual > options.tolerance);
            assert!((lambda.unwrap() - 1.872).abs() < 5e-4);
            let msg = SolveError::NotConverged {
                iterations,
                residual,
                lambda,
            }
            .to_string();
            assert!(
                msg.contains("did not converge") && msg.contains("λ = 1.87"),
                "{msg}"
            );
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn bad_options_are_rejected() {
    for o in [
        SolverOptions {
            tolerance: 0.0,
            ..SolverOptions::default()
        },
        SolverOptions {
            max_step: f64::NAN,
            ..SolverOptions::default()
        },
        SolverOptions {
            max_step_angle: -1.0,
            ..SolverOptions::default()
        },
        SolverOptions {
            max_iterations: 0,
            ..SolverOptions::default()
        },
    ] {
        assert!(matches!(
            cannula::Solver::new(o),
            Err(SolveError::Options { .. })
        ));
    }
}

/// Four random tubes (the fuzzing issue's `solve_nonconverged.toml`): the default start and
/// the continuation end on a saddle; the search of the tip-angle torus finds the stable
/// equilibrium, which every solve must return when one exists (docs/stability.md).
#[test]
fn four_tubes_the_stable_search_finds_the_stable_equilibrium() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/repro/solve_nonconverged.toml"
    );
    let file = cannula::io::load(std::path::Path::new(path)).unwrap();
    let config = file.configuration.unwrap();
    let sol = cannula::solve(&file.robot, &config, &SolverOptions::default()).unwrap();
    assert!(sol.stability().stable, "{:?}", sol.stability());
    assert!(sol.stats().residual <= 1e-11, "{:?}", sol.stats());
    assert!(
        sol.stats().restarts > 0,
        "found by the search: {:?}",
        sol.stats()
    );
}
