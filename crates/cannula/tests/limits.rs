//! Issue 8's repro inputs (tests/data/repro, copied from the issue) and the bounds of
//! docs/limits.md: every verdict right, every input bounded.

use std::path::PathBuf;

use cannula::ftl::{analyze, Violation};
use cannula::io::{load, parse_str, Format, InputFile};
use cannula::model::limits;
use cannula::{Configuration, ModelError, Robot, SolveError, SolverOptions, Tube};

fn repro(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/repro")
        .join(name)
}

fn load_repro(name: &str) -> InputFile {
    load(&repro(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn load_error(name: &str) -> String {
    match load(&repro(name)) {
        Ok(_) => panic!("{name} accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_precurved_tube_coming_out_behind_the_tip_is_not_exact() {
    // Tube 2 (precurved) comes out at the last step, behind the 100-mm-long straight tube.
    let f = load_repro("ftl_exact_verdict_wrong.toml");
    let d = f.deployment.unwrap();
    let r = analyze(
        &f.robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(r.error.value > 4e-4, "E = {:e}", r.error.value);
    assert!(!r.exact.possible, "{}", r.exact.reason);
    match &r.exact.violations[0] {
        Violation::AppearsBehindTip {
            tube,
            step,
            robot_length,
            t,
        } => {
            assert_eq!(tube.index, 1);
            assert_eq!(tube.name.as_deref(), Some("outer_curved"));
            assert_eq!(*step, 10);
            assert!((robot_length - 0.1).abs() < 1e-12);
            // e₂ goes from −0.01 to 0.001 over t ∈ [0, 1]: out at t = 0.01/0.011.
            assert!((t - 0.01 / 0.011).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(r.exact.reason, r.exact.violations[0].to_string());
    assert!(r.exact.reason.contains("tube 2 (\"outer_curved\")"));
    assert!(r.exact.reason.contains("Sec. V.E"));
}

#[test]
fn a_stop_between_two_steps_is_exact() {
    // The Sec. V.E sequence, stopping at t = 0.5263 (between steps 105 and 106 of 200).
    let f = load_repro("ftl_stop_between_steps.toml");
    let d = f.deployment.unwrap();
    let r = analyze(
        &f.robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(r.error.value <= 1e-9, "E = {:e}", r.error.value);
    assert!(r.exact.possible, "{}", r.exact.reason);
    assert!(r.exact.violations.is_empty());
    // λ over the 6 cm the opposed tubes overlap (eq. 13): L²κ²·EI²·2GJ/(GJ²·2EI) = L²κ²·1.3.
    let lambda = r.exact.bifurcation_parameter.unwrap();
    assert!(
        (lambda - 0.06f64.powi(2) * 144.0 * 1.3).abs() < 1e-12,
        "{lambda}"
    );
}

#[test]
fn no_two_shapes_of_non_zero_length_have_no_worst_pair() {
    let f = load_repro("ftl_worst_null_all_retracted.toml");
    let d = f.deployment.unwrap();
    let r = analyze(
        &f.robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert_eq!(r.error.value, 0.0);
    assert!(r.error.worst.is_none());
}

#[test]
fn a_curvature_of_1e12_is_refused_naming_the_tube_and_key() {
    let e = load_error("extreme_curvature.toml");
    assert!(
        e.contains(
            "extreme_curvature.toml: tubes[1].curvature: curvature × curved_length = 3.000e11 rad"
        ),
        "{e}"
    );
    assert!(
        e.contains("more than the 100 turns") && e.contains("docs/limits.md"),
        "{e}"
    );
}

#[test]
fn a_billion_steps_are_refused_naming_the_key_and_the_memory() {
    let e = load_error("huge_steps.toml");
    assert!(
        e.contains("huge_steps.toml: deployment.steps: 1000000000 is more than the maximum of 100000 steps (it would need about 512.000 GB of memory"),
        "{e}"
    );
}

#[test]
fn a_float_for_an_integer_key_is_refused() {
    let e = load_error("float_for_integer.toml");
    assert!(
        e.ends_with("float_for_integer.toml: deployment.samples: must be a positive integer, got 2.0, a floating-point number; write it without a decimal point or exponent"),
        "{e}"
    );
    let json = r#"{"tubes": [{"length": 0.3, "curvature": 1, "bending_stiffness": 1,
        "torsional_stiffness": 1}], "deployment": {"steps": 1000.0, "samples": 10,
        "waypoints": [{"t": 0, "extension": [0], "rotation": [0]},
                      {"t": 1, "extension": [0.1], "rotation": [0]}]}}"#;
    let e = parse_str(json, Format::Json, "d.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("d.json: deployment.steps: must be a positive integer, got 1000.0"),
        "{e}"
    );
}

/// A valid file of two tubes with `tube` (TOML lines) as tube 2 and this `[deployment]`.
fn file(tube: &str, steps: &str, samples: &str, waypoints: usize) -> String {
    let mut s = format!(
        "[[tubes]]\nlength = 0.3\ncurvature = 5\nbending_stiffness = 1\ntorsional_stiffness = 0.8\n\n[[tubes]]\n{tube}\n\n[deployment]\nsteps = {steps}\nsamples = {samples}\n"
    );
    for k in 0..waypoints {
        let t = k as f64 / (waypoints - 1) as f64;
        s += &format!(
            "[[deployment.waypoints]]\nt = {t:?}\nextension = [{:?}, 0.0]\nrotation = [0.0, 0.0]\n",
            0.1 * t
        );
    }
    s
}

const OK_TUBE: &str =
    "length = 0.2\ncurvature = 8\nbending_stiffness = 1\ntorsional_stiffness = 0.8";

fn error_of(text: &str) -> String {
    parse_str(text, Format::Toml, "f.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn sizes_past_their_maxima_are_refused() {
    assert!(parse_str(&file(OK_TUBE, "100000", "100", 2), Format::Toml, "f.toml").is_ok());
    let e = error_of(&file(OK_TUBE, "100001", "2", 2));
    assert!(
        e.starts_with("f.toml: deployment.steps: 100001 is more than the maximum of 100000 steps"),
        "{e}"
    );
    let e = error_of(&file(OK_TUBE, "1", "1000001", 2));
    assert!(e.starts_with("f.toml: deployment.samples: 1000001 is more than the maximum of 1000000 samples (it would need about 24.000 MB"), "{e}");
    let e = error_of(&file(OK_TUBE, "100000", "101", 2));
    assert!(e.starts_with("f.toml: deployment.samples: 100000 steps × 101 samples = 10100000 sampled points, more than the maximum of 10000000"), "{e}");
    let e = error_of(&file(OK_TUBE, "10", "10", limits::MAX_WAYPOINTS + 1));
    assert!(
        e.starts_with(
            "f.toml: deployment.waypoints: 100001 is more than the maximum of 100000 waypoints"
        ),
        "{e}"
    );
}

#[test]
fn tubes_no_tube_can_be_are_refused_naming_the_key() {
    let cases = [
        (
            "length = 0.2\ncurvature = 8\nbending_stiffness = 1e31\ntorsional_stiffness = 0.8",
            "tubes[2].bending_stiffness: 1e31 N·m² is outside the accepted range [1e-30, 1e30]",
        ),
        (
            "length = 0.2\ncurvature = 8\nbending_stiffness = 1\ntorsional_stiffness = 1e-31",
            "tubes[2].torsional_stiffness: 1e-31 N·m² is outside the accepted range",
        ),
        (
            "length = 0.2\ncurvature = 3000\nbending_stiffness = 1\ntorsional_stiffness = 0.8\nouter_diameter = 0.001\ninner_diameter = 0.0005",
            "tubes[2].curvature: 3000 1/m bends the outer surface by a strain outer_diameter / 2 × curvature = 1.500e2 %",
        ),
        (
            "length = 0.2\ncurvature = 1e4\nbending_stiffness = 1\ntorsional_stiffness = 0.8",
            "tubes[2].curvature: curvature × curved_length = 2.000e3 rad is 3.183e2 turns",
        ),
        (
            "length = 0.2\ncurvature = 1\ntorsion = 1e4\nbending_stiffness = 1\ntorsional_stiffness = 0.8",
            "tubes[2].torsion: torsion × curved_length = 2.000e3 rad",
        ),
        (
            "length = 0.2\ncurvature = 10\nbending_stiffness = 1e20\ntorsional_stiffness = 1",
            "tubes[2].torsional_stiffness: curvature × √(bending_stiffness / torsional_stiffness) × curved_length = 2.000e10 rad",
        ),
    ];
    for (tube, expected) in cases {
        let e = error_of(&file(tube, "10", "10", 2));
        assert!(e.starts_with(&format!("f.toml: {expected}")), "{e}");
    }
    // Within the bounds they are accepted: 99.99 turns, and a strain of 100 %.
    let k = 2.0 * std::f64::consts::PI * 99.99 / 0.2;
    let at =
        format!("length = 0.2\ncurvature = {k:?}\nbending_stiffness = 1\ntorsional_stiffness = 1");
    assert!(parse_str(&file(&at, "10", "10", 2), Format::Toml, "f.toml").is_ok());
    let t = Tube::new(0.001, 2000.0, 1.0, 1.0).with_diameters(0.001, 0.0005);
    assert!(t.validate(0).is_ok());
    let t = Tube::new(0.001, 2000.0 * (1.0 + 1e-12), 1.0, 1.0).with_diameters(0.001, 0.0005);
    assert!(matches!(
        t.validate(0),
        Err(ModelError::Tube { key, .. }) if key == "curvature"
    ));
}

#[test]
fn a_solve_that_would_need_too_many_steps_stops_before_integrating() {
    // A straight tube of 2 km: steps of at most max_step = 2 cm are 100 000.
    let long = Robot::new(vec![Tube::new(2000.0, 0.0, 1.0, 1.0)]).unwrap();
    let c = Configuration::with_base_rotation(vec![2000.0], vec![0.0]);
    let e = cannula::solve(&long, &c, &SolverOptions::default()).unwrap_err();
    match &e {
        SolveError::TooMuchWork {
            tube,
            key,
            steps,
            limit,
            ..
        } => {
            assert_eq!(
                (*tube, *key, *limit),
                (0, "length", limits::MAX_INTEGRATION_STEPS)
            );
            assert_eq!(*steps, 100_000.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().starts_with(
        "tubes[1].length: this configuration would need 1.000e5 Runge–Kutta steps per integration over its 2000 m, more than the maximum of 50000"
    ), "{e}");
    // 1000 m need exactly 50 000 steps: allowed.
    let c = Configuration::with_base_rotation(vec![1000.0], vec![0.0]);
    let sol = cannula::solve(&long, &c, &SolverOptions::default()).unwrap();
    assert_eq!(sol.stats().steps, limits::MAX_INTEGRATION_STEPS);
    // Steps that turn the frame or the tube angles by 1e-6 rad, with tube 1 retracted: the
    // outer tube (tube 2, κ = 10 1/m, alone on [0, 0.2]) sets the grid. Its bending rate is κ = 10; the
    // torsional coupling of eq. 7 turns its angle at κ√(EI/GJ): 8.94 with GJ = 1.25 (the
    // curvature names the step), 11.2 with GJ = 0.8 (the torsional stiffness does).
    let fine = SolverOptions {
        max_step_angle: 1e-6,
        ..SolverOptions::default()
    };
    let c = Configuration::with_base_rotation(vec![0.0, 0.2], vec![0.0, 0.0]);
    for (gj, expected) in [(1.25, "curvature"), (0.8, "torsional_stiffness")] {
        let pair = Robot::new(vec![
            Tube::new(0.3, 1.0, 1.0, gj),
            Tube::new(0.3, 10.0, 1.0, gj),
        ])
        .unwrap();
        match cannula::solve(&pair, &c, &fine).unwrap_err() {
            SolveError::TooMuchWork { tube, key, .. } => assert_eq!((tube, key), (1, expected)),
            other => panic!("{other:?}"),
        }
    }
}
