//! `[loads]` on the command line: `solve` (base force and moment, compliance, Jacobian, the
//! summary's deflection), `ftl` and `plan` under loads, `sweep` over a load component, and
//! bad loads rejected with the key named.

mod common;

use std::ffi::OsStr;

use common::*;
use serde_json::Value;

/// One straight tube (EI = 2, GJ = 1.5) at 0.1 m, with `loads` appended.
fn straight(loads: &str) -> String {
    format!(
        "[[tubes]]\nlength = 0.3\ncurvature = 0.0\nbending_stiffness = 2.0\n\
         torsional_stiffness = 1.5\n\n[configuration]\nextension = [0.1]\nrotation = [0.0]\n\n{loads}"
    )
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap_or_else(|| panic!("not a matrix: {v}"))
        .iter()
        .map(numbers)
        .collect()
}

#[test]
fn solve_reports_base_force_and_moment() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "loaded.toml",
        &straight("[loads]\ntip_force = [0.0, 2e-3, 0.0]\n"),
    );
    let v = solve_json(&f, &[]);
    let tip = numbers(&v["tip_position"]);
    // Small-load cantilever: F L³/3EI (relative correction ~ (F L²/EI)² ≈ 1e-10).
    let expected = 2e-3 * 0.1f64.powi(3) / 6.0;
    assert!((tip[1] - expected).abs() < 1e-6 * expected, "{tip:?}");
    let nb = numbers(&v["base_force"]);
    assert!((nb[1] - 2e-3).abs() < 1e-12 && nb[0].abs() < 1e-12 && nb[2].abs() < 1e-12);
    // m(0) = p(L) × F.
    let mb = numbers(&v["base_moment"]);
    let mx = tip[1] * 0.0 - tip[2] * 2e-3;
    assert!((mb[0] - mx).abs() < 1e-12, "{mb:?} vs {mx}");
    assert!(v.get("tip_compliance").is_none() && v.get("actuation_jacobian").is_none());
    assert!(v["stats"]["load_steps"].is_u64());

    // Without loads: the torsion report, no base force.
    let g = write(dir.path(), "plain.toml", &straight(""));
    let plain = solve_json(&g, &[]);
    assert!(plain.get("base_force").is_none() && plain.get("base_moment").is_none());
}

#[test]
fn compliance_and_jacobian_with_and_without_loads() {
    let dir = tmp();
    let g = write(dir.path(), "plain.toml", &straight(""));
    let v = solve_json(&g, &["--compliance", "--jacobian"]);
    assert!(v.get("base_force").is_none(), "no loads given");
    let c = matrix(&v["tip_compliance"]);
    assert_eq!(c.len(), 6);
    assert!(c.iter().all(|r| r.len() == 6));
    let (l, ei, gj) = (0.1f64, 2.0, 1.5);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-10 * b.abs().max(1e-9);
    assert!(close(c[0][0], l.powi(3) / (3.0 * ei)), "{}", c[0][0]);
    assert!(close(c[1][1], l.powi(3) / (3.0 * ei)));
    assert!(close(c[0][4], l * l / (2.0 * ei)));
    assert!(close(c[3][3], l / ei));
    assert!(close(c[5][5], l / gj));
    let j = matrix(&v["actuation_jacobian"]);
    assert_eq!(j.len(), 6);
    assert!(j.iter().all(|r| r.len() == 2), "6×2N for one tube");
    // Extending a straight tube moves the tip along +z; turning it moves nothing but θz.
    assert!(close(j[2][0], 1.0) && j[0][0].abs() < 1e-12 && j[1][0].abs() < 1e-12);
    assert!(close(j[5][1], 1.0) && j[0][1].abs() < 1e-12);

    // Only what is asked for.
    let f = write(
        dir.path(),
        "loaded.toml",
        &straight("[loads]\ntip_force = [0.0, 0.5, 0.0]\n"),
    );
    let v = solve_json(&f, &["--jacobian"]);
    assert!(v.get("tip_compliance").is_none());
    assert!(v.get("actuation_jacobian").is_some() && v.get("base_force").is_some());
}

#[test]
fn summary_shows_the_load_and_the_deflection() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "loaded.toml",
        &straight("[loads]\ntip_force = [0.0, 2e-3, 0.0]\n"),
    );
    let r = cannula([
        OsStr::new("solve"),
        f.as_os_str(),
        OsStr::new("--compliance"),
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("loaded model"), "{}", r.stdout);
    assert!(r.stdout.contains("tip force"), "{}", r.stdout);
    // F L³/3EI = 3.333e-4 mm along y.
    let line = r
        .stdout
        .lines()
        .find(|l| l.starts_with("tip deflection against the unloaded shape"))
        .unwrap_or_else(|| panic!("no deflection line:\n{}", r.stdout));
    assert!(line.contains("[0.000000, 0.000333, "), "{line}");
    assert!(r
        .stdout
        .contains("base force n(0) = [0.000000, 0.002000, 0.000000] N"));
    assert!(r.stdout.contains("tip compliance"), "{}", r.stdout);
}

#[test]
fn bad_loads_are_rejected_with_the_key_named() {
    let dir = tmp();
    let out = dir.path().join("out.csv");
    let heavy_no_density = straight("[loads]\ngravity = [0.0, -9.81, 0.0]\n");
    for (name, text, parts) in [
        (
            "nan.toml",
            straight("[loads]\ntip_force = [0.0, nan, 0.0]\n"),
            vec!["loads.tip_force[2]", "finite"],
        ),
        (
            "inf.toml",
            straight("[loads]\ntip_moment = [inf, 0.0, 0.0]\n"),
            vec!["loads.tip_moment[1]", "finite"],
        ),
        (
            "length.toml",
            straight("[loads]\ndistributed_force = [0.0, 1.0]\n"),
            vec!["loads.distributed_force", "3 components"],
        ),
        (
            "unknown.toml",
            straight("[loads]\ntip_torque = [0.0, 0.0, 1.0]\n"),
            vec!["tip_torque"],
        ),
        (
            "gravity.toml",
            heavy_no_density,
            vec!["loads.gravity", "density"],
        ),
        (
            "beyond.toml",
            straight("[[loads.point_forces]]\ns = 0.2\nforce = [0.0, 0.1, 0.0]\n"),
            vec!["loads.point_forces[1].s", "beyond the tip"],
        ),
        (
            "zero.toml",
            straight("[[loads.point_forces]]\ns = 0.0\nforce = [0.0, 0.1, 0.0]\n"),
            vec!["loads.point_forces[1].s", "positive"],
        ),
        (
            "pointkey.toml",
            straight("[[loads.point_forces]]\ns = 0.05\nforce = [0.0, 0.1, 0.0]\nat = 1\n"),
            vec!["loads.point_forces[1]", "at"],
        ),
    ] {
        let f = write(dir.path(), name, &text);
        let prefix = format!("{}: ", f.display());
        assert_fails_cleanly("solve", &f, "--csv", &out, &[], &prefix, &parts);
        std::fs::remove_file(&f).unwrap();
    }
}

/// The paper's pair deployed together to 10 cm, aligned (exact FTL without load).
fn aligned_deployment(loads: &str) -> String {
    format!(
        "{TUBES}\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0.0, 0.0]\n\n\
         [deployment]\nsteps = 10\nsamples = 50\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 0.0]\n\n[[deployment.waypoints]]\nt = 1.0\n\
         extension = [0.1, 0.1]\nrotation = [0.0, 0.0]\n\n{loads}"
    )
}

#[test]
fn ftl_under_a_tip_force_loses_exactness() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "dep.toml",
        &aligned_deployment("[loads]\ntip_force = [0.0, 1.0, 0.0]\n"),
    );
    let r = cannula([OsStr::new("ftl"), f.as_os_str(), OsStr::new("--json")]);
    assert!(r.ok, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    let (e, e0) = (
        v["ftl_error"].as_f64().unwrap(),
        v["unloaded_ftl_error"].as_f64().unwrap(),
    );
    assert!(e0 < 1e-9, "exact without load: {e0:e}");
    // About F L_a²(L_b − L_a)/2EI ≈ 1e-5 m for a straight robot of EI = 2 N·m².
    assert!(
        e > 1e-6,
        "a 1 N tip force bends shorter shapes differently: E = {e:e}"
    );
    assert_eq!(v["exact"]["possible"], true, "the unloaded verdict");
    let r = cannula([OsStr::new("ftl"), f.as_os_str()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("under loads (tip force"), "{}", r.stdout);
    assert!(r.stdout.contains("without them E = "), "{}", r.stdout);

    // Without loads, no new key.
    let g = write(dir.path(), "plain.toml", &aligned_deployment(""));
    let r = cannula([OsStr::new("ftl"), g.as_os_str(), OsStr::new("--json")]);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v.get("unloaded_ftl_error").is_none());
}

#[test]
fn plan_under_loads_keeps_them_in_the_planned_file() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "target.toml",
        &format!(
            "{TUBES}\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0.0, 0.0]\n\n\
             [loads]\ntip_force = [0.0, 0.1, 0.0]\n"
        ),
    );
    let out = dir.path().join("planned.toml");
    let r = cannula([
        OsStr::new("plan"),
        f.as_os_str(),
        OsStr::new("-o"),
        out.as_os_str(),
        OsStr::new("--steps"),
        OsStr::new("10"),
        OsStr::new("--samples"),
        OsStr::new("50"),
        OsStr::new("--json"),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v["ftl_error"].as_f64().unwrap() > v["unloaded_ftl_error"].as_f64().unwrap());
    let planned = std::fs::read_to_string(&out).unwrap();
    assert!(
        planned.contains("[loads]\ntip_force = [0.0, 0.1, 0.0]"),
        "{planned}"
    );
    // The planned file runs under `ftl` with the same loads and the same E.
    let r = cannula([OsStr::new("ftl"), out.as_os_str(), OsStr::new("--json")]);
    assert!(r.ok, "{}", r.stderr);
    let w: Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(w["ftl_error"], v["ftl_error"]);
}

#[test]
fn sweep_over_a_tip_force_component() {
    let dir = tmp();
    let f = write(dir.path(), "plain.toml", &straight(""));
    let out = dir.path().join("sweep");
    let r = cannula([
        OsStr::new("sweep"),
        f.as_os_str(),
        OsStr::new("--param"),
        OsStr::new("loads.tip_force[2]"),
        OsStr::new("--from"),
        OsStr::new("0"),
        OsStr::new("--to"),
        OsStr::new("0.004"),
        OsStr::new("--count"),
        OsStr::new("3"),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for row in &rows {
        let expected = row[0] * 0.1f64.powi(3) / 6.0;
        assert!(
            (row[2] - expected).abs() <= 1e-6 * expected.abs() + 1e-18,
            "F = {}: y = {} vs F L³/3EI = {expected}",
            row[0],
            row[2]
        );
    }
}

/// A straight tube under a dead axial compression: stable below Euler's load, flagged
/// UNSTABLE (with a warning) above it, in the summary and in `--json`'s `stability`.
#[test]
fn solve_judges_buckling_under_a_tip_load() {
    let dir = tmp();
    // EI = 2 over 0.1 m: P_cr = π²EI/(4L²) ≈ 493.5 N.
    for (force, stable) in [(400.0, true), (600.0, false)] {
        let f = write(
            dir.path(),
            "buckle.toml",
            &straight(&format!("[loads]\ntip_force = [0.0, 0.0, -{force}]\n")),
        );
        let v = solve_json(&f, &[]);
        assert_eq!(
            v["stability"]["stable"], stable,
            "{force} N: {}",
            v["stability"]
        );
        let r = cannula([OsStr::new("solve"), f.as_os_str()]);
        assert!(r.ok, "{}", r.stderr);
        let line = r
            .stdout
            .lines()
            .find(|l| l.starts_with("stability:"))
            .unwrap();
        if stable {
            assert!(line.contains("stable (Jacobi test"), "{line}");
            assert!(r.stderr.is_empty(), "{}", r.stderr);
        } else {
            assert!(line.contains("UNSTABLE (1 conjugate point"), "{line}");
            assert!(r.stderr.contains("warning:"), "{}", r.stderr);
        }
    }
}
