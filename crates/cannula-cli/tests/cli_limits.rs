//! Issue 8 through the command line: repro inputs (crates/cannula/tests/data/repro), the
//! bounds of docs/limits.md, `worst: null`, and `--help` pointing to docs/.

mod common;

use std::path::PathBuf;

use common::{assert_fails_cleanly, cannula, tmp};
use serde_json::Value;

fn repro(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../cannula/tests/data/repro")
        .join(name)
}

fn ftl_json(f: &std::path::Path) -> Value {
    let r = cannula(["ftl".as_ref(), f.as_os_str(), "--json".as_ref()]);
    assert!(r.ok, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

#[test]
fn a_tube_coming_out_behind_the_tip_is_not_exact() {
    let v = ftl_json(&repro("ftl_exact_verdict_wrong.toml"));
    assert_eq!(v["exact"]["possible"], Value::Bool(false), "{}", v["exact"]);
    let reason = v["exact"]["reason"].as_str().unwrap();
    assert!(
        reason.contains("tube 2 (\"outer_curved\") comes out at s = 0"),
        "{reason}"
    );
    assert!(v["ftl_error"].as_f64().unwrap() > 4e-4);
}

#[test]
fn a_stop_between_steps_is_exact() {
    let v = ftl_json(&repro("ftl_stop_between_steps.toml"));
    assert_eq!(v["exact"]["possible"], Value::Bool(true), "{}", v["exact"]);
    assert!(v["ftl_error"].as_f64().unwrap() <= 1e-9);
}

#[test]
fn worst_is_null_when_no_two_shapes_have_length() {
    let v = ftl_json(&repro("ftl_worst_null_all_retracted.toml"));
    assert_eq!(v["worst"], Value::Null);
    assert_eq!(v["ftl_error"].as_f64(), Some(0.0));
}

#[test]
fn extreme_inputs_fail_fast_naming_the_key() {
    let dir = tmp();
    let out = dir.path().join("out.csv");
    assert_fails_cleanly(
        "solve",
        &repro("extreme_curvature.toml"),
        "--csv",
        &out,
        &[],
        "",
        &[
            "extreme_curvature.toml: tubes[1].curvature: ",
            "turns",
            "docs/limits.md",
        ],
    );
    let csv = dir.path().join("csv");
    for (file, key) in [
        ("huge_steps.toml", "deployment.steps: 1000000000 is more than the maximum of 100000 steps (it would need about 512.000 GB"),
        ("float_for_integer.toml", "deployment.samples: must be a positive integer, got 2.0"),
    ] {
        assert_fails_cleanly("ftl", &repro(file), "--csv", &csv, &[], "", &[key]);
    }
}

#[test]
fn huge_steps_fail_cleanly_under_a_4_gib_memory_limit() {
    let cmd = format!(
        "ulimit -v 4194304; exec '{}' ftl '{}'",
        env!("CARGO_BIN_EXE_cannula"),
        repro("huge_steps.toml").display()
    );
    let out = std::process::Command::new("sh")
        .args(["-c", &cmd])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("error: ") && err.contains("deployment.steps"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn points_past_the_maximum_are_refused_with_the_memory() {
    let dir = tmp();
    let out = dir.path().join("out.csv");
    let f = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper-pair.toml");
    assert_fails_cleanly(
        "solve",
        &f,
        "--csv",
        &out,
        &["--points", "200000000"],
        "--points: 200000000 is more than the maximum of 10000000 points (it would need about 20.800 GB",
        &[],
    );
}

#[test]
fn help_points_to_the_docs_not_to_conventions() {
    for cmd in ["solve", "ftl", "plan", "sweep", "reproduce"] {
        let r = cannula([cmd, "--help"]);
        assert!(r.ok, "{}", r.stderr);
        assert!(
            !r.stdout.contains("CONVENTIONS"),
            "{cmd} --help:\n{}",
            r.stdout
        );
    }
    let r = cannula(["solve", "--help"]);
    assert!(r.stdout.contains("docs/json-output.md"), "{}", r.stdout);
}
