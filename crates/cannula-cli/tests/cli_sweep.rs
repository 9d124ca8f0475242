//! `cannula sweep`: the tip of a configuration against a rotation, E of a deployment against a
//! curvature, and the errors (unknown path, a value that makes the file invalid): non-zero
//! exit, a message naming the path and the problem, nothing on stdout, no output folder.

mod common;

use std::ffi::OsStr;
use std::path::Path;

use common::*;

/// The paper's pair with a short deployment to 10 cm at 160°.
fn deployment_file() -> String {
    format!(
        "{PAIR}\n[deployment]\nsteps = 20\nsamples = 50\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 2.792526803190927]\n\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.1, 0.1]\n\
         rotation = [0.0, 2.792526803190927]\n"
    )
}

fn sweep(file: &Path, out: &Path, param: &str, from: &str, to: &str, count: &str) -> Run {
    cannula([
        OsStr::new("sweep"),
        file.as_os_str(),
        OsStr::new("--param"),
        OsStr::new(param),
        OsStr::new("--from"),
        OsStr::new(from),
        OsStr::new("--to"),
        OsStr::new(to),
        OsStr::new("--count"),
        OsStr::new(count),
        OsStr::new("--out"),
        out.as_os_str(),
    ])
}

fn rows(path: &Path, header: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header));
    let n = header.split(',').count();
    lines
        .map(|l| {
            let r: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(r.len(), n, "{l}");
            r
        })
        .collect()
}

fn check_plots(out: &Path) {
    let svg = std::fs::read_to_string(out.join("sweep.svg")).unwrap();
    roxmltree::Document::parse(&svg).expect("sweep.svg parses");
    let png = image::load_from_memory(&std::fs::read(out.join("sweep.png")).unwrap())
        .expect("sweep.png decodes")
        .to_rgb8();
    assert!(png.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 1000);
}

#[test]
fn rotation_of_a_configuration_moves_the_tip() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("out");
    let r = sweep(&f, &out, "configuration.rotation[2]", "0", "3", "5");
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.contains("configuration.rotation[2]"),
        "{}",
        r.stdout
    );
    let rows = rows(&out.join("sweep.csv"), "value,tip_x,tip_y,tip_z");
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[4][0], 3.0);
    assert!((rows[2][0] - 1.5).abs() < 1e-12);
    // Aligned (0): a circular arc of curvature 12 in the y–z plane; opposed: nearly straight.
    let (k, l) = (12.0f64, 0.1f64);
    assert!(
        (rows[0][2] + (1.0 - (k * l).cos()) / k).abs() < 1e-9,
        "{:?}",
        rows[0]
    );
    assert!((rows[0][3] - (k * l).sin() / k).abs() < 1e-9);
    for w in rows.windows(2) {
        let d: f64 = (1..4)
            .map(|i| (w[1][i] - w[0][i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d > 1e-4, "the tip did not move: {w:?}");
    }
    check_plots(&out);

    // --json carries the same numbers.
    let json = cannula([
        OsStr::new("sweep"),
        f.as_os_str(),
        OsStr::new("--param"),
        OsStr::new("configuration.rotation[2]"),
        OsStr::new("--from"),
        OsStr::new("0"),
        OsStr::new("--to"),
        OsStr::new("3"),
        OsStr::new("--count"),
        OsStr::new("5"),
        OsStr::new("--out"),
        out.as_os_str(),
        OsStr::new("--json"),
    ]);
    assert!(json.ok, "{}", json.stderr);
    let v: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert_eq!(v["measure"], "tip_position");
    assert_eq!(numbers(&v["values"]).len(), 5);
    // (serde_json's default float parsing may be off by an ulp.)
    for (a, b) in numbers(&v["tip_position"][4]).iter().zip(&rows[4][1..]) {
        assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
    }
}

#[test]
fn curvature_of_a_deployment_changes_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "dep.toml", &deployment_file());
    let out = dir.path().join("out");
    let r = sweep(&f, &out, "tubes.curvature", "4", "12", "3");
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("E (mm)"), "{}", r.stdout);
    let e = rows(&out.join("sweep.csv"), "value,ftl_error");
    assert_eq!(e.iter().map(|r| r[0]).collect::<Vec<_>>(), [4.0, 8.0, 12.0]);
    assert!(e[0][1] < e[1][1] && e[1][1] < e[2][1], "{e:?}");
    assert!(e[2][1] > 1e-3 && e[2][1] < 5e-3, "{e:?}");
    check_plots(&out);

    // Rotating tube 2 in every waypoint back to 0 makes the pair follow the leader.
    let r = sweep(&f, &out, "deployment.waypoints.rotation[2]", "0", "0", "1");
    assert!(r.ok, "{}", r.stderr);
    let rows = rows(&out.join("sweep.csv"), "value,ftl_error");
    assert_eq!(rows.len(), 1);
    assert!(rows[0][1] <= 1e-9, "{rows:?}");
}

#[test]
fn unknown_path_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("out");
    let r = sweep(&f, &out, "tubes[1].colour", "0", "1", "3");
    assert!(!r.ok && r.code == Some(1));
    assert!(r.stdout.is_empty());
    assert!(r.stderr.contains("tubes[1].colour"), "{}", r.stderr);
    assert!(r.stderr.contains("unknown parameter path"), "{}", r.stderr);
    assert!(r.stderr.contains("configuration.KEY[J]"), "{}", r.stderr);
    assert!(!out.exists());

    // A path that does not fit the file.
    let r = sweep(
        &f,
        &out,
        "deployment.waypoints[2].rotation[2]",
        "0",
        "1",
        "3",
    );
    assert!(!r.ok);
    assert!(
        r.stderr.contains("deployment.waypoints[2].rotation[2]")
            && r.stderr.contains("no [deployment]"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());
}

#[test]
fn value_that_invalidates_the_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "pair.toml", PAIR);
    let out = dir.path().join("out");
    // Tube 2 shorter than its extension of 0.1 m.
    let r = sweep(&f, &out, "tubes[2].length", "0.05", "0.3", "3");
    assert!(!r.ok);
    assert!(r.stdout.is_empty());
    assert!(r.stderr.contains("pair.toml"), "{}", r.stderr);
    assert!(r.stderr.contains("tubes[2].length = 0.05"), "{}", r.stderr);
    assert!(
        r.stderr.contains("configuration.extension[2]") && r.stderr.contains("more than"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());

    let r = sweep(&f, &out, "configuration.rotation[2]", "0", "1", "0");
    assert!(!r.ok && r.stderr.contains("--count"), "{}", r.stderr);
}
