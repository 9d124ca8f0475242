//! `cannula sweep` over paths into segments, profiles and keys (docs/sweep.md).

mod common;

use std::path::PathBuf;

use common::{cannula, tmp};

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

#[test]
fn a_key_angle_sweep_takes_degrees_and_stays_exact() {
    let dir = tmp();
    let out = dir.path().join("sw");
    let r = cannula([
        "sweep".as_ref(),
        example("keyed-three.toml").as_os_str(),
        "--param".as_ref(),
        "tubes[2].key_angle".as_ref(),
        "--from".as_ref(),
        "0".as_ref(),
        "--to".as_ref(),
        "180".as_ref(),
        "--count".as_ref(),
        "4".as_ref(),
        "--degrees".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
        "--quiet".as_ref(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("value_deg,ftl_error"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert_eq!(
        rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        [0.0, 60.0, 120.0, 180.0]
    );
    // Keyed tubes follow the leader exactly at every key angle.
    assert!(rows.iter().all(|r| r.1 <= 1e-9), "{rows:?}");
}

#[test]
fn shape_paths_that_do_not_fit_are_refused() {
    let dir = tmp();
    let out = dir.path().join("sw");
    let run = |param: &str, extra: &[&str]| {
        let mut args: Vec<String> = vec![
            "sweep".into(),
            example("keyed-three.toml").to_str().unwrap().into(),
            "--param".into(),
            param.into(),
            "--from".into(),
            "0".into(),
            "--to".into(),
            "1".into(),
            "--count".into(),
            "2".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        cannula(&args)
    };
    let r = run("tubes[3].key_angle", &[]);
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("tubes[3] is not keyed"), "{}", r.stderr);
    let r = run("tubes[1].segments[1].length", &["--degrees"]);
    assert_eq!(r.code, Some(1));
    assert!(
        r.stderr.contains("is not an angle (its unit is m)"),
        "{}",
        r.stderr
    );
    let r = run("tubes[1].segments[1].length", &[]);
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("not `segments`"), "{}", r.stderr);
    assert_eq!(r.stdout, "");
    assert!(!out.exists());
}
