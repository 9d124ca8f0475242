//! `cannula tube-from-shape`: the measured centreline of a free tube to a `[[tubes]]` table
//! with a `[tubes.profile]` (docs/tube-from-shape.md).

mod common;

use std::path::Path;

use cannula::io::{parse_str, Format};
use cannula::model::{Precurvature, Profile};
use cannula::study::fit::shape_residual;
use cannula::{Configuration, Robot, SolverOptions, Tube};
use common::{cannula, tmp, write};
use nalgebra::{Rotation3, Vector3};

const LENGTH: f64 = 0.2;

/// `n` points along the free shape of a tube whose curvature grows towards the tip and
/// leaves its plane, moved rigidly.
fn points(n: usize) -> Vec<Vector3<f64>> {
    let arc_length: Vec<f64> = (0..=40).map(|k| LENGTH * k as f64 / 40.0).collect();
    let precurvature = arc_length
        .iter()
        .map(|s| Vector3::new(2.0 + 60.0 * s, 4.0 * (20.0 * s).sin(), 0.0))
        .collect();
    let profile = Profile {
        arc_length,
        precurvature,
    };
    let tube = Tube::new(LENGTH, 0.0, 1.0, 0.8).with_precurvature(Precurvature::Profile(profile));
    let robot = Robot::new(vec![tube]).unwrap();
    let config = Configuration::with_base_rotation(vec![LENGTH], vec![0.0]);
    let sol = cannula::solve(&robot, &config, &SolverOptions::default()).unwrap();
    let r = Rotation3::from_euler_angles(0.3, 1.1, -0.6).into_inner();
    (0..n)
        .map(|i| {
            r * sol.position(LENGTH * i as f64 / (n - 1) as f64) + Vector3::new(0.5, 0.1, -0.2)
        })
        .collect()
}

fn csv(points: &[Vector3<f64>]) -> String {
    let mut s = String::from("x,y,z\n");
    for p in points {
        s.push_str(&format!("{:?},{:?},{:?}\n", p.x, p.y, p.z));
    }
    s
}

fn run(file: &Path, out: &Path, extra: &[&str]) -> common::Run {
    let mut args = vec![
        "tube-from-shape".to_string(),
        file.to_str().unwrap().into(),
        "--length".into(),
        format!("{LENGTH}"),
        "--bending-stiffness".into(),
        "0.05".into(),
        "--torsional-stiffness".into(),
        "0.04".into(),
        "-o".into(),
        out.to_str().unwrap().into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    cannula(&args)
}

#[test]
fn the_written_tube_reproduces_the_points() {
    let dir = tmp();
    let pts = points(150);
    let file = write(dir.path(), "tube.csv", &csv(&pts));
    let out = dir.path().join("tube.toml");
    let r = run(&file, &out, &["--name", "scanned"]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "");
    assert!(r.stderr.contains("residual: RMS"), "{}", r.stderr);
    assert!(r.stderr.contains("chosen by generalised cross-validation"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("# Fitted by `cannula tube-from-shape`"),
        "{text}"
    );
    let scenario = parse_str(&text, Format::Toml, "tube.toml").unwrap();
    let tube = &scenario.robot.tubes()[0];
    assert_eq!(tube.name.as_deref(), Some("scanned"));
    assert_eq!(
        (
            tube.length,
            tube.bending_stiffness,
            tube.torsional_stiffness
        ),
        (LENGTH, 0.05, 0.04)
    );
    let Precurvature::Profile(profile) = &tube.precurvature else {
        panic!("not a profile: {:?}", tube.precurvature)
    };
    assert!(profile.precurvature.iter().all(|u| u.z == 0.0));
    // The file, read back, reproduces the points to the fit's accuracy.
    let res = shape_residual(&pts, profile, LENGTH).unwrap();
    assert!(res.max < 1e-6, "max {:e}", res.max);
    // It is an input like any other: `solve` takes it with a configuration.
    let with_config =
        format!("{text}\n[configuration]\nextension = [{LENGTH}]\nrotation = [0.0]\n");
    let solved = common::solve_json(&write(dir.path(), "solve.toml", &with_config), &[]);
    let tip = common::numbers(&solved["tip_position"]);
    let chord = (pts[pts.len() - 1] - pts[0]).norm();
    let reached = Vector3::new(tip[0], tip[1], tip[2]).norm();
    assert!((reached - chord).abs() < 1e-6, "{reached} vs {chord}");
}

#[test]
fn standard_output_takes_the_toml() {
    let dir = tmp();
    let file = write(dir.path(), "tube.csv", &csv(&points(60)));
    let r = run(&file, Path::new("-"), &["--smoothing", "0.01"]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("[tubes.profile]"), "{}", r.stdout);
    assert!(
        r.stderr.contains("smoothing S = 10.0 mm (given)"),
        "{}",
        r.stderr
    );
    parse_str(&r.stdout, Format::Toml, "-").unwrap();
}

/// Runs the command on `text` and checks: exit 1, nothing on stdout, one error line
/// naming the file and containing `parts`, no output file.
fn refused(text: &str, extra: &[&str], parts: &[&str]) {
    let dir = tmp();
    let file = write(dir.path(), "bad.csv", text);
    let out = dir.path().join("out.toml");
    let r = run(&file, &out, extra);
    assert_eq!(r.code, Some(1), "accepted: {}", r.stderr);
    assert_eq!(r.stdout, "");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    for p in parts {
        assert!(r.stderr.contains(p), "{p:?} not in {}", r.stderr);
    }
    assert!(!out.exists());
}

#[test]
fn bad_points_are_refused_naming_the_file_and_the_line() {
    let good = points(30);
    let lines: Vec<String> = csv(&good).lines().map(str::to_owned).collect();
    let with = |f: &dyn Fn(&mut Vec<String>)| {
        let mut l = lines.clone();
        f(&mut l);
        l.join("\n") + "\n"
    };
    refused(
        &with(&|l| l.truncate(4)),
        &[],
        &["bad.csv", "at least 4 points, got 3"],
    );
    refused(
        &with(&|l| l[7] = "0.1,NaN,0.2".into()),
        &[],
        &["bad.csv: line 8: point 7: `y` must be a finite number"],
    );
    refused(
        &with(&|l| l[7] = "0.1,inf,0.2".into()),
        &[],
        &["line 8: point 7: `y` must be a finite number, got inf"],
    );
    refused(
        &with(&|l| l.swap(12, 13)),
        &[],
        &["bad.csv: line 1", "turns by", "in order"],
    );
    refused(
        &with(&|l| l[11] = l[10].clone()),
        &[],
        &["bad.csv: line 12: point 11 repeats point 10"],
    );
    refused(
        &with(&|l| l[5] = "0.1,0.2".into()),
        &[],
        &["bad.csv: line 6: point 5: has 2 fields, expected 3"],
    );
    refused(
        &with(&|l| l[5].push_str(",0.3")),
        &[],
        &["line 6: point 5: has 4 fields, expected 3"],
    );
    refused(
        &with(&|l| l[3] = "0.1,abc,0.2".into()),
        &[],
        &["line 4: point 3: `y` is not a number: `abc`"],
    );
    refused(
        &with(&|l| l[0] = "a,b,c".into()),
        &[],
        &["line 1: the header must be `x,y,z`"],
    );
    refused("", &[], &["bad.csv: the file is empty"]);
    // Points in millimetres.
    let mm: Vec<Vector3<f64>> = good.iter().map(|p| p * 1e3).collect();
    refused(&csv(&mm), &[], &["are the points in metres"]);
    refused(
        &csv(&good),
        &["--smoothing", "-1"],
        &["--smoothing", "got `-1`"],
    );
}

#[test]
fn bad_flags_are_refused() {
    let dir = tmp();
    let file = write(dir.path(), "tube.csv", &csv(&points(30)));
    let out = dir.path().join("out.toml");
    let r = cannula([
        "tube-from-shape",
        file.to_str().unwrap(),
        "--length",
        "0.2",
        "--bending-stiffness",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, Some(1));
    assert!(r.stderr.contains("--torsional-stiffness"), "{}", r.stderr);
    assert!(!out.exists());
    let r = cannula([
        "tube-from-shape",
        file.to_str().unwrap(),
        "--length",
        "-0.2",
        "--bending-stiffness",
        "1",
        "--torsional-stiffness",
        "1",
    ]);
    assert_eq!(r.code, Some(1));
    assert!(
        r.stderr.contains("--length") && r.stderr.contains("positive"),
        "{}",
        r.stderr
    );
    assert_eq!(r.stdout, "");
}
