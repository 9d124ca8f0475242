//! `cannula design`: the example task, the written input file judged exact by `cannula ftl`,
//! JSON keys, the plot, and clean failures.

mod common;

use common::{cannula, write};

fn example() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/design-task.toml")
}

#[test]
fn example_designs_and_the_written_file_is_exact_for_ftl() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("design.toml");
    let plot = dir.path().join("plot");
    let r = cannula([
        "design".as_ref(),
        example().as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--top".as_ref(),
        "2".as_ref(),
        "--plot".as_ref(),
        plot.as_os_str(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("tubes (inner first)"), "{}", r.stdout);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("[[tubes]]") && text.contains("name = \"inner-"),
        "{text}"
    );
    assert!(
        text.contains("steps = 200") && text.contains("samples = 500"),
        "{text}"
    );

    // `cannula ftl` accepts the file as it is and judges it exact, with E ≤ 1e-9 m.
    let f = cannula(["ftl".as_ref(), out.as_os_str(), "--json".as_ref()]);
    assert!(f.ok, "{}", f.stderr);
    let v: serde_json::Value = serde_json::from_str(&f.stdout).unwrap();
    assert_eq!(v["exact"]["possible"], true, "{}", v["exact"]["reason"]);
    assert!(v["ftl_error"].as_f64().unwrap() <= 1e-9);

    // The plot.
    let svg = std::fs::read_to_string(plot.join("design.svg")).unwrap();
    roxmltree::Document::parse(&svg).expect("valid SVG");
    let png = std::fs::read(plot.join("design.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn json_has_the_stable_keys() {
    let r = cannula([
        "design".as_ref(),
        example().as_os_str(),
        "--json".as_ref(),
        "--top".as_ref(),
        "1".as_ref(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let c = &v["candidates"][0];
    assert!(c["tubes"].as_array().unwrap().iter().all(|n| n.is_string()));
    assert!(c["tip_error"].as_f64().unwrap() <= 0.5e-3);
    assert!(c["direction_error"].is_null(), "no direction in the task");
    assert!(c["clearance"].as_f64().unwrap() >= 1e-3);
    assert!(c.get("bifurcation_parameter").is_some());
    let n = c["tubes"].as_array().unwrap().len();
    assert_eq!(c["configuration"]["extension"].as_array().unwrap().len(), n);
    assert_eq!(c["configuration"]["rotation"].as_array().unwrap().len(), n);
}

const ONE_TUBE: &str = r#"
[[catalog]]
name = "only"
length = 0.3
curvature = 10.0
bending_stiffness = 1.0
torsional_stiffness = 0.77
"#;

#[test]
fn out_of_reach_fails_cleanly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let task = write(
        dir.path(),
        "far.toml",
        &format!("{ONE_TUBE}\n[target]\npoint = [0.5, 0.0, 0.5]\n"),
    );
    let out = dir.path().join("out.toml");
    let plot = dir.path().join("plot");
    let r = cannula([
        "design".as_ref(),
        task.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--plot".as_ref(),
        plot.as_os_str(),
    ]);
    assert!(!r.ok);
    assert!(r.stdout.is_empty(), "{}", r.stdout);
    assert!(!out.exists() && !plot.exists());
    assert!(
        r.stderr.contains("nearest miss: tubes only") && r.stderr.contains("from the target"),
        "{}",
        r.stderr
    );
}

#[test]
fn bad_task_keys_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let task = write(
        dir.path(),
        "bad.toml",
        &format!("{ONE_TUBE}\n[target]\npoint = [0.0, 0.0, 0.1]\ncolour = 1\n"),
    );
    let r = cannula(["design".as_ref(), task.as_os_str()]);
    assert!(!r.ok && r.stdout.is_empty());
    assert!(
        r.stderr.contains("bad.toml: target: unknown key `colour`"),
        "{}",
        r.stderr
    );
}

#[test]
fn under_friction_each_design_states_its_band_and_the_file_keeps_the_friction() {
    let dir = tempfile::tempdir().unwrap();
    // The example's [design] table is the last: fewer steps, then the friction.
    let text = std::fs::read_to_string(example()).unwrap().replace(
        "max_tubes = 2\n",
        "max_tubes = 2\nsteps = 24\nsamples = 200\n\n[friction]\ntorque_per_length = 0.05\n",
    );
    let task = write(dir.path(), "task.toml", &text);
    let out = dir.path().join("design.toml");
    let args = |extra: &[&str]| {
        let mut a: Vec<std::ffi::OsString> = vec!["design".into(), task.clone().into()];
        a.extend(extra.iter().map(|s| s.into()));
        a
    };
    let r = cannula(args(&["--json", "--top", "2", "-o", out.to_str().unwrap()]));
    assert!(r.ok, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    for c in v["candidates"].as_array().unwrap() {
        let band = &c["friction_band"];
        let keys: Vec<&str> = band
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(
            keys,
            ["clearance", "clearance_t", "steps", "tip_error"],
            "{band}"
        );
        assert!(band["clearance"].as_f64().unwrap() <= c["clearance"].as_f64().unwrap());
        assert_eq!(band["steps"], 24);
        assert!(band["tip_error"]["low"].as_f64().unwrap() > 1e-3, "{band}");
    }
    // The written file analyses under the same friction.
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.contains("[friction]\ntorque_per_length = 0.05"),
        "{written}"
    );
    let f = cannula(["ftl".as_ref(), out.as_os_str(), "--json".as_ref()]);
    assert!(f.ok, "{}", f.stderr);
    let fv: serde_json::Value = serde_json::from_str(&f.stdout).unwrap();
    assert!(
        fv["frictionless_ftl_error"].as_f64().unwrap() <= 1e-9,
        "{fv}"
    );

    // The table says it.
    let t = cannula(args(&["--top", "1"]));
    assert!(t.ok, "{}", t.stderr);
    assert!(
        t.stdout
            .contains("under friction (torque_per_length 0.05 N·m/m"),
        "{}",
        t.stdout
    );
    assert!(t.stdout.contains("  1: band clearance "), "{}", t.stdout);

    // Without friction the band is null.
    let plain = cannula(["design".as_ref(), example().as_os_str(), "--json".as_ref()]);
    let pv: serde_json::Value = serde_json::from_str(&plain.stdout).unwrap();
    assert!(pv["candidates"][0]["friction_band"].is_null());
}
