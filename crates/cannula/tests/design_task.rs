//! Design task files: defaults, and every bad value named with its file and key.

use cannula::io::{parse_task_str, Format};

const TUBE: &str =
    "length = 0.3\ncurvature = 10.0\nbending_stiffness = 1.0\ntorsional_stiffness = 0.77\n";

fn task(extra: &str) -> String {
    format!("[[catalog]]\nname = \"a\"\n{TUBE}\n[target]\npoint = [0.0, 0.01, 0.1]\n{extra}")
}

fn err(text: &str) -> String {
    parse_task_str(text, Format::Toml, "task.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn defaults_and_json() {
    let t = parse_task_str(&task(""), Format::Toml, "task.toml").unwrap();
    assert_eq!(t.target.tolerance, 1e-3);
    assert_eq!(t.target.direction, None);
    assert_eq!(t.target.direction_tolerance, 0.1);
    assert_eq!(t.design.max_tubes, 2);
    assert_eq!(t.design.clearance, 0.0);
    assert_eq!(t.design.stability_margin, 0.25);
    assert_eq!((t.design.steps, t.design.samples), (200, 500));
    let json = r#"{"catalog": [{"name": "a", "length": 0.3, "curvature": 10, "bending_stiffness": 1,
        "torsional_stiffness": 0.77}], "target": {"point": [0, 0, 0.1], "direction": [0, 0, 2]},
        "obstacles": [{"center": [0, 0, 0.05], "radius": 0.01}],
        "lumen": {"centreline": [[0, 0, 0], [0, 0, 0.2]], "radius": 0.005},
        "design": {"clearance": 0.001, "max_tubes": 3}}"#;
    let t = parse_task_str(json, Format::Json, "task.json").unwrap();
    assert_eq!(t.target.direction.unwrap().z, 1.0, "normalised");
    assert_eq!(t.obstacles.len(), 1);
    assert_eq!(t.lumen.unwrap().centreline.len(), 2);
    assert_eq!(t.design.max_tubes, 3);
}

#[test]
fn bad_values_are_named() {
    let cases: Vec<(String, &str)> = vec![
        (task("extra = 1\n"), "task.toml: target: unknown key `extra`"),
        (task("[colour]\n"), "task.toml: unknown top-level key `colour`"),
        (format!("[[catalog]]\n{TUBE}\n[target]\npoint = [0, 0, 0.1]\n"), "task.toml: catalog[1]: missing key `name`"),
        (format!("[[catalog]]\nname = \"a\"\n{TUBE}\n[[catalog]]\nname = \"a\"\n{TUBE}\n[target]\npoint = [0, 0, 0.1]\n"), "task.toml: catalog[2].name: `a` is already the name of catalog[1]"),
        ("[[catalog]]\nname = \"a\"\nlength = -0.3\ncurvature = 1.0\nbending_stiffness = 1.0\ntorsional_stiffness = 0.77\n[target]\npoint = [0, 0, 0.1]\n".to_string(), "task.toml: catalog[1].length: must be positive"),
        ("[[catalog]]\nname = \"a\"\nlength = 0.3\nbending_stiffness = 1.0\ntorsional_stiffness = 0.77\n[target]\npoint = [0, 0, 0.1]\n".to_string(), "task.toml: catalog[1]: missing key `curvature`"),
        (format!("[[catalog]]\nname = \"a\"\n{TUBE}"), "task.toml: missing key `target`"),
        (format!("[[catalog]]\nname = \"a\"\n{TUBE}\n[target]\npoint = [0, 0]\n"), "task.toml: target.point: must be an array of three numbers"),
        (task("direction = [0, 0, 0]\n"), "task.toml: target.direction: must not be the zero vector"),
        (task("tolerance = 0\n"), "task.toml: target.tolerance: must be positive"),
        (task("direction_tolerance = 0.2\n"), "task.toml: target.direction_tolerance: is given without `direction`"),
        (task("[[obstacles]]\ncenter = [0, 0, 0.05]\nradius = -1\n"), "task.toml: obstacles[1].radius: must be positive"),
        (task("[[obstacles]]\ncentre = [0, 0, 0.05]\nradius = 1\n"), "task.toml: obstacles[1]: unknown key `centre`"),
        (task("[lumen]\ncentreline = [[0, 0, 0]]\nradius = 0.01\n"), "task.toml: lumen.centreline: needs at least two points"),
        (task("[lumen]\ncentreline = [[0, 0, 0], [0, 0]]\nradius = 0.01\n"), "task.toml: lumen.centreline[2]: must be a point"),
        (task("[design]\nmax_tubes = 5\n"), "task.toml: design.max_tubes: must be 1, 2, 3 or 4 (4 for keyed sets only), got 5"),
        (task("[design]\nmax_tubes = 0\n"), "task.toml: design.max_tubes: must be a positive integer"),
        (task("[design]\nclearance = -0.001\n"), "task.toml: design.clearance: must not be negative"),
        (task("[design]\nstability_margin = 3\n"), "task.toml: design.stability_margin: must be in [0, π²/4"),
        ("[target\n".to_string(), "task.toml: line 1, column"),
    ];
    for (text, want) in cases {
        let got = err(&text);
        assert!(got.starts_with(want), "got `{got}`, want `{want}…`");
    }
}
