//! Every example file under `examples/` loads (design tasks, `*-task.toml`, as tasks) and,
//! when it has a configuration, solves through the CLI.

mod common;

use std::path::PathBuf;

use common::*;

fn examples() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "json"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    files
}

#[test]
fn every_example_loads_and_solves() {
    let files = examples();
    if files.is_empty() {
        eprintln!("no example files under examples/");
    }
    for f in files {
        if f.file_name()
            .is_some_and(|n| n.to_string_lossy().ends_with("-task.toml"))
        {
            // A design task (docs/design.md), not a robot: it must load as one.
            cannula::io::load_task(&f).unwrap_or_else(|e| panic!("{e}"));
            continue;
        }
        let input = cannula::io::load(&f).unwrap_or_else(|e| panic!("{e}"));
        if input.configuration.is_none() {
            continue;
        }
        let v = solve_json(&f, &["--points", "11"]);
        let tip = numbers(&v["tip_position"]);
        assert_eq!(tip.len(), 3, "{}", f.display());
        assert_eq!(numbers(&v["backbone"]["s"]).len(), 11, "{}", f.display());
        assert_eq!(
            v["base_twist"].as_array().unwrap().len(),
            input.robot.len(),
            "{}",
            f.display()
        );
        let r = cannula(["solve".as_ref(), f.as_os_str()]);
        assert!(r.ok, "{}: {}", f.display(), r.stderr);
        assert!(r.stdout.contains("tip position (mm):"));
    }
}
