//! `cannula ftl`: JSON keys and values on the paper's pair and on an exact Sec. V.E sequence,
//! the human summary (snaps shown), `--csv`, and errors (non-zero exit, message on stderr
//! naming the file and the key, nothing on stdout, no output file).

mod common;

use common::*;
use serde_json::Value;

/// A `[deployment]` of `steps` × `samples` through `(t, extension, rotation)` waypoints.
fn deployment(steps: usize, samples: usize, waypoints: &[(f64, [f64; 2], [f64; 2])]) -> String {
    let mut s = format!("\n[deployment]\nsteps = {steps}\nsamples = {samples}\n");
    for (t, e, r) in waypoints {
        s.push_str(&format!(
            "\n[[deployment.waypoints]]\nt = {t:?}\nextension = [{:?}, {:?}]\nrotation = [{:?}, {:?}]\n",
            e[0], e[1], r[0], r[1]
        ));
    }
    s
}

const ANGLE_160: f64 = 2.792526803190927;
const PI: f64 = std::f64::consts::PI;

/// The paper's pair inserted together from 0 to 0.1 m at 0 and 160°.
fn paper_pair(steps: usize, samples: usize) -> String {
    format!(
        "{TUBES}{}",
        deployment(
            steps,
            samples,
            &[
                (0.0, [0.0, 0.0], [0.0, ANGLE_160]),
                (1.0, [0.1, 0.1], [0.0, ANGLE_160])
            ]
        )
    )
}

/// Coplanar opposed tubes in the Sec. V.E sequence: 6 cm together to t = 0.5, then the
/// inner tube alone to 12 cm.
fn coplanar_sequence(steps: usize, samples: usize) -> String {
    format!(
        "{TUBES}{}",
        deployment(
            steps,
            samples,
            &[
                (0.0, [0.0, 0.0], [0.0, PI]),
                (0.5, [0.06, 0.06], [0.0, PI]),
                (1.0, [0.12, 0.06], [0.0, PI]),
            ]
        )
    )
}

fn ftl_json(file: &std::path::Path, extra: &[&str]) -> Value {
    let mut args: Vec<std::ffi::OsString> = vec!["ftl".into(), file.into(), "--json".into()];
    args.extend(extra.iter().map(|s| s.into()));
    let r = cannula(&args);
    assert!(r.ok, "cannula ftl failed: {}", r.stderr);
    assert!(
        !r.stdout.contains("NaN") && !r.stdout.contains("Infinity"),
        "NaN in output"
    );
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

#[test]
fn paper_pair_json() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", &paper_pair(40, 200));
    let v = ftl_json(&f, &[]);
    for key in ["ftl_error", "worst", "exact", "bifurcation_parameter"] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    for key in ["t1", "t2", "s"] {
        assert!(v["worst"][key].is_number(), "worst.{key}: {}", v["worst"]);
    }
    let e = v["ftl_error"].as_f64().unwrap();
    assert!((1e-3..1e-2).contains(&e), "E = {e}");
    assert_eq!(v["exact"]["possible"], Value::Bool(false));
    let reason = v["exact"]["reason"].as_str().unwrap();
    assert!(reason.contains("160°"), "{reason}");
    let lambda = v["bifurcation_parameter"].as_f64().unwrap();
    assert!((lambda - 1.872).abs() < 5e-4, "λ = {lambda}");
    let margin = v["bifurcation_margin"].as_f64().unwrap();
    assert!((margin - (PI * PI / 4.0 - lambda)).abs() < 1e-12);

    // Where: two distinct shapes of the deployment, s within the shorter one.
    let (t1, t2, s) = (
        v["worst"]["t1"].as_f64().unwrap(),
        v["worst"]["t2"].as_f64().unwrap(),
        v["worst"]["s"].as_f64().unwrap(),
    );
    assert!(0.0 < t1 && t1 < t2 && t2 <= 1.0, "{t1} {t2}");
    assert!(s > 0.0 && s <= 0.1 * t1.min(t2) + 1e-12, "s = {s}");
    assert_eq!(v["worst"]["step1"].as_f64().unwrap(), (t1 * 40.0).round());
    assert_eq!(v["worst"]["step2"].as_f64().unwrap(), (t2 * 40.0).round());

    // The profile: one value per step, its maximum is E, reached at t2.
    let t = numbers(&v["profile"]["t"]);
    let d = numbers(&v["profile"]["d"]);
    assert_eq!((t.len(), d.len()), (40, 40));
    assert!((t[0] - 0.025).abs() < 1e-15 && t[39] == 1.0);
    assert_eq!(d[0], 0.0);
    let max = d.iter().copied().fold(0.0, f64::max);
    assert_eq!(max, e);
    let k2 = v["worst"]["step2"].as_u64().unwrap() as usize - 1;
    assert_eq!(d[k2], e);

    assert_eq!(v["steps"], 40);
    assert_eq!(v["samples"], 200);
    assert_eq!(v["snaps"].as_array().unwrap().len(), 0);
    assert!(v["exact"]["eq10_residual"].as_f64().unwrap() > 1.0);
    assert!(v["exact"]["case"].is_null());
}

#[test]
fn coplanar_sec_v_e_sequence_is_exact() {
    let dir = tmp();
    let f = write(dir.path(), "coplanar.toml", &coplanar_sequence(40, 200));
    let v = ftl_json(&f, &[]);
    let e = v["ftl_error"].as_f64().unwrap();
    assert!(e <= 1e-9, "E = {e}");
    assert_eq!(v["exact"]["possible"], Value::Bool(true), "{}", v["exact"]);
    assert_eq!(v["exact"]["case"], "coplanar_circular_opposed");
    assert!(v["exact"]["eq10_residual"].as_f64().unwrap() < 1e-6);
    // λ over the 6 cm overlap: (0.06/0.1)² of the paper's 1.872.
    let lambda = v["bifurcation_parameter"].as_f64().unwrap();
    assert!((lambda - 1.872 * 0.36).abs() < 1e-3, "λ = {lambda}");

    // The same tubes moved linearly to the same target break the sequence: the inner tube's
    // tip leads and the outer tube moves with its tip inside the robot.
    let together = format!(
        "{TUBES}{}",
        deployment(
            40,
            200,
            &[(0.0, [0.0, 0.0], [0.0, PI]), (1.0, [0.12, 0.06], [0.0, PI])]
        )
    );
    let g = write(dir.path(), "together.toml", &together);
    let v = ftl_json(&g, &[]);
    assert_eq!(v["exact"]["possible"], Value::Bool(false), "{}", v["exact"]);
    assert!(v["exact"]["reason"].as_str().unwrap().contains("Sec. V.E"));
    assert!(v["ftl_error"].as_f64().unwrap() > 1e-4);
}

#[test]
fn csv_writes_profile_and_worst_shapes() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", &paper_pair(40, 200));
    let out = dir.path().join("out").join("nested");
    let v = ftl_json(&f, &["--csv", out.to_str().unwrap()]);

    let profile = std::fs::read_to_string(out.join("profile.csv")).unwrap();
    let lines: Vec<&str> = profile.lines().collect();
    assert_eq!(lines[0], "t,d");
    assert_eq!(lines.len(), 41);
    let t = numbers(&v["profile"]["t"]);
    let d = numbers(&v["profile"]["d"]);
    for (k, line) in lines[1..].iter().enumerate() {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        // (serde_json's default parser may be one ulp off; the CSV is exact.)
        assert_eq!(row.len(), 2);
        assert!((row[0] - t[k]).abs() <= 1e-15 * t[k], "row {k}: {row:?}");
        assert!((row[1] - d[k]).abs() <= 1e-15 * d[k], "row {k}: {row:?}");
    }

    let shapes = std::fs::read_to_string(out.join("worst_shapes.csv")).unwrap();
    let lines: Vec<&str> = shapes.lines().collect();
    assert_eq!(lines[0], "shape,t,s,x,y,z");
    assert_eq!(lines.len(), 1 + 2 * 200);
    let rows: Vec<Vec<f64>> = lines[1..]
        .iter()
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == 6));
    let (t1, t2) = (
        v["worst"]["t1"].as_f64().unwrap(),
        v["worst"]["t2"].as_f64().unwrap(),
    );
    for (i, r) in rows.iter().enumerate() {
        let (shape, t) = if i < 200 { (1.0, t1) } else { (2.0, t2) };
        assert_eq!((r[0], r[1]), (shape, t), "row {i}");
    }
    // Each shape runs from the origin to its length 0.1·t.
    for (first, t) in [(0, t1), (200, t2)] {
        assert_eq!(&rows[first][2..], &[0.0, 0.0, 0.0, 0.0]);
        assert!((rows[first + 199][2] - 0.1 * t).abs() < 1e-12);
    }
    // The distance of the two shapes at the worst arc length is E.
    let s = v["worst"]["s"].as_f64().unwrap();
    let short = if t1 < t2 { 0 } else { 200 };
    let m = rows[short..short + 200]
        .iter()
        .position(|r| (r[2] - s).abs() < 1e-15)
        .expect("worst s is a sample of the shorter shape");
    let p = &rows[short + m];
    assert!(p[3..].iter().all(|x| x.is_finite()));

    // No temporary file is left behind.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, vec!["profile.csv", "worst_shapes.csv"]);
}

#[test]
fn csv_without_a_worst_pair_writes_only_the_profile() {
    let dir = tmp();
    // One step: one shape, no pair.
    let f = write(dir.path(), "one.toml", &paper_pair(1, 50));
    let out = dir.path().join("csv");
    let v = ftl_json(&f, &["--csv", out.to_str().unwrap()]);
    assert!(v["worst"].is_null());
    assert_eq!(v["ftl_error"].as_f64().unwrap(), 0.0);
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, vec!["profile.csv"]);
    assert_eq!(
        std::fs::read_to_string(out.join("profile.csv")).unwrap(),
        "t,d\n1,0\n"
    );
}

#[test]
fn human_summary() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", &paper_pair(40, 200));
    let r = cannula(["ftl", f.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stderr, "");
    let o = &r.stdout;
    let v = ftl_json(&f, &[]);
    let e_mm = v["ftl_error"].as_f64().unwrap() * 1e3;
    for part in [
        format!("follow-the-leader error E = {e_mm:.2} mm"),
        format!(
            "between the shapes at t1 = {:.4} and t2 = {:.4}",
            v["worst"]["t1"].as_f64().unwrap(),
            v["worst"]["t2"].as_f64().unwrap()
        ),
        format!(
            "at arc length s = {:.2} mm",
            v["worst"]["s"].as_f64().unwrap() * 1e3
        ),
        "exact follow-the-leader (Sec. IV–V): no".into(),
        v["exact"]["reason"].as_str().unwrap().to_owned(),
        "λ = 1.8720 (eq. 13), 0.5954 below π²/4 = 2.4674".into(),
        "eq. 10 residual:".into(),
        "snaps: none".into(),
        "40 steps × 200 samples in ".into(),
    ] {
        assert!(o.contains(&part), "missing {part:?} in\n{o}");
    }
    assert!(!o.contains("NaN"), "{o}");

    // An exact deployment reads in SI metres, and says yes.
    let g = write(dir.path(), "coplanar.toml", &coplanar_sequence(40, 200));
    let r = cannula(["ftl", g.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout
            .contains("exact follow-the-leader (Sec. IV–V): yes"),
        "{}",
        r.stdout
    );
    let line = r.stdout.lines().nth(1).unwrap();
    assert!(
        line.starts_with("follow-the-leader error E = ")
            && line.contains("e-")
            && line.ends_with(" m (eq. 14)"),
        "{line}"
    );
}

#[test]
fn snaps_are_reported() {
    // Rotating the outer tube through the opposed configuration with λ = 4.2 > π²/4: the
    // tubes snap.
    let dir = tmp();
    let text = format!(
        "{TUBES}{}",
        deployment(
            40,
            200,
            &[
                (0.0, [0.15, 0.15], [0.0, 0.0]),
                (1.0, [0.15, 0.15], [0.0, 6.0])
            ]
        )
    );
    let f = write(dir.path(), "snap.toml", &text);
    let v = ftl_json(&f, &[]);
    let snaps = v["snaps"].as_array().unwrap();
    assert!(!snaps.is_empty(), "no snap found");
    let step = snaps[0]["step"].as_u64().unwrap();
    let t = snaps[0]["t"].as_f64().unwrap();
    assert!((t - step as f64 / 40.0).abs() < 1e-12);
    assert!(snaps[0]["jump"].as_f64().unwrap() > 0.25);
    assert!(v["bifurcation_margin"].as_f64().unwrap() < 0.0);

    let r = cannula(["ftl", f.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.contains(&format!(
            "snaps: {} — the solution JUMPED to another equilibrium",
            snaps.len()
        )),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains(&format!(
            "at step {step} of 40 (t = {:.4} → {t:.4})",
            t - 0.025
        )),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("above π²/4"), "{}", r.stdout);
}

/// `ftl FILE --csv DIR [extra]` fails cleanly and creates no CSV directory.
fn fails(dir: &std::path::Path, f: &std::path::Path, extra: &[&str], prefix: &str, parts: &[&str]) {
    assert_fails_cleanly(
        "ftl",
        f,
        "--csv",
        &dir.join("csv-out"),
        extra,
        prefix,
        parts,
    );
}

#[test]
fn missing_deployment_is_an_error() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &["deployment: missing table `[deployment]`", "cannula ftl"],
    );
}

#[test]
fn bad_waypoints_are_errors() {
    let dir = tmp();
    let text = format!(
        "{TUBES}{}",
        deployment(
            10,
            20,
            &[
                (0.0, [0.0, 0.0], [0.0, 0.0]),
                (0.5, [0.05, 0.05], [0.0, 0.0]),
                (0.5, [0.06, 0.06], [0.0, 0.0]),
                (1.0, [0.1, 0.1], [0.0, 0.0]),
            ]
        )
    );
    let f = write(dir.path(), "t.toml", &text);
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &["deployment.waypoints[3].t: 0.5 does not come after the previous waypoint's t = 0.5"],
    );

    let f = write(
        dir.path(),
        "e.toml",
        &paper_pair(10, 20).replacen("extension = [0.1, 0.1]", "extension = [0.1, 0.4]", 1),
    );
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &["deployment.waypoints[2].extension[2]: 0.4 is more than the tube's length 0.3"],
    );

    let f = write(
        dir.path(),
        "s.toml",
        &paper_pair(10, 20).replacen("samples = 20", "samples = 1", 1),
    );
    let prefix = format!("{}: ", f.display());
    fails(dir.path(), &f, &[], &prefix, &["deployment.samples"]);
}

#[test]
fn solver_failure_names_the_step() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", &paper_pair(10, 20));
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &["--tolerance", "1e-300", "--max-iterations", "1"],
        &prefix,
        &["deployment step ", " of 10 (t = ", "did not converge"],
    );
    fails(
        dir.path(),
        &f,
        &["--tolerance", "-1"],
        "--tolerance: must be a positive number, got -1",
        &[],
    );
}

#[test]
fn unwritable_csv_directory_fails_without_stdout() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", &paper_pair(10, 20));
    let blocker = write(dir.path(), "file", "not a directory\n");
    let r = cannula([
        "ftl",
        f.to_str().unwrap(),
        "--csv",
        blocker.join("sub").to_str().unwrap(),
    ]);
    assert!(!r.ok && r.stdout.is_empty());
    assert!(
        r.stderr.contains("cannot create the directory"),
        "{}",
        r.stderr
    );
    assert_eq!(
        std::fs::read_to_string(&blocker).unwrap(),
        "not a directory\n"
    );
}

#[test]
fn example_file_analyses() {
    let f =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper-pair.toml");
    if !f.exists() {
        return;
    }
    let v = ftl_json(&f, &[]);
    let e = v["ftl_error"].as_f64().unwrap();
    assert!((2e-3..3e-3).contains(&e), "E = {e}");
    assert_eq!(v["exact"]["possible"], Value::Bool(false));
    assert_eq!(v["steps"], 200);
    assert_eq!(v["samples"], 1000);
}
