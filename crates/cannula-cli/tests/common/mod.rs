//! Helpers for running the built `cannula` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// Exit status, standard output and standard error of one run.
pub struct Run {
    pub ok: bool,
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

pub fn cannula<I, S>(args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(args)
        .output()
        .expect("run cannula");
    Run {
        ok: out.status.success(),
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).expect("UTF-8 stdout"),
        stderr: String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    }
}

/// Runs `cannula solve FILE --json [extra...]` and parses the JSON.
pub fn solve_json(file: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args: Vec<std::ffi::OsString> = vec!["solve".into(), file.into(), "--json".into()];
    args.extend(extra.iter().map(|s| s.into()));
    let r = cannula(&args);
    assert!(r.ok, "cannula solve failed: {}", r.stderr);
    assert!(
        !r.stdout.contains("NaN") && !r.stdout.contains("Infinity"),
        "NaN in output"
    );
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

/// Writes `text` to `name` in `dir`.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

pub fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

/// A file with one circular tube of curvature `k`, at extension `l` and base angle `theta`.
pub fn single_tube(k: f64, l: f64, theta: f64) -> String {
    format!(
        "[[tubes]]\nname = \"only\"\nlength = 0.3\ncurvature = {k:?}\nbending_stiffness = 1.0\n\
         torsional_stiffness = 0.7692307692307692\n\n[configuration]\nextension = [{l:?}]\nrotation = [{theta:?}]\n"
    )
}

/// The two-tube pair of the paper at 0.10 m, 160°.
pub const PAIR: &str = r#"
[[tubes]]
name = "inner"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[[tubes]]
name = "outer"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[configuration]
extension = [0.10, 0.10]
rotation = [0.0, 2.792526803190927]
"#;

/// A fresh temporary folder.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// The paper's two tubes (κ = 12 1/m, EI = 1 N·m², GJ = EI/1.3), without joint values.
pub const TUBES: &str = r#"
[[tubes]]
name = "inner"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[[tubes]]
name = "outer"
length = 0.30
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692
"#;

/// Runs `cannula COMMAND FILE OUTPUT_FLAG OUTPUT [extra]` (summary and --json) and checks:
/// exit status 1, empty stdout, one line `error: <prefix>...` on stderr containing each of
/// `parts`, and nothing at OUTPUT.
pub fn assert_fails_cleanly(
    command: &str,
    f: &Path,
    output_flag: &str,
    output: &Path,
    extra: &[&str],
    prefix: &str,
    parts: &[&str],
) {
    for json in [false, true] {
        let mut args: Vec<String> = vec![
            command.into(),
            f.to_str().unwrap().into(),
            output_flag.into(),
            output.to_str().unwrap().into(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        if json {
            args.push("--json".into());
        }
        let r = cannula(&args);
        assert!(!r.ok, "accepted:\n{}", r.stdout);
        assert_eq!(r.code, Some(1));
        assert_eq!(r.stdout, "", "something on stdout");
        assert!(
            r.stderr.starts_with(&format!("error: {prefix}")),
            "{}",
            r.stderr
        );
        assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
        for p in parts {
            assert!(r.stderr.contains(p), "{p:?} not in {}", r.stderr);
        }
        assert!(!output.exists(), "output written at {}", output.display());
    }
}
