//! Stability in `cannula solve`, `cannula branches` and `cannula stability` (docs/stability.md):
//! the issue's cases against closed forms.

mod common;

use std::f64::consts::PI;

use common::*;
use serde_json::Value;

const GJ: f64 = 0.7692307692307692;

/// Two equal tubes (κ = 12 1/m, EI = 1, GJ = 1/1.3) of length `len`, at extension `ext` and
/// the given rotations of kind `key`.
fn pair(len: f64, ext: f64, key: &str, rot: [f64; 2]) -> String {
    let tube = format!(
        "[[tubes]]\nlength = {len:?}\ncurvature = 12.0\nbending_stiffness = 1.0\n\
         torsional_stiffness = {GJ:?}\n\n"
    );
    format!(
        "{tube}{tube}[configuration]\nextension = [{ext:?}, {ext:?}]\n{key} = [{:?}, {:?}]\n",
        rot[0], rot[1]
    )
}

/// λ of eq. 13 for that pair: ext² κ² EI / GJ.
fn lambda(ext: f64) -> f64 {
    ext * ext * 144.0 / GJ
}

/// The extension at which the pair has λ.
fn ext_for(lambda: f64) -> f64 {
    (lambda * GJ / 144.0).sqrt()
}

fn json(args: &[&str]) -> Value {
    let r = cannula(args);
    assert!(r.ok, "{args:?} failed: {}", r.stderr);
    assert!(!r.stdout.contains("NaN"), "NaN in output");
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

#[test]
fn the_issue_examples_are_solved_to_a_stable_equilibrium_and_say_so() {
    let dir = tmp();
    for rot in [3.0, PI] {
        let f = write(
            dir.path(),
            "pair.toml",
            &pair(0.3853, 0.3853, "rotation", [0.0, rot]),
        );
        assert!((lambda(0.3853) - 27.8).abs() < 0.05);
        let v = solve_json(&f, &["--points", "5"]);
        let st = &v["stability"];
        assert_eq!(st["stable"], Value::Bool(true), "{st}");
        assert!(numbers(&st["conjugate_points"]).is_empty());
        assert!(st["measure"].as_f64().unwrap() > 0.0);
        let tw = numbers(&v["base_twist"]);
        // The stable equilibria have a large relative twist (the untwisted one is a saddle).
        assert!(
            ((tw[1] - tw[0]).abs() - 27.3).abs() < 0.5,
            "{tw:?} at {rot}"
        );
        let r = cannula(["solve", f.to_str().unwrap()]);
        assert!(r.ok, "{}", r.stderr);
        assert!(
            r.stdout.contains("stability:          stable"),
            "{}",
            r.stdout
        );
        assert!(!r.stderr.contains("warning"), "{}", r.stderr);
    }
}

#[test]
fn the_summary_of_a_solve_always_states_stability() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let r = cannula(["solve", f.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.contains("stability:          stable (Jacobi test"),
        "{}",
        r.stdout
    );
    let f = write(dir.path(), "one.toml", &single_tube(10.0, 0.1, 0.3));
    let v = solve_json(&f, &[]);
    assert_eq!(v["stability"]["stable"], Value::Bool(true));
    assert_eq!(v["stability"]["measure"].as_f64(), Some(1.0));
}

#[test]
fn branches_are_monotone_exactly_below_the_critical_lambda() {
    let dir = tmp();
    let critical = PI * PI / 4.0;
    for (lam, monotone) in [
        (0.97 * critical, true),
        (1.03 * critical, false),
        (27.8, false),
    ] {
        let ext = ext_for(lam);
        let f = write(
            dir.path(),
            "p.toml",
            &pair(0.4, ext, "rotation", [0.0, 1.0]),
        );
        let v = json(&[
            "branches",
            f.to_str().unwrap(),
            "--tube",
            "2",
            "--json",
            "--points",
            "200",
        ]);
        assert_eq!(v["tube"].as_u64(), Some(2));
        let pts = v["points"].as_array().unwrap();
        assert_eq!(pts.len(), 200);
        let folds = v["folds"].as_array().unwrap();
        assert_eq!(
            folds.is_empty(),
            monotone,
            "λ = {lam}: {} folds",
            folds.len()
        );
        assert_eq!(v["monotone"], Value::Bool(monotone));
        // Monotone input along the curve ⇔ no fold; the input advances by one turn.
        let r: Vec<f64> = pts
            .iter()
            .map(|p| p["rotation"].as_f64().unwrap())
            .collect();
        let increasing = r.windows(2).all(|w| w[1] > w[0]);
        assert_eq!(increasing, monotone, "λ = {lam}");
        let unstable = pts
            .iter()
            .filter(|p| p["stable"] == Value::Bool(false))
            .count();
        assert_eq!(unstable == 0, monotone, "λ = {lam}: {unstable} unstable");
        // Labels agree with the slope of the curve (an independent check from the inputs
        // alone): where the input falls as the tip angle rises, the equilibrium is unstable;
        // stable points have a rising input.
        for (i, p) in pts.iter().enumerate().skip(1).take(pts.len() - 2) {
            let slope = r[i + 1] - r[i - 1];
            if slope.abs() > 1e-3 && p["stable"] == Value::Bool(true) {
                assert!(slope > 0.0, "λ = {lam}, point {i}");
            }
            if slope < -1e-3 {
                assert_eq!(p["stable"], Value::Bool(false), "λ = {lam}, point {i}");
            }
        }
        if !monotone {
            // Just past critical, two folds per period (four past 9π²/4, where folds also
            // separate one from two conjugate points); the two that end the stable stretch
            // snap, with a non-zero tip jump, to a stable point of the same input.
            let expected = if lam > 9.0 * critical { 4 } else { 2 };
            assert_eq!(folds.len(), expected, "λ = {lam}");
            let snaps = v["snaps"].as_array().unwrap();
            assert_eq!(snaps.len(), 2, "λ = {lam}: {snaps:?}");
            for s in snaps {
                assert!(s["tip_jump"].as_f64().unwrap() > 1e-3, "{s}");
                let fold = &folds[s["fold"].as_u64().unwrap() as usize];
                let d = s["rotation"].as_f64().unwrap() - fold["rotation"].as_f64().unwrap();
                assert!(d.abs() < 1e-12);
            }
        }
    }
}

#[test]
fn branches_plot_writes_the_s_curve() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "p.toml",
        &pair(0.4, 0.3853, "rotation", [0.0, 1.0]),
    );
    let out = dir.path().join("plots");
    let r = cannula([
        "branches",
        f.to_str().unwrap(),
        "--tube",
        "1",
        "--points",
        "100",
        "--plot",
        out.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("folds: 4"), "{}", r.stdout);
    assert!(
        r.stdout.contains("snaps to the stable equilibrium"),
        "{}",
        r.stdout
    );
    let svg = std::fs::read_to_string(out.join("branches.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert!(svg.contains("UNSTABLE"));
    let png = std::fs::read(out.join("branches.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn branches_rejects_bad_tubes_cleanly() {
    let dir = tmp();
    let f = write(dir.path(), "p.toml", PAIR);
    for (k, msg) in [("0", "--tube"), ("3", "--tube")] {
        let r = cannula(["branches", f.to_str().unwrap(), "--tube", k]);
        assert!(
            !r.ok && r.stdout.is_empty() && r.stderr.contains(msg),
            "{}",
            r.stderr
        );
    }
    let r = cannula([
        "branches",
        f.to_str().unwrap(),
        "--tube",
        "1",
        "--points",
        "1",
    ]);
    assert!(!r.ok && r.stderr.contains("--points"), "{}", r.stderr);
}

/// The root of √λ·tan√λ = L/β below π²/4, by bisection to 1e-12.
fn transmission_critical(ratio: f64) -> f64 {
    let (mut a, mut b) = (1e-12, PI * PI / 4.0 - 1e-12);
    while b - a > 1e-12 {
        let m = 0.5 * (a + b);
        if m.sqrt() * m.sqrt().tan() > ratio {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn the_stability_command_gives_the_critical_lambda_of_the_closed_forms() {
    let dir = tmp();
    // Base rotations: critical λ = π²/4.
    for (ext, free) in [(0.1, true), (0.3853, false)] {
        let f = write(
            dir.path(),
            "p.toml",
            &pair(0.4, ext, "rotation", [0.0, 0.0]),
        );
        let v = json(&["stability", f.to_str().unwrap(), "--json"]);
        assert_eq!(v["snap_free"], Value::Bool(free), "{v}");
        let c = v["critical_bifurcation_parameter"].as_f64().unwrap();
        assert!((c - PI * PI / 4.0).abs() < 1e-6, "{c}");
        let l = v["bifurcation_parameter"].as_f64().unwrap();
        assert!((l - lambda(ext)).abs() < 1e-9);
        assert_eq!(v["worst"]["measure"].as_f64().unwrap() > 0.0, free);
    }
    // Actuator rotations through straight transmissions of length β = 0.5 L.
    let ext = 0.1;
    let f = write(
        dir.path(),
        "a.toml",
        &pair(0.15, ext, "actuator_rotation", [0.0, 0.0]),
    );
    let v = json(&["stability", f.to_str().unwrap(), "--json"]);
    let c = v["critical_bifurcation_parameter"].as_f64().unwrap();
    let exact = transmission_critical(2.0);
    assert!((exact - 1.1597).abs() < 1e-4);
    assert!((c - exact).abs() < 1e-6, "{c} vs {exact}");
    // λ = 1.872 is above it: not snap-free through these transmissions.
    assert_eq!(v["snap_free"], Value::Bool(false));
    let r = cannula(["stability", f.to_str().unwrap()]);
    assert!(r.ok && r.stdout.contains("snap-free: NO"), "{}", r.stdout);
}

#[test]
fn three_tubes_are_scanned_for_folds() {
    let dir = tmp();
    let tube = |k: f64| {
        format!(
            "[[tubes]]\nlength = 0.4\ncurvature = {k:?}\nbending_stiffness = 1.0\n\
             torsional_stiffness = {GJ:?}\n\n"
        )
    };
    for (ext, free) in [(0.05, true), (0.3, false)] {
        let text = format!(
            "{}{}{}[configuration]\nextension = [{ext:?}, {ext:?}, {ext:?}]\nrotation = [0.0, 0.0, 0.0]\n",
            tube(12.0),
            tube(10.0),
            tube(8.0)
        );
        let f = write(dir.path(), "t.toml", &text);
        let v = json(&["stability", f.to_str().unwrap(), "--json"]);
        assert_eq!(v["snap_free"], Value::Bool(free), "{v}");
        assert!(v["critical_bifurcation_parameter"].is_null());
        assert_eq!(numbers(&v["worst"]["rotation"]).len(), 3);
    }
}
