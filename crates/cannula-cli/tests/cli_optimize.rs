//! `cannula optimize`: the written file is valid input to `cannula ftl`, which gives the E
//! that optimize reported; that E beats the all-together baseline; the JSON keys of
//! docs/json-output.md; the written deployment keeps the constraints; the same seed gives the same
//! file; bad flags, settings and targets fail cleanly (the file and the key named, nothing
//! written). Small budgets and resolutions (CI time).

mod common;

use std::path::Path;

use common::*;
use serde_json::Value;

/// The paper's pair at 0.10 m, 160°, with small settings.
fn pair_file(dir: &Path, extra: &str) -> std::path::PathBuf {
    let text = format!("{PAIR}\n[optimize]\ncoarse_steps = 20\ncoarse_samples = 100\n{extra}\n");
    write(dir, "pair.toml", &text)
}

const FAST: &[&str] = &[
    "--knots",
    "1",
    "--budget",
    "80",
    "--steps",
    "40",
    "--samples",
    "200",
];

fn optimize_json(file: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "optimize",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(FAST);
    args.extend_from_slice(extra);
    let r = cannula(&args);
    assert!(r.ok, "cannula optimize failed: {}", r.stderr);
    assert!(!r.stdout.contains("NaN"), "NaN in output");
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

#[test]
fn written_file_reproduces_e_with_ftl_and_beats_together() {
    let dir = tmp();
    let f = pair_file(dir.path(), "");
    let out = dir.path().join("optimised.toml");
    let v = optimize_json(&f, &out, &[]);
    for key in [
        "ftl_error",
        "baseline",
        "evaluations",
        "seconds",
        "deployment",
    ] {
        assert!(v.get(key).is_some(), "no `{key}` in {v}");
    }
    let e = v["ftl_error"].as_f64().unwrap();
    let together = v["baseline"]["together"].as_f64().unwrap();
    let plan = v["baseline"]["plan"].as_f64().unwrap();
    assert!(
        e <= together && e <= plan,
        "E = {e}, baselines {together}, {plan}"
    );
    assert!(e < 0.5 * together, "E = {e} vs together {together}");
    let evaluations = v["evaluations"].as_u64().unwrap();
    assert!(evaluations > 0 && evaluations <= 80, "{evaluations}");
    assert!(v["seconds"].as_f64().unwrap() > 0.0);
    let d = &v["deployment"];
    assert_eq!(
        (d["steps"].as_u64(), d["samples"].as_u64()),
        (Some(40), Some(200))
    );

    // The written file is an input that `cannula ftl` takes as it is, with the same E.
    let r = cannula(["ftl", out.to_str().unwrap(), "--json"]);
    assert!(r.ok, "cannula ftl on the written file failed: {}", r.stderr);
    let ftl: Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(ftl["ftl_error"].as_f64().unwrap(), e);

    // Constraints in the written deployment: from retracted, insertion only, within the
    // target, the target exactly at t = 1; the JSON deployment is the written one.
    // The knots and the schedule's evenly spaced times (docs/optimize.md).
    let w = d["waypoints"].as_array().unwrap();
    assert!(w.len() >= 3, "{} waypoints", w.len());
    let n = w.len() - 1;
    let ext: Vec<Vec<f64>> = w.iter().map(|p| numbers(&p["extension"])).collect();
    assert_eq!(ext[0], [0.0, 0.0]);
    assert_eq!(ext[n], [0.1, 0.1]);
    assert_eq!(numbers(&w[n]["rotation"]), [0.0, 2.792526803190927]);
    assert_eq!(w[n]["t"].as_f64(), Some(1.0));
    for pair in w.windows(2) {
        assert!(pair[0]["t"].as_f64() < pair[1]["t"].as_f64());
    }
    for pair in ext.windows(2) {
        for (a, b) in pair[0].iter().zip(&pair[1]) {
            assert!(a <= b && *b <= 0.1);
        }
    }
    let text = std::fs::read_to_string(&out).unwrap();
    let last = w
        .iter()
        .map(|p| numbers(&p["rotation"]))
        .collect::<Vec<_>>();
    assert!(text.contains("[deployment]") && text.contains("[configuration]"));
    assert!(text.contains(&format!("{:?}", last[1][1])), "{text}");
}

#[test]
fn same_seed_same_file_and_the_summary() {
    let dir = tmp();
    let f = pair_file(
        dir.path(),
        "seed = 4\nmax_rotation_excursion = 0.3\nfixed_rotation = [1]",
    );
    let (a, b) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    let va = optimize_json(&f, &a, &[]);
    let vb = optimize_json(&f, &b, &[]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(va["ftl_error"], vb["ftl_error"]);
    // The file's settings hold: tube 1 never turns, tube 2 within 0.3 rad of its line.
    for p in va["deployment"]["waypoints"].as_array().unwrap() {
        let r = numbers(&p["rotation"]);
        assert_eq!(r[0], 0.0);
        assert!((r[1] - 2.792526803190927).abs() < 0.3, "{r:?}");
    }
    // The summary: E, both baselines with the ratio, evaluations and time, the waypoints.
    let mut args = vec!["optimize", f.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(FAST);
    let r = cannula(&args);
    assert!(r.ok, "{}", r.stderr);
    for part in [
        "follow-the-leader error E = ",
        "baseline all together at the target's angles (Fig. 4): E = ",
        "baseline `cannula plan`: E = ",
        "(E / baseline = ",
        " E evaluations (",
        "seed 4, ",
        " (t: extension (mm); rotation (rad)):",
    ] {
        assert!(r.stdout.contains(part), "{part:?} not in\n{}", r.stdout);
    }
    assert_eq!(r.stderr, "", "--quiet prints nothing on stderr");
}

#[test]
fn bad_input_fails_cleanly() {
    let dir = tmp();
    let out = dir.path().join("never.toml");
    let f = pair_file(dir.path(), "");
    assert_fails_cleanly(
        "optimize",
        &f,
        "-o",
        &out,
        &["--knots", "0"],
        "--knots: ",
        &["at least 1"],
    );
    assert_fails_cleanly(
        "optimize",
        &f,
        "-o",
        &out,
        &["--budget", "0"],
        "--budget: ",
        &["at least 1"],
    );
    let r = cannula(["optimize", f.to_str().unwrap(), "--budget=-3"]);
    assert!(!r.ok && r.stderr.contains("--budget"), "{}", r.stderr);

    let unknown = write(
        dir.path(),
        "unknown.toml",
        &format!("{PAIR}\n[optimize]\nknot = 3\n"),
    );
    assert_fails_cleanly(
        "optimize",
        &unknown,
        "-o",
        &out,
        &[],
        "",
        &["unknown.toml", "optimize", "`knot`"],
    );
    let negative = write(
        dir.path(),
        "neg.toml",
        &format!("{PAIR}\n[optimize]\nbudget = -5\n"),
    );
    assert_fails_cleanly(
        "optimize",
        &negative,
        "-o",
        &out,
        &[],
        "",
        &["neg.toml", "optimize.budget", "-5"],
    );
    let beyond = write(
        dir.path(),
        "beyond.toml",
        &PAIR.replace("[0.10, 0.10]", "[0.10, 0.35]"),
    );
    assert_fails_cleanly(
        "optimize",
        &beyond,
        "-o",
        &out,
        &[],
        "",
        &["beyond.toml", "configuration.extension[2]"],
    );
    let no_target = write(dir.path(), "tubes.toml", TUBES);
    assert_fails_cleanly(
        "optimize",
        &no_target,
        "-o",
        &out,
        &[],
        "",
        &["tubes.toml", "configuration"],
    );
}
