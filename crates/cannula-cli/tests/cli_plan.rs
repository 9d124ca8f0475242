//! `cannula plan`: the planned file is valid input to `cannula ftl` and gives the E the plan
//! reported; exact plans for coplanar targets, a choice among candidates otherwise; the
//! default output (TOML on stdout, summary on stderr), `--steps`/`--samples` and the file's
//! defaults; errors (non-zero exit, message naming the file and the key, nothing written).

mod common;

use std::path::Path;

use common::*;
use serde_json::Value;

/// The tubes with the target `[configuration]`.
fn target(extension: [f64; 2], rotation: [f64; 2]) -> String {
    format!(
        "{TUBES}\n[configuration]\nextension = [{:?}, {:?}]\nrotation = [{:?}, {:?}]\n",
        extension[0], extension[1], rotation[0], rotation[1]
    )
}

const PI: f64 = std::f64::consts::PI;
const ANGLE_160: f64 = 2.792526803190927;

fn run_json(args: &[&str]) -> Value {
    let r = cannula(args);
    assert!(r.ok, "cannula {args:?} failed: {}", r.stderr);
    assert!(!r.stdout.contains("NaN"), "NaN in output");
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

fn ftl_json(file: &Path) -> Value {
    run_json(&["ftl", file.to_str().unwrap(), "--json"])
}

fn plan_json(file: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["plan", file.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    run_json(&args)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-18
}

#[test]
fn coplanar_target_is_planned_exactly() {
    let dir = tmp();
    let f = write(dir.path(), "target.toml", &target([0.12, 0.06], [0.0, PI]));
    let out = dir.path().join("planned.toml");
    let v = plan_json(
        &f,
        &[
            "-o",
            out.to_str().unwrap(),
            "--steps",
            "40",
            "--samples",
            "200",
        ],
    );
    assert_eq!(v["strategy"], "sequential (Sec. V.E)");
    assert_eq!(v["exact"]["possible"], Value::Bool(true), "{}", v["exact"]);
    assert!(v["exact"]["reason"]
        .as_str()
        .unwrap()
        .starts_with("follows the leader exactly"));
    let e = v["ftl_error"].as_f64().unwrap();
    assert!(e <= 1e-9, "E = {e}");
    let c = v["candidates"].as_array().unwrap();
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!(c[0]["strategy"], v["strategy"]);
    assert_eq!(v["output"], out.to_str().unwrap());
    assert!(v.get("toml").is_none());

    // The written file: tubes, the target, and a deployment of 40 × 200 that `ftl` accepts.
    let file = cannula::io::load(&out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.robot.len(), 2);
    let cfg = file.configuration.as_ref().unwrap();
    assert_eq!(cfg.extension, vec![0.12, 0.06]);
    assert_eq!(cfg.rotation.values(), &[0.0, PI]);
    let d = file.deployment.as_ref().unwrap();
    assert_eq!((d.steps, d.samples), (40, 200));
    assert_eq!(d.waypoints.last().unwrap().configuration, *cfg);
    // The Sec. V.E sequence: together to 6 cm, then the inner tube alone.
    assert_eq!(d.waypoints.len(), 3);
    assert_eq!(d.waypoints[1].t, 0.5);
    assert_eq!(d.waypoints[1].configuration.extension, vec![0.06, 0.06]);

    let f2 = ftl_json(&out);
    let e2 = f2["ftl_error"].as_f64().unwrap();
    assert!(e2 <= 1e-9, "ftl on the planned file: E = {e2}");
    assert!(close(e, e2), "{e} vs {e2}");
    assert_eq!(f2["exact"]["possible"], Value::Bool(true));
}

#[test]
fn non_planar_target_chooses_among_candidates() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "target.toml",
        &target([0.10, 0.08], [0.0, ANGLE_160]),
    );
    let out = dir.path().join("planned.toml");
    let v = plan_json(
        &f,
        &[
            "-o",
            out.to_str().unwrap(),
            "--steps",
            "40",
            "--samples",
            "200",
        ],
    );
    assert_eq!(v["exact"]["possible"], Value::Bool(false));
    assert!(v["exact"]["reason"].as_str().unwrap().contains("160°"));
    let c = v["candidates"].as_array().unwrap();
    assert_eq!(c.len(), 2, "{c:?}");
    let names: Vec<&str> = c.iter().map(|x| x["strategy"].as_str().unwrap()).collect();
    assert_eq!(names, vec!["sequential (Sec. V.E)", "together (Sec. VII)"]);
    let errors: Vec<f64> = c.iter().map(|x| x["ftl_error"].as_f64().unwrap()).collect();
    assert!(errors.iter().all(|&e| e > 1e-5 && e < 1e-1), "{errors:?}");
    // The chosen one is the candidate with the smaller E.
    let e = v["ftl_error"].as_f64().unwrap();
    let best = errors.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(e, best);
    let chosen = c
        .iter()
        .find(|x| x["ftl_error"].as_f64().unwrap() == best)
        .unwrap();
    assert_eq!(chosen["strategy"], v["strategy"]);

    let f2 = ftl_json(&out);
    assert!(
        close(e, f2["ftl_error"].as_f64().unwrap()),
        "{e} vs {}",
        f2["ftl_error"]
    );
    assert_eq!(f2["exact"]["possible"], Value::Bool(false));
    assert_eq!(f2["exact"]["reason"], v["exact"]["reason"]);

    // The summary names the strategy and both candidates' E.
    let r = cannula([
        "plan",
        f.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--steps",
        "40",
        "--samples",
        "200",
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stderr, "");
    let o = &r.stdout;
    for part in [
        format!("strategy: {}", v["strategy"].as_str().unwrap()),
        "exact follow-the-leader (Sec. IV–V): no".into(),
        "candidates:".into(),
        "sequential (Sec. V.E)  E = ".into(),
        "together (Sec. VII)    E = ".into(),
        "(chosen)".into(),
        format!("wrote {}", out.display()),
    ] {
        assert!(o.contains(&part), "missing {part:?} in\n{o}");
    }
}

#[test]
fn default_output_is_toml_on_stdout_and_summary_on_stderr() {
    let dir = tmp();
    let f = write(dir.path(), "target.toml", &target([0.12, 0.06], [0.0, PI]));
    let r = cannula([
        "plan",
        f.to_str().unwrap(),
        "--steps",
        "20",
        "--samples",
        "50",
    ]);
    assert!(r.ok, "{}", r.stderr);
    let parsed = cannula::io::parse_str(&r.stdout, cannula::io::Format::Toml, "stdout").unwrap();
    assert_eq!(parsed.deployment.as_ref().unwrap().steps, 20);
    assert!(
        r.stderr.contains("strategy: sequential (Sec. V.E)"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("not tried"), "{}", r.stderr);
    // Only the input file is in the directory.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // With --json and no -o, the planned file is in the JSON.
    let v = plan_json(&f, &["--steps", "20", "--samples", "50"]);
    assert!(v["output"].is_null());
    assert_eq!(v["toml"].as_str().unwrap(), r.stdout);
}

#[test]
fn steps_and_samples_default_to_the_files_deployment() {
    let dir = tmp();
    let text = format!(
        "{}\n[deployment]\nsteps = 12\nsamples = 30\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 0.0]\n\n[[deployment.waypoints]]\nt = 1.0\n\
         extension = [0.05, 0.05]\nrotation = [0.0, 0.0]\n",
        target([0.12, 0.06], [0.0, PI])
    );
    let f = write(dir.path(), "with-deployment.toml", &text);
    let v = plan_json(&f, &[]);
    assert_eq!(
        (v["steps"].as_u64(), v["samples"].as_u64()),
        (Some(12), Some(30))
    );
    let v = plan_json(&f, &["--samples", "40"]);
    assert_eq!(
        (v["steps"].as_u64(), v["samples"].as_u64()),
        (Some(12), Some(40))
    );
    // The planned deployment replaces the file's.
    let planned =
        cannula::io::parse_str(v["toml"].as_str().unwrap(), cannula::io::Format::Toml, "x")
            .unwrap();
    let d = planned.deployment.unwrap();
    assert_eq!(
        d.waypoints.last().unwrap().configuration.extension,
        vec![0.12, 0.06]
    );
}

/// `plan FILE -o OUT [extra]` fails cleanly and writes no OUT.
fn fails(dir: &Path, f: &Path, extra: &[&str], prefix: &str, parts: &[&str]) {
    assert_fails_cleanly("plan", f, "-o", &dir.join("out.toml"), extra, prefix, parts);
}

#[test]
fn missing_configuration_is_an_error() {
    let dir = tmp();
    let f = write(dir.path(), "tubes.toml", TUBES);
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &[
            "configuration: missing table `[configuration]`",
            "cannula plan",
        ],
    );
}

#[test]
fn bad_inputs_are_errors() {
    let dir = tmp();
    // A waypoint whose t does not increase, in a file that has a target.
    let text = format!(
        "{}\n[deployment]\nsteps = 10\nsamples = 20\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 0.0]\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.05, 0.05]\nrotation = [0.0, 0.0]\n",
        target([0.1, 0.1], [0.0, PI])
    );
    let f = write(dir.path(), "t.toml", &text);
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &["deployment.waypoints[2].t: 0 does not come after the previous waypoint's t = 0"],
    );

    let f = write(dir.path(), "long.toml", &target([0.1, 0.4], [0.0, PI]));
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[],
        &prefix,
        &["configuration.extension[2]: 0.4 is more than the tube's length 0.3"],
    );

    let f = write(dir.path(), "ok.toml", &target([0.1, 0.1], [0.0, PI]));
    fails(
        dir.path(),
        &f,
        &["--steps", "0"],
        "--steps: must be at least 1, got 0",
        &[],
    );
    fails(
        dir.path(),
        &f,
        &["--samples", "1"],
        "--samples: must be at least 2, got 1",
        &[],
    );
    // An absurd tolerance cannot be met on a non-planar pair: the solver fails at a step.
    let f = write(dir.path(), "np.toml", &target([0.1, 0.1], [0.0, ANGLE_160]));
    let prefix = format!("{}: ", f.display());
    fails(
        dir.path(),
        &f,
        &[
            "--steps",
            "10",
            "--samples",
            "20",
            "--tolerance",
            "1e-300",
            "--max-iterations",
            "1",
        ],
        &prefix,
        &["deployment step ", "did not converge"],
    );
}

#[test]
fn unwritable_output_fails_without_stdout() {
    let dir = tmp();
    let f = write(dir.path(), "ok.toml", &target([0.1, 0.1], [0.0, PI]));
    let out = dir.path().join("no-such-dir").join("out.toml");
    let r = cannula([
        "plan",
        f.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--steps",
        "10",
        "--samples",
        "20",
    ]);
    assert!(!r.ok && r.stdout.is_empty());
    assert!(
        r.stderr.starts_with(&format!(
            "error: {}: cannot write the file: ",
            out.display()
        )),
        "{}",
        r.stderr
    );
}
