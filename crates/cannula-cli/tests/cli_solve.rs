//! `cannula solve`: JSON keys and shapes, the closed-form single tube, `--points`, `--csv`,
//! and errors (non-zero exit, message on stderr, nothing on stdout, no output file).

mod common;

use common::*;
use serde_json::Value;

#[test]
fn json_has_the_stable_keys_and_shapes() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let v = solve_json(&f, &[]);
    for key in ["tip_position", "tip_rotation", "base_twist", "backbone"] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    let tip = numbers(&v["tip_position"]);
    assert_eq!(tip.len(), 3);
    let rot: Vec<Vec<f64>> = v["tip_rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    assert_eq!(rot.len(), 3);
    assert!(rot.iter().all(|r| r.len() == 3));
    // Orthonormal rows.
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| rot[i][k] * rot[j][k]).sum();
            assert!(
                (dot - f64::from(u8::from(i == j))).abs() < 1e-9,
                "R R^T [{i}][{j}] = {dot}"
            );
        }
    }
    let twist = numbers(&v["base_twist"]);
    assert_eq!(twist.len(), 2);
    // Two identical tubes: equal and opposite twist at the base.
    assert!(
        twist[0] > 1.0 && (twist[0] + twist[1]).abs() < 1e-8,
        "{twist:?}"
    );

    let s = numbers(&v["backbone"]["s"]);
    let pos = v["backbone"]["position"].as_array().unwrap();
    assert_eq!(s.len(), 100);
    assert_eq!(pos.len(), 100);
    assert_eq!(s[0], 0.0);
    assert!((s[99] - 0.1).abs() < 1e-15);
    for k in 1..100 {
        assert!(
            (s[k] - s[k - 1] - 0.1 / 99.0).abs() < 1e-12,
            "not evenly spaced at {k}"
        );
    }
    let p: Vec<Vec<f64>> = pos.iter().map(numbers).collect();
    assert!(p.iter().all(|x| x.len() == 3));
    assert!(p[0].iter().all(|x| x.abs() < 1e-15), "p(0) = {:?}", p[0]);
    for i in 0..3 {
        assert!(
            (p[99][i] - tip[i]).abs() < 1e-12,
            "last point is not the tip"
        );
    }
    assert!((v["length"].as_f64().unwrap() - 0.1).abs() < 1e-15);
    assert!(v["stats"]["iterations"].as_u64().is_some());
    assert!(v["stats"]["residual"].as_f64().unwrap() <= 1e-11);
}

#[test]
fn single_tube_matches_the_closed_form() {
    let dir = tmp();
    for (i, &(k, l, theta)) in [
        (12.0, 0.1, 0.7),
        (12.0, 0.1, 0.0),
        (5.0, 0.25, -2.0),
        (30.0, 0.2, 3.0),
        (0.5, 0.3, 1.2),
    ]
    .iter()
    .enumerate()
    {
        let f = write(
            dir.path(),
            &format!("one{i}.toml"),
            &single_tube(k, l, theta),
        );
        let v = solve_json(&f, &[]);
        let tip = numbers(&v["tip_position"]);
        let c = (1.0 - (k * l).cos()) / k;
        let want = [c * theta.sin(), -c * theta.cos(), (k * l).sin() / k];
        for j in 0..3 {
            assert!(
                (tip[j] - want[j]).abs() < 1e-9,
                "κ = {k}, L = {l}, θ = {theta}: tip {tip:?}, expected {want:?}"
            );
        }
        // The tip tangent is the third column of the tip rotation.
        let rot: Vec<Vec<f64>> = v["tip_rotation"]
            .as_array()
            .unwrap()
            .iter()
            .map(numbers)
            .collect();
        let t = [rot[0][2], rot[1][2], rot[2][2]];
        let want_t = [
            (k * l).sin() * theta.sin(),
            -(k * l).sin() * theta.cos(),
            (k * l).cos(),
        ];
        for j in 0..3 {
            assert!(
                (t[j] - want_t[j]).abs() < 1e-9,
                "tangent {t:?}, expected {want_t:?}"
            );
        }
        // One untwisted circular tube.
        assert!(numbers(&v["base_twist"])[0].abs() < 1e-9);
    }
}

#[test]
fn retracted_tube_has_null_base_twist() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "r.toml",
        &PAIR.replace("extension = [0.10, 0.10]", "extension = [0.10, -0.05]"),
    );
    let v = solve_json(&f, &[]);
    let bt = v["base_twist"].as_array().unwrap();
    assert_eq!(bt.len(), 2);
    assert!(bt[0].is_number());
    assert!(bt[1].is_null());
}

#[test]
fn fully_retracted_robot_has_zero_length() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "r.toml",
        &PAIR.replace("extension = [0.10, 0.10]", "extension = [0.0, -0.05]"),
    );
    let v = solve_json(&f, &["--points", "5"]);
    assert_eq!(numbers(&v["tip_position"]), vec![0.0, 0.0, 0.0]);
    assert_eq!(numbers(&v["backbone"]["s"]), vec![0.0; 5]);
}

#[test]
fn points_are_respected() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    for n in [2usize, 7, 1000] {
        let v = solve_json(&f, &["--points", &n.to_string()]);
        let s = numbers(&v["backbone"]["s"]);
        assert_eq!(s.len(), n);
        assert_eq!(v["backbone"]["position"].as_array().unwrap().len(), n);
        assert_eq!(s[0], 0.0);
        assert!((s[n - 1] - 0.1).abs() < 1e-15);
    }
    for bad in ["1", "0"] {
        let r = cannula(["solve", f.to_str().unwrap(), "--json", "--points", bad]);
        assert!(!r.ok);
        assert_eq!(r.stdout, "");
        assert!(
            r.stderr.contains("--points: must be at least 2"),
            "{}",
            r.stderr
        );
    }
    let r = cannula(["solve", f.to_str().unwrap(), "--points", "many"]);
    assert!(
        !r.ok && r.stdout.is_empty() && r.stderr.contains("--points"),
        "{}",
        r.stderr
    );
}

#[test]
fn csv_is_written_with_header_and_rows() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("backbone.csv");
    let v = solve_json(&f, &["--points", "25", "--csv", out.to_str().unwrap()]);
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "s,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33");
    assert_eq!(lines.len(), 26);
    let rows: Vec<Vec<f64>> = lines[1..]
        .iter()
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == 13));
    assert_eq!(rows[0][0], 0.0);
    // The rows are the JSON backbone; the last frame is the tip rotation.
    let s = numbers(&v["backbone"]["s"]);
    let tip = numbers(&v["tip_position"]);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], s[k]);
    }
    let last = &rows[24];
    for i in 0..3 {
        assert!((last[1 + i] - tip[i]).abs() < 1e-12);
    }
    let rot: Vec<Vec<f64>> = v["tip_rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (last[4 + 3 * i + j] - rot[i][j]).abs() < 1e-12,
                "R[{i}][{j}]"
            );
        }
    }
    // Every frame is a rotation.
    for r in &rows {
        let m = |i: usize, j: usize| r[4 + 3 * i + j];
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| m(i, k) * m(j, k)).sum();
                assert!((dot - f64::from(u8::from(i == j))).abs() < 1e-9);
            }
        }
    }
    // No temporary file is left next to it.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, vec!["backbone.csv", "pair.toml"]);
}

#[test]
fn csv_defaults_to_100_points_and_works_with_the_summary() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("b.csv");
    let r = cannula(["solve", f.to_str().unwrap(), "--csv", out.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 101);
    assert!(r.stdout.contains("tip position (mm):"), "{}", r.stdout);
}

#[test]
fn human_summary() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let r = cannula(["solve", f.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stderr, "");
    let o = &r.stdout;
    for part in [
        "2 tubes, robot length 100.000000 mm",
        "tip position (mm):",
        "tip direction:",
        "base twist u_z(0) (rad/m):",
        "tube 1 (inner):",
        "tube 2 (outer):",
        "Newton iteration",
        "residual",
        "RK steps",
        " ms",
    ] {
        assert!(o.contains(part), "missing {part:?} in\n{o}");
    }
    assert!(!o.contains("NaN") && !o.contains("-0.000000 "), "{o}");
    // The tip position in mm matches the JSON one.
    let v = solve_json(&f, &[]);
    let x_mm = numbers(&v["tip_position"])[0] * 1e3;
    assert!(o.contains(&format!("x = {x_mm:.6}")), "{o}");

    let retracted = write(
        dir.path(),
        "r.toml",
        &PAIR.replace("extension = [0.10, 0.10]", "extension = [0.10, 0.0]"),
    );
    let r = cannula(["solve", retracted.to_str().unwrap()]);
    assert!(r.ok);
    assert!(r.stdout.contains("not present at s = 0"), "{}", r.stdout);
}

#[test]
fn json_input_file_solves_like_toml() {
    let dir = tmp();
    let json = r#"{
  "tubes": [
    {"name": "inner", "length": 0.3, "curvature": 12, "bending_stiffness": 1, "torsional_stiffness": 0.7692307692307692},
    {"name": "outer", "length": 0.3, "curvature": 12, "bending_stiffness": 1, "torsional_stiffness": 0.7692307692307692}
  ],
  "configuration": {"extension": [0.1, 0.1], "rotation": [0, 2.792526803190927]}
}"#;
    let j = solve_json(&write(dir.path(), "pair.json", json), &[]);
    let t = solve_json(&write(dir.path(), "pair.toml", PAIR), &[]);
    assert_eq!(j["tip_position"], t["tip_position"]);
}

#[test]
fn tolerance_option() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let v = solve_json(&f, &["--tolerance", "1e-6"]);
    assert!(v["stats"]["residual"].as_f64().unwrap() <= 1e-6);
    for bad in ["0", "-1", "inf", "nan"] {
        let r = cannula(["solve", f.to_str().unwrap(), "--tolerance", bad]);
        assert!(!r.ok && r.stdout.is_empty(), "{bad}");
        assert!(
            r.stderr
                .starts_with("error: --tolerance: must be a positive number, got "),
            "{}",
            r.stderr
        );
    }
}

/// Runs `solve` on a bad file and checks: non-zero exit, empty stdout, `error: <file>: ...`
/// on stderr containing each of `parts`, and no CSV file written.
fn fails(name: &str, text: &str, parts: &[&str]) {
    let dir = tmp();
    let f = write(dir.path(), name, text);
    let csv = dir.path().join("out.csv");
    for json in [false, true] {
        let mut args = vec![
            "solve".to_owned(),
            f.to_str().unwrap().to_owned(),
            "--csv".into(),
        ];
        args.push(csv.to_str().unwrap().to_owned());
        if json {
            args.push("--json".into());
        }
        let r = cannula(&args);
        assert!(!r.ok, "{name}: accepted\n{}", r.stdout);
        assert_eq!(r.code, Some(1), "{name}: exit status");
        assert_eq!(r.stdout, "", "{name}: something on stdout");
        let prefix = format!("error: {}: ", f.display());
        assert!(r.stderr.starts_with(&prefix), "{name}: {}", r.stderr);
        assert_eq!(
            r.stderr.lines().count(),
            1,
            "{name}: one line: {}",
            r.stderr
        );
        for p in parts {
            assert!(r.stderr.contains(p), "{name}: {p:?} not in {}", r.stderr);
        }
        assert!(!csv.exists(), "{name}: CSV written");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "{name}: stray files"
        );
    }
}

#[test]
fn bad_inputs_fail_cleanly() {
    fails(
        "syntax.toml",
        &PAIR.replacen("curvature = 12.0", "curvature = = 12.0", 1),
        &["line 5, column 13: TOML syntax error: "],
    );
    fails(
        "syntax.json",
        "{\n  \"tubes\": [\n    {\"length\": 0.3,, \"curvature\": 1}\n  ]\n}\n",
        &["line 3, column 20: JSON syntax error: "],
    );
    fails(
        "unknown.toml",
        &PAIR.replacen("curvature = 12.0", "curvatur = 12.0", 1),
        &["tubes[1]: unknown key `curvatur` (known keys: name, length,"],
    );
    fails(
        "missing.toml",
        &PAIR.replacen("length = 0.30\n", "", 2),
        &["tubes[1]: missing key `length`"],
    );
    fails(
        "both.toml",
        &format!("{PAIR}actuator_rotation = [0, 0]\n"),
        &["configuration: give exactly one of `rotation` and `actuator_rotation`"],
    );
    fails(
        "neither.toml",
        &PAIR.replacen("rotation = [0.0, 2.792526803190927]\n", "", 1),
        &["configuration: give exactly one of `rotation` and `actuator_rotation`"],
    );
    fails(
        "count.toml",
        &PAIR.replacen("[0.10, 0.10]", "[0.1, 0.1, 0.1]", 1),
        &["configuration.extension: has 3 values but there are 2 tubes"],
    );
    fails(
        "stiff.toml",
        &PAIR.replacen("bending_stiffness = 1.0", "bending_stiffness = 0", 1),
        &["tubes[1].bending_stiffness: must be positive, got 0"],
    );
    fails(
        "inf.toml",
        &PAIR
            .replacen("curvature = 12.0", "curvature = inf", 2)
            .replacen("curvature = inf", "curvature = 12", 1),
        &["tubes[2].curvature: must be a finite number, got inf"],
    );
    fails(
        "nan.toml",
        &PAIR.replacen("[0.10, 0.10]", "[0.1, nan]", 1),
        &["configuration.extension[2]: must be a finite number, got nan"],
    );
    fails(
        "long.toml",
        &PAIR.replacen("[0.10, 0.10]", "[0.1, 0.5]", 1),
        &["configuration.extension[2]: 0.5 is more than the tube's length 0.3"],
    );
    fails(
        "curved.toml",
        &PAIR.replacen(
            "name = \"outer\"",
            "name = \"outer\"\ncurved_length = 0.4",
            1,
        ),
        &["tubes[2].curved_length: 0.4 is longer than the tube's length 0.3"],
    );
    fails(
        "nest.toml",
        &PAIR
            .replacen("name = \"inner\"", "name = \"inner\"\nouter_diameter = 0.002\ninner_diameter = 0.001", 1)
            .replacen("name = \"outer\"", "name = \"outer\"\nouter_diameter = 0.003\ninner_diameter = 0.0015", 1),
        &["tubes[1].outer_diameter: 0.002 is not below the inner diameter 0.0015 of tubes[2]; the tubes cannot nest"],
    );
    fails(
        "mixed.toml",
        &PAIR.replacen(
            "bending_stiffness = 1.0",
            "bending_stiffness = 1.0\nyoungs_modulus = 5e10",
            1,
        ),
        &["tubes[1]: give the stiffness either directly", "not both"],
    );
    fails(
        "noconfig.toml",
        &PAIR[..PAIR.find("[configuration]").unwrap()],
        &["configuration: missing table `[configuration]`"],
    );
    fails(
        "guess.cfg",
        "{\"tubes\": 3}",
        &["tubes: must be an array of tables"],
    );
}

#[test]
fn non_convergence_fails_cleanly() {
    // One Newton iteration per attempt cannot bring the residual to an absurd tolerance
    // (it could only be met by a residual of exactly zero).
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let csv = dir.path().join("out.csv");
    let r = cannula([
        "solve",
        f.to_str().unwrap(),
        "--tolerance",
        "1e-300",
        "--max-iterations",
        "1",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(!r.ok);
    assert_eq!(r.code, Some(1));
    assert_eq!(r.stdout, "");
    assert!(
        r.stderr.starts_with(&format!("error: {}: ", f.display())),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("did not converge") && r.stderr.contains("residual"),
        "{}",
        r.stderr
    );
    assert!(!csv.exists());
}

#[test]
fn existing_csv_is_kept_on_error() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "bad.toml",
        &PAIR.replacen("[0.10, 0.10]", "[0.1]", 1),
    );
    let csv = write(dir.path(), "out.csv", "old contents\n");
    let r = cannula(["solve", f.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert!(!r.ok && r.stdout.is_empty());
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "old contents\n");
}

#[test]
fn unwritable_csv_fails_without_stdout() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let csv = dir.path().join("no-such-dir").join("out.csv");
    let r = cannula(["solve", f.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert!(!r.ok && r.stdout.is_empty());
    assert!(
        r.stderr.starts_with(&format!(
            "error: {}: cannot write the file: ",
            csv.display()
        )),
        "{}",
        r.stderr
    );
}

#[test]
fn missing_file_is_a_clear_error() {
    let dir = tmp();
    let f = dir.path().join("nope.toml");
    let r = cannula(["solve", f.to_str().unwrap(), "--json"]);
    assert!(!r.ok);
    assert_eq!(r.code, Some(1));
    assert_eq!(r.stdout, "");
    assert_eq!(r.stderr.lines().count(), 1);
    assert!(
        r.stderr
            .starts_with(&format!("error: {}: cannot read the file: ", f.display())),
        "{}",
        r.stderr
    );

    let r = cannula(["solve"]);
    assert!(
        !r.ok && r.stdout.is_empty() && r.stderr.contains("FILE"),
        "{}",
        r.stderr
    );
    let r = cannula(["frobnicate"]);
    assert!(!r.ok && r.stdout.is_empty());
}

#[test]
fn output_is_never_nan() {
    // Sanity: serde output never contains NaN and every number parses.
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let v = solve_json(&f, &["--points", "3"]);
    fn walk(v: &Value) {
        match v {
            Value::Number(n) => assert!(n.as_f64().unwrap().is_finite()),
            Value::Array(a) => a.iter().for_each(walk),
            Value::Object(o) => o.values().for_each(walk),
            _ => {}
        }
    }
    walk(&v);
}
