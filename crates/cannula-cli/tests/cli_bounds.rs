//! Issue 25 through the command line (docs/limits.md): the repro inputs of
//! crates/cannula/tests/data/repro fail fast naming the key, the 100 MB input with a huge
//! unknown array and input through a pipe are refused without being built (under a memory
//! limit), the tube count is bounded, `ftl` says when its steps are too coarse to rule
//! snaps out, `optimize` marks a baseline it excludes, and `solve` says what its search for
//! a stable equilibrium tried.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{assert_fails_cleanly, cannula, tmp, write};
use serde_json::Value;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../cannula/tests/data")
        .join(name)
}

fn repro(name: &str) -> PathBuf {
    data("repro").join(name)
}

/// Runs `sh -c "ulimit -v KIB; exec cannula ARGS"` (a memory limit of `kib` KiB on the
/// process) with `stdin` fed in; returns the exit status, stdout and stderr.
fn limited(kib: u64, args: &[&str], stdin: Option<&[u8]>) -> (Option<i32>, String, String) {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let cmd = format!(
        "ulimit -v {kib}; exec '{}' {}",
        env!("CARGO_BIN_EXE_cannula"),
        quoted.join(" ")
    );
    let mut child = Command::new("sh")
        .args(["-c", &cmd])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    if let Some(bytes) = stdin {
        // The reader stops at the size limit: a broken pipe after it is expected.
        let _ = input.write_all(bytes);
    }
    drop(input);
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// `examples/paper-pair.toml` with `extra = [1.0, 1.0, …]` (`count` numbers) under
/// `[configuration]`.
fn with_unknown_array(count: usize) -> Vec<u8> {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper-pair.toml"),
    )
    .unwrap();
    let at = base.find("[configuration]\n").unwrap() + "[configuration]\n".len();
    let mut out = Vec::with_capacity(base.len() + 5 * count + 16);
    out.extend_from_slice(&base.as_bytes()[..at]);
    out.extend_from_slice(b"extra = [");
    for _ in 0..count {
        out.extend_from_slice(b"1.0, ");
    }
    out.extend_from_slice(b"]\n");
    out.extend_from_slice(&base.as_bytes()[at..]);
    out
}

#[test]
fn the_100_mb_input_of_the_issue_is_refused_by_its_size_under_a_memory_limit() {
    // 20·2²⁰ numbers under an unknown key (105 MB): it aborted allocating 5.9 GB.
    let dir = tmp();
    let f = dir.path().join("huge.toml");
    let bytes = with_unknown_array(20 << 20);
    std::fs::write(&f, &bytes).unwrap();
    let (code, stdout, stderr) = limited(4 << 20, &["solve", f.to_str().unwrap()], None);
    assert_eq!(code, Some(1), "{stderr}");
    assert_eq!(stdout, "");
    let want = format!(
        "error: {}: the file is {} bytes (",
        f.display(),
        bytes.len()
    );
    assert!(stderr.starts_with(&want), "{stderr}");
    assert!(
        stderr.contains("an input file may have at most 33554432 bytes (32 MiB; docs/limits.md)"),
        "{stderr}"
    );
}

#[test]
fn a_huge_unknown_array_within_the_size_is_named_without_being_built() {
    // 6 million numbers (30 MB) under an unknown key: the toml parser alone would build
    // about 1 GB of them; under a limit of 512 MiB the key is named.
    let dir = tmp();
    let bytes = with_unknown_array(6_000_000);
    assert!(bytes.len() < 32 << 20);
    let f = dir.path().join("extra.toml");
    std::fs::write(&f, &bytes).unwrap();
    let (code, stdout, stderr) = limited(512 << 10, &["solve", f.to_str().unwrap()], None);
    assert_eq!((code, stdout.as_str()), (Some(1), ""), "{stderr}");
    assert_eq!(
        stderr,
        format!(
            "error: {}: configuration: unknown key `extra` (known keys: extension, rotation, \
             actuator_rotation)\n",
            f.display()
        )
    );
}

#[test]
fn input_through_a_pipe_is_read_up_to_the_size_limit() {
    let mut bytes = b"# a comment longer than an input may be\n".repeat(1 << 20);
    bytes.truncate(40 << 20);
    let (code, stdout, stderr) = limited(1 << 20, &["solve", "/dev/stdin"], Some(&bytes));
    assert_eq!((code, stdout.as_str()), (Some(1), ""), "{stderr}");
    assert!(
        stderr.starts_with(
            "error: /dev/stdin: the file is longer than 33554432 bytes (it has no size: read \
             until then)"
        ),
        "{stderr}"
    );
}

#[test]
fn seven_tubes_are_refused_naming_the_limit() {
    let dir = tmp();
    let mut text = String::new();
    for i in 0..7 {
        text += &format!(
            "[[tubes]]\nlength = {}\ncurvature = 5.0\nbending_stiffness = 1.0\n\
             torsional_stiffness = 0.77\n",
            0.5 - 0.01 * f64::from(i)
        );
    }
    text += "[configuration]\nextension = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n\
             rotation = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let f = write(dir.path(), "seven.toml", &text);
    let out = dir.path().join("out.csv");
    assert_fails_cleanly(
        "solve",
        &f,
        "--csv",
        &out,
        &[],
        "",
        &[
            "seven.toml: tubes: 7 tubes are more than the maximum of 6",
            "docs/limits.md",
        ],
    );
}

#[test]
fn loads_past_their_bounds_fail_fast_naming_the_load() {
    let dir = tmp();
    let out = dir.path().join("out.csv");
    assert_fails_cleanly(
        "solve",
        &repro("loads_huge_tip_force.toml"),
        "--csv",
        &out,
        &[],
        "",
        &[
            "loads_huge_tip_force.toml: loads.tip_force: this load's bending number is Θ = 2.500e6 rad",
            "more than the maximum of 628.3 rad (100 turns)",
        ],
    );
    let html = dir.path().join("out.html");
    let thin = repro("loads_thin_tube_slow_failure.toml");
    let r = cannula([
        "view".as_ref(),
        thin.as_os_str(),
        "-o".as_ref(),
        html.as_os_str(),
    ]);
    assert_eq!((r.code, r.stdout.as_str()), (Some(1), ""), "{}", r.stderr);
    assert!(
        r.stderr.starts_with(&format!(
            "error: {}: loads.tip_moment: this load's bending number is Θ = 8.371e3 rad (of \
             1.226e4 rad for all the loads",
            thin.display()
        )),
        "{}",
        r.stderr
    );
    assert!(!html.exists());
    // The file's rotations of more than a turn are warned about first.
    let csv = dir.path().join("csv");
    let gravity = repro("loads_huge_gravity_slow_failure.toml");
    let r = cannula([
        "ftl".as_ref(),
        gravity.as_os_str(),
        "--csv".as_ref(),
        csv.as_os_str(),
    ]);
    assert_eq!((r.code, r.stdout.as_str()), (Some(1), ""), "{}", r.stderr);
    let last = r.stderr.lines().last().unwrap();
    assert!(
        last.starts_with(&format!(
            "error: {}: deployment step 7 of 23 (t = 0.3043): loads.gravity: under its loads \
             this configuration would need 5.980e4 Runge–Kutta steps per integration",
            gravity.display()
        )),
        "{last}"
    );
    assert!(!csv.exists());
    assert_fails_cleanly(
        "solve",
        &data("loads_work_bound.toml"),
        "--csv",
        &out,
        &[],
        "",
        &[
            "loads_work_bound.toml: the loaded boundary value problem did not converge: the continuation in the load reached ",
            "the 2000000 Runge–Kutta steps a loaded solve may integrate are spent (docs/limits.md)",
        ],
    );
}

fn json(args: &[&std::ffi::OsStr]) -> Value {
    let r = cannula(args);
    assert!(r.ok, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

#[test]
fn ftl_says_when_its_steps_are_too_coarse_to_rule_snaps_out() {
    let f = repro("ftl_coarse_snap_missed_2.toml");
    let r = cannula(["ftl".as_ref(), f.as_os_str()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.contains("snaps: 3 — the solution JUMPED"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("the steps are too coarse to rule out other snaps at 5 of 6 steps"),
        "{}",
        r.stdout
    );
    let v = json(&["ftl".as_ref(), f.as_os_str(), "--json".as_ref()]);
    assert_eq!(v["snaps"].as_array().unwrap().len(), 3);
    assert_eq!(v["unresolved_steps"], serde_json::json!([1, 2, 4, 5, 6]));
    // A file whose steps are fine enough has no `unresolved_steps` (its report is as it was).
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper-pair.toml");
    let v = json(&["ftl".as_ref(), paper.as_os_str(), "--json".as_ref()]);
    assert!(v.get("unresolved_steps").is_none(), "{v}");
}

#[test]
fn optimize_marks_a_baseline_that_snaps_as_excluded() {
    let f = data("optimize_plan_snaps.toml");
    let args = [
        "optimize",
        "--budget",
        "6",
        "--steps",
        "12",
        "--samples",
        "30",
        "--knots",
        "1",
        "--seed",
        "1",
        "--quiet",
    ];
    let mut with_file: Vec<&std::ffi::OsStr> = vec![args[0].as_ref(), f.as_os_str()];
    with_file.extend(args[1..].iter().map(std::ffi::OsStr::new));
    let r = cannula(&with_file);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.contains(
            "    EXCLUDED: it snaps at t = 0.8937: a deployment that snaps is no candidate, so \
             the result may be worse than this E (docs/optimize.md)"
        ),
        "{}",
        r.stdout
    );
    with_file.push("--json".as_ref());
    let v = json(&with_file);
    let b = &v["baseline"];
    assert_eq!(b["plan_excluded"], "snaps at t = 0.8937");
    assert_eq!(b["together_excluded"], Value::Null);
    assert!(v["ftl_error"].as_f64().unwrap() > b["plan"].as_f64().unwrap());
    assert!(v["ftl_error"].as_f64().unwrap() <= b["together"].as_f64().unwrap());
}

#[test]
fn an_unstable_equilibrium_warning_says_what_was_tried() {
    let f = data("unstable_only.toml");
    let r = cannula(["solve".as_ref(), f.as_os_str()]);
    assert!(r.ok, "{}", r.stderr);
    let warning = r
        .stderr
        .lines()
        .find(|l| l.contains("no stable equilibrium was found"))
        .unwrap_or_else(|| panic!("{}", r.stderr));
    assert!(
        warning.contains(
            "Tried: Newton from the default start, then from 17 starts at the minima of the \
             residual on a scan of the relative tip angles (a second scan, up to 16 times as \
             fine, where the first found no stable equilibrium)."
        ),
        "{warning}"
    );
}
