//! Angles in degrees (`[units]`, `--degrees`), the warning for radians above a turn, the
//! message for a design task given to a robot command, and the files written back from a
//! file in degrees (docs/file-format.md "Units").

mod common;

use std::path::{Path, PathBuf};

use common::*;
use serde_json::Value;

const DEG: &str = "[units]\nangle = \"degree\"\n";

/// The paper pair at 10 cm with the outer tube at `angle` (as written), deployed together.
fn pair(header: &str, angle: f64) -> String {
    format!(
        "{header}{TUBES}\n[configuration]\nextension = [0.10, 0.10]\nrotation = [0.0, {angle:?}]\n\n\
         [deployment]\nsteps = 40\nsamples = 60\n\
         [[deployment.waypoints]]\nt = 0.0\nextension = [0.0, 0.0]\nrotation = [0.0, {angle:?}]\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.10, 0.10]\nrotation = [0.0, {angle:?}]\n"
    )
}

fn json_of(args: &[&str]) -> (Value, String) {
    let r = cannula(args);
    assert!(r.ok, "{args:?}: {}", r.stderr);
    let v = serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("{e}: {}", r.stdout));
    (v, r.stderr)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_file_in_degrees_gives_the_json_of_the_file_in_radians() {
    let dir = tmp();
    let deg = write(dir.path(), "deg.toml", &pair(DEG, 160.0));
    let rad = write(dir.path(), "rad.toml", &pair("", 160f64.to_radians()));
    for command in [
        vec!["solve", "--json", "--points", "7"],
        vec!["ftl", "--json"],
        vec!["plan", "--json"],
    ] {
        let with = |f: &Path| {
            let mut a = vec![command[0], s(f)];
            a.extend(&command[1..]);
            let r = cannula(&a);
            assert!(r.ok, "{}", r.stderr);
            assert_eq!(r.stderr.matches("warning").count(), 0, "{}", r.stderr);
            r.stdout
        };
        let (d, r) = (with(&deg), with(&rad));
        // Byte for byte, but for the planned file's comment on the units.
        let d = d.replace(
            &format!(
                "# angles in radians (from {}'s [units] angle = \\\"degree\\\", converted once)\\n",
                s(&deg)
            ),
            "",
        );
        assert_eq!(d.replace("deg.toml", "rad.toml"), r, "{command:?}");
    }
}

#[test]
fn radians_above_a_turn_warn_once_on_stderr() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "forgot.toml",
        &format!("{TUBES}\n[configuration]\nextension = [0.10, 0.10]\nrotation = [0.0, 160]\n"),
    );
    let (v, stderr) = json_of(&["solve", s(&f), "--json"]);
    assert!(v["tip_position"].is_array());
    assert_eq!(
        stderr,
        format!(
            "warning: {}: configuration.rotation[2] = 160 rad is more than a turn; if you meant \
             degrees, add [units] angle = \"degree\"\n",
            s(&f)
        )
    );
    // Many such angles: the first five, then a count.
    let mut text = pair("", 160.0);
    text = text.replace("steps = 40", "steps = 4");
    for t in ["0.25", "0.5", "0.75"] {
        text = text.replace(
            "[[deployment.waypoints]]\nt = 1.0",
            &format!(
                "[[deployment.waypoints]]\nt = {t}\nextension = [0.0, 0.0]\nrotation = [0.0, \
                 160.0]\n[[deployment.waypoints]]\nt = 1.0"
            ),
        );
    }
    let f = write(dir.path(), "many.toml", &text);
    let r = cannula(["ftl", s(&f), "--json"]);
    assert!(r.ok, "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 6, "{}", r.stderr);
    assert_eq!(lines[5], "warning: … and 1 more like these");
}

#[test]
fn a_design_task_given_to_a_robot_command_names_cannula_design() {
    let task = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/design-task.toml");
    for command in [
        "solve",
        "ftl",
        "plan",
        "sweep",
        "branches",
        "stability",
        "optimize",
    ] {
        let mut args = vec![command, s(&task)];
        if command == "sweep" {
            args.extend([
                "--param",
                "tubes.curvature",
                "--from",
                "1",
                "--to",
                "2",
                "--count",
                "2",
            ]);
        }
        if command == "branches" {
            args.extend(["--tube", "2"]);
        }
        let r = cannula(&args);
        assert!(!r.ok);
        assert_eq!(r.stdout, "");
        assert_eq!(
            r.stderr,
            format!(
                "error: {t}: this is a design task ([[catalog]], [target]): use `cannula design {t}`\n",
                t = s(&task)
            ),
            "{command}"
        );
    }
}

#[test]
fn files_written_from_degrees_hold_radians_and_give_the_same_e() {
    let dir = tmp();
    let deg = write(dir.path(), "deg.toml", &pair(DEG, 160.0));
    let out = dir.path().join("planned.toml");
    let (plan, _) = json_of(&["plan", s(&deg), "-o", s(&out), "--json"]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains(&format!(
            "# angles in radians (from {}'s [units] angle = \"degree\", converted once)\n",
            s(&deg)
        )),
        "{text}"
    );
    assert!(!text.contains("[units]\n"), "{text}");
    assert!(
        text.contains("rotation = [0.0, 2.792526803190927]"),
        "{text}"
    );
    let (ftl, stderr) = json_of(&["ftl", s(&out), "--json"]);
    assert_eq!(stderr, "");
    assert_eq!(ftl["ftl_error"], plan["ftl_error"]);
}

fn sweep(dir: &Path, file: &Path, extra: &[&str]) -> (Value, PathBuf) {
    let out = dir.join("sweep-out");
    let mut args = vec![
        "sweep",
        s(file),
        "--param",
        "configuration.rotation[2]",
        "--count",
        "5",
        "--out",
        s(&out),
        "--quiet",
    ];
    args.extend(extra);
    let (v, _) = json_of(&[&args[..], &["--json"]].concat());
    (v, out)
}

#[test]
fn sweep_takes_and_prints_degrees_with_degrees() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let (v, out) = sweep(dir.path(), &f, &["--from", "0", "--to", "180", "--degrees"]);
    let degrees = [0.0, 45.0, 90.0, 135.0, 180.0];
    let radians: Vec<f64> = degrees.iter().map(|x: &f64| x.to_radians()).collect();
    assert_eq!(
        numbers(&v["values"]),
        radians,
        "JSON values stay in radians"
    );
    assert_eq!(numbers(&v["values_degrees"]), degrees);
    assert_eq!(v["unit"], "rad");
    // Each point is the solve of the file in degrees at that angle, bit for bit.
    let tips = v["tip_position"].as_array().unwrap();
    for (d, tip) in degrees.iter().zip(tips) {
        let g = write(
            dir.path(),
            "at.toml",
            &format!("{DEG}{TUBES}\n[configuration]\nextension = [0.10, 0.10]\nrotation = [0.0, {d:?}]\n"),
        );
        assert_eq!(solve_json(&g, &[])["tip_position"], *tip, "{d}°");
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("value_deg,tip_x,tip_y,tip_z"));
    let first: Vec<&str> = lines.map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(first, ["0", "45", "90", "135", "180"]);

    // The table: degrees in the first column, with the unit in its heading.
    let r = cannula([
        "sweep",
        s(&f),
        "--param",
        "configuration.rotation[2]",
        "--from",
        "0",
        "--to",
        "180",
        "--count",
        "5",
        "--degrees",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout
            .contains("configuration.rotation[2] from 0 to 180 deg (5 values)"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("configuration.rotation[2] (deg)"),
        "{}",
        r.stdout
    );
    let rows: Vec<&str> = r.stdout.lines().skip(2).take(5).collect();
    for (row, d) in rows.iter().zip(["0", "45", "90", "135", "180"]) {
        assert_eq!(row.split_whitespace().next(), Some(d), "{}", r.stdout);
    }
}

#[test]
fn sweep_degrees_is_for_angle_paths_only() {
    let dir = tmp();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("never");
    let r = cannula([
        "sweep",
        s(&f),
        "--param",
        "tubes.curvature",
        "--from",
        "1",
        "--to",
        "2",
        "--count",
        "2",
        "--degrees",
        "--out",
        s(&out),
    ]);
    assert!(!r.ok);
    assert_eq!(
        r.stderr,
        "error: --degrees: `tubes.curvature` is not an angle (its unit is 1/m); --degrees is for \
         rotation and actuator_rotation paths\n"
    );
    assert!(!out.exists());
}

#[test]
fn branches_prints_degrees_with_degrees() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "long.toml",
        &format!("{TUBES}\n[configuration]\nextension = [0.14, 0.14]\nrotation = [0.0, 0.0]\n"),
    );
    let plain = cannula(["branches", s(&f), "--tube", "2", "--points", "180"]);
    let deg = cannula([
        "branches",
        s(&f),
        "--tube",
        "2",
        "--points",
        "180",
        "--degrees",
    ]);
    assert!(plain.ok && deg.ok, "{}{}", plain.stderr, deg.stderr);
    let folds = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| l.trim_start().starts_with("fold "))
            .map(String::from)
            .collect()
    };
    let (a, b) = (folds(&plain.stdout), folds(&deg.stdout));
    assert_eq!(a.len(), 2, "λ = 3.67: two folds\n{}", plain.stdout);
    assert_eq!(a.len(), b.len());
    for (a, b) in a.iter().zip(&b) {
        assert!(a.contains(" rad ("), "{a}");
        assert!(!b.contains("rad"), "{b}");
        // The fold's input: `x rad (y°)` against `y.yy°`, the same angle.
        let input = |l: &str, unit: &str| -> f64 {
            let at = l.find("input ").unwrap() + 6;
            l[at..].split(unit).next().unwrap().parse().unwrap()
        };
        let (r, d) = (input(a, " rad"), input(b, "°"));
        assert!((r.to_degrees() - d).abs() < 0.01, "{a} / {b}");
    }
    let r = cannula(["branches", s(&f), "--tube", "2", "--degrees", "--json"]);
    assert!(!r.ok);
    assert!(r.stderr.contains("--degrees"), "{}", r.stderr);
}

#[test]
fn the_loaded_example_moves_millimetres() {
    let f = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/loaded-pair.toml");
    let loaded = solve_json(&f, &[]);
    let text = std::fs::read_to_string(&f).unwrap();
    let dir = tmp();
    let plain = write(
        dir.path(),
        "plain.toml",
        &text[..text.find("\n[loads]").unwrap()],
    );
    let free = solve_json(&plain, &[]);
    let (a, b) = (
        numbers(&loaded["tip_position"]),
        numbers(&free["tip_position"]),
    );
    let moved = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    // The numbers docs/loads.md and the example's comment quote.
    assert!(
        (moved - 12.386e-3).abs() < 0.5e-6,
        "the tip moves {moved} m"
    );
    let (ftl, _) = json_of(&["ftl", s(&f), "--json"]);
    let e = ftl["ftl_error"].as_f64().unwrap();
    let e0 = ftl["unloaded_ftl_error"].as_f64().unwrap();
    assert!((e - 3.3028e-3).abs() < 0.1e-6, "E = {e}");
    assert!((e0 - 1.9400e-3).abs() < 0.1e-6, "E without loads = {e0}");
    assert!(e - e0 > 1e-3, "the loads change E by millimetres");
}
