//! Bad input files: every error names the file, the key and the problem.

use cannula::io::{load, parse_str, Format, InputError};

const FILE: &str = "robot.toml";

/// A valid two-tube file; tests replace parts of it.
const BASE: &str = r#"
[[tubes]]
name = "inner"
length = 0.3
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[[tubes]]
name = "outer"
length = 0.3
curvature = 12.0
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692

[configuration]
extension = [0.1, 0.1]
rotation = [0.0, 2.792526803190927]
"#;

fn toml_err(text: &str) -> InputError {
    parse_str(text, Format::Toml, FILE).expect_err("the file should be rejected")
}

fn json_err(text: &str) -> InputError {
    parse_str(text, Format::Json, "robot.json").expect_err("the file should be rejected")
}

fn toml_msg(text: &str) -> String {
    let m = toml_err(text).to_string();
    assert!(
        m.starts_with("robot.toml: "),
        "message does not name the file: {m}"
    );
    m
}

/// One tube with the given body lines, plus optional extra tables.
fn one_tube(body: &str, rest: &str) -> String {
    format!("[[tubes]]\n{body}\n{rest}")
}

const TUBE: &str =
    "length = 0.3\ncurvature = 12\nbending_stiffness = 1\ntorsional_stiffness = 0.77";

#[test]
fn base_file_is_valid() {
    let f = parse_str(BASE, Format::Toml, FILE).unwrap();
    assert_eq!(f.robot.len(), 2);
    assert_eq!(f.robot.tubes()[1].name.as_deref(), Some("outer"));
    assert!(f.configuration.is_some());
    assert!(f.deployment.is_none());
}

#[test]
fn curved_length_longer_than_length() {
    let text = BASE.replacen(
        "name = \"outer\"\nlength = 0.3\n",
        "name = \"outer\"\nlength = 0.3\ncurved_length = 0.4\n",
        1,
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[2].curved_length: 0.4 is longer than the tube's length 0.3"
    );
    match toml_err(&text) {
        InputError::Model { file, .. } => assert_eq!(file, FILE),
        e => panic!("unexpected variant {e:?}"),
    }
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    // Line 5 is `curvature = = 12.0`; the second `=` is at column 13.
    let text = BASE.replacen("curvature = 12.0", "curvature = = 12.0", 1);
    let m = toml_msg(&text);
    assert!(
        m.starts_with("robot.toml: line 5, column 13: TOML syntax error: "),
        "{m}"
    );
    assert!(!m.contains('\n'), "one line: {m}");
    match toml_err(&text) {
        InputError::Syntax {
            line,
            column,
            format,
            ..
        } => {
            assert_eq!((line, column, format), (Some(5), Some(13), Format::Toml));
        }
        e => panic!("unexpected variant {e:?}"),
    }
}

#[test]
fn toml_syntax_error_on_a_later_line() {
    let text = format!("{BASE}\n[deployment\nsteps = 3\n");
    let m = toml_msg(&text);
    let line = BASE.lines().count() + 2;
    assert!(
        m.starts_with(&format!("robot.toml: line {line}, column ")),
        "{m}"
    );
    assert!(m.contains("TOML syntax error: "), "{m}");
}

#[test]
fn toml_duplicate_key_is_a_syntax_error() {
    let text = one_tube(&format!("{TUBE}\nlength = 0.2"), "");
    let m = toml_msg(&text);
    assert!(
        m.starts_with("robot.toml: line 6, column 1: TOML syntax error: "),
        "{m}"
    );
    assert!(m.contains("duplicate key"), "{m}");
}

#[test]
fn json_syntax_error_gives_line_and_column() {
    let text = "{\n  \"tubes\": [\n    {\"length\": 0.3,, \"curvature\": 1}\n  ]\n}\n";
    let e = json_err(text);
    let m = e.to_string();
    assert!(
        m.starts_with("robot.json: line 3, column 20: JSON syntax error: "),
        "{m}"
    );
    assert!(!m.contains(" at line "), "position repeated: {m}");
    match e {
        InputError::Syntax {
            line,
            column,
            format,
            ..
        } => {
            assert_eq!((line, column, format), (Some(3), Some(20), Format::Json));
        }
        e => panic!("unexpected variant {e:?}"),
    }
}

#[test]
fn json_duplicate_key_is_rejected() {
    let text = r#"{"tubes": [{"length": 0.3, "length": 0.2, "curvature": 1,
        "bending_stiffness": 1, "torsional_stiffness": 1}]}"#;
    let m = json_err(text).to_string();
    assert!(m.starts_with("robot.json: line 1, column "), "{m}");
    assert!(
        m.contains("JSON syntax error: duplicate key `length`"),
        "{m}"
    );
}

#[test]
fn unknown_tube_key() {
    let text = one_tube(&TUBE.replace("curvature", "curvatur"), "");
    let m = toml_msg(&text);
    assert!(
        m.starts_with("robot.toml: tubes[1]: unknown key `curvatur` (known keys: name, length, curved_length, curvature,"),
        "{m}"
    );
    match toml_err(&text) {
        InputError::Invalid { key, problem, .. } => {
            assert_eq!(key, "tubes[1]");
            assert!(problem.contains("`curvatur`"));
        }
        e => panic!("unexpected variant {e:?}"),
    }
}

#[test]
fn unknown_key_in_second_tube_and_elsewhere() {
    let text = BASE.replacen("name = \"outer\"", "name = \"outer\"\ncolour = \"red\"", 1);
    assert!(toml_msg(&text).starts_with("robot.toml: tubes[2]: unknown key `colour`"));

    let text = format!("{BASE}extensions = [1]\n");
    assert!(toml_msg(&text).starts_with("robot.toml: configuration: unknown key `extensions` (known keys: extension, rotation, actuator_rotation)"));

    let text = format!("robots = 1\n{BASE}");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: unknown top-level key `robots` (known keys: tubes, configuration, deployment, loads, friction, optimize, units)"
    );
}

#[test]
fn missing_key() {
    let text = one_tube(&TUBE.replace("length = 0.3\n", ""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: missing key `length`"
    );
    let text = one_tube(&TUBE.replace("curvature = 12\n", ""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: missing key `curvature`"
    );
    let text = one_tube(&TUBE.replace("torsional_stiffness = 0.77", ""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: missing key `torsional_stiffness`"
    );
    assert_eq!(
        toml_msg("[configuration]\nextension = [0.1]\nrotation = [0]\n"),
        "robot.toml: missing key `tubes`"
    );
    assert_eq!(toml_msg(""), "robot.toml: missing key `tubes`");
    let text = one_tube(TUBE, "[configuration]\nrotation = [0]\n");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration: missing key `extension`"
    );
}

#[test]
fn no_tubes() {
    assert_eq!(
        toml_msg("tubes = []\n"),
        "robot.toml: tubes: a robot needs at least one tube"
    );
    assert_eq!(
        toml_msg("tubes = 3\n"),
        "robot.toml: tubes: must be an array of tables ([[tubes]]), got a number"
    );
}

#[test]
fn rotation_both_or_neither() {
    let both = format!("{BASE}actuator_rotation = [0.0, 0.0]\n");
    let m = toml_msg(&both);
    assert!(
        m.starts_with(
            "robot.toml: configuration: give exactly one of `rotation` and `actuator_rotation`"
        ),
        "{m}"
    );
    assert!(m.contains("not both"), "{m}");

    let neither = BASE.replacen("rotation = [0.0, 2.792526803190927]\n", "", 1);
    let m = toml_msg(&neither);
    assert!(
        m.starts_with(
            "robot.toml: configuration: give exactly one of `rotation` and `actuator_rotation`"
        ),
        "{m}"
    );
    assert!(m.contains("neither"), "{m}");
}

#[test]
fn wrong_number_of_joint_values() {
    let text = BASE.replacen("extension = [0.1, 0.1]", "extension = [0.1, 0.1, 0.1]", 1);
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.extension: has 3 values but there are 2 tubes"
    );
    let text = BASE.replacen("rotation = [0.0, 2.792526803190927]", "rotation = [0.0]", 1);
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.rotation: has 1 values but there are 2 tubes"
    );
}

#[test]
fn extension_longer_than_tube() {
    let text = BASE.replacen("extension = [0.1, 0.1]", "extension = [0.1, 0.5]", 1);
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.extension[2]: 0.5 is more than the tube's length 0.3"
    );
}

#[test]
fn non_positive_stiffness() {
    let text = one_tube(
        &TUBE.replace("bending_stiffness = 1", "bending_stiffness = 0"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].bending_stiffness: must be positive, got 0"
    );
    let text = one_tube(
        &TUBE.replace("torsional_stiffness = 0.77", "torsional_stiffness = -2.5"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].torsional_stiffness: must be positive, got -2.5"
    );
    let text = one_tube(&TUBE.replace("length = 0.3", "length = 0"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].length: must be positive, got 0"
    );
}

#[test]
fn non_finite_numbers() {
    let text = one_tube(&TUBE.replace("curvature = 12", "curvature = inf"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].curvature: must be a finite number, got inf"
    );
    let text = one_tube(&TUBE.replace("length = 0.3", "length = -inf"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].length: must be a finite number, got -inf"
    );
    let text = one_tube(
        &TUBE.replace("bending_stiffness = 1", "bending_stiffness = nan"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].bending_stiffness: must be a finite number, got nan"
    );
    let text = BASE.replacen(
        "rotation = [0.0, 2.792526803190927]",
        "rotation = [0.0, nan]",
        1,
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.rotation[2]: must be a finite number, got nan"
    );
    let text = one_tube(TUBE, "[configuration]\nextension = [inf]\nrotation = [0]\n");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.extension[1]: must be a finite number, got inf"
    );
}

#[test]
fn wrong_types() {
    let text = one_tube(&TUBE.replace("length = 0.3", "length = \"0.3\""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].length: must be a number, got a string"
    );
    let text = one_tube(&format!("{TUBE}\nname = 3"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].name: must be a string, got a number"
    );
    let text = one_tube(TUBE, "[configuration]\nextension = 0.1\nrotation = [0]\n");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.extension: must be an array of numbers, got a number"
    );
    let text = one_tube(
        TUBE,
        "[configuration]\nextension = [true]\nrotation = [0]\n",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: configuration.extension[1]: must be a number, got a boolean"
    );
    let text = one_tube(&TUBE.replace("length = 0.3", "length = 1979-05-27"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].length: must be a number, got a date-time"
    );
    let m = json_err(r#"{"tubes": [{"length": null}]}"#).to_string();
    assert_eq!(m, "robot.json: tubes[1].length: must be a number, got null");
    assert_eq!(
        json_err(r#"[1, 2]"#).to_string(),
        "robot.json: must be a table of keys, got an array"
    );
}

#[test]
fn integers_are_accepted_as_numbers() {
    let text = one_tube(
        "length = 1\ncurvature = 2\nbending_stiffness = 3\ntorsional_stiffness = 4",
        "[configuration]\nextension = [1]\nrotation = [0]\n",
    );
    let f = parse_str(&text, Format::Toml, FILE).unwrap();
    let t = &f.robot.tubes()[0];
    let c = t.precurvature.constant_form().unwrap();
    assert_eq!(
        (t.length, c.curved_length, c.curvature, c.torsion),
        (1.0, 1.0, 2.0, 0.0)
    );
    assert_eq!((t.bending_stiffness, t.torsional_stiffness), (3.0, 4.0));
    assert_eq!(f.configuration.unwrap().extension, vec![1.0]);
}

#[test]
fn cannot_nest() {
    let text = BASE
        .replacen(
            "name = \"inner\"",
            "name = \"inner\"\nouter_diameter = 0.002\ninner_diameter = 0.001",
            1,
        )
        .replacen(
            "name = \"outer\"",
            "name = \"outer\"\nouter_diameter = 0.003\ninner_diameter = 0.0015",
            1,
        );
    let m = toml_msg(&text);
    assert_eq!(
        m,
        "robot.toml: tubes[1].outer_diameter: 0.002 is not below the inner diameter 0.0015 of tubes[2]; the tubes cannot nest"
    );
    // Equal diameters cannot nest either; a clearance can.
    let equal = text.replacen("inner_diameter = 0.0015", "inner_diameter = 0.002", 1);
    assert!(toml_msg(&equal).contains("cannot nest"));
    let ok = text.replacen("inner_diameter = 0.0015", "inner_diameter = 0.0021", 1);
    parse_str(&ok, Format::Toml, FILE).unwrap();
}

const MATERIAL: &str =
    "length = 0.3\ncurvature = 12\nyoungs_modulus = 50e9\npoisson_ratio = 0.3\nouter_diameter = 0.002\ninner_diameter = 0.0016";

#[test]
fn material_stiffness() {
    let f = parse_str(&one_tube(MATERIAL, ""), Format::Toml, FILE).unwrap();
    let t = &f.robot.tubes()[0];
    let i = std::f64::consts::PI * (0.002f64.powi(4) - 0.0016f64.powi(4)) / 64.0;
    let g = 50e9 / (2.0 * 1.3);
    assert!((t.bending_stiffness - 50e9 * i).abs() <= 1e-12 * t.bending_stiffness);
    assert!((t.torsional_stiffness - g * 2.0 * i).abs() <= 1e-12 * t.torsional_stiffness);
    assert_eq!(
        (t.outer_diameter, t.inner_diameter),
        (Some(0.002), Some(0.0016))
    );

    let with_g = MATERIAL.replace("poisson_ratio = 0.3", "shear_modulus = 20e9");
    let f = parse_str(&one_tube(&with_g, ""), Format::Toml, FILE).unwrap();
    assert!((f.robot.tubes()[0].torsional_stiffness - 20e9 * 2.0 * i).abs() < 1e-12);
}

#[test]
fn mixing_stiffness_kinds_is_an_error() {
    let text = one_tube(&format!("{MATERIAL}\nbending_stiffness = 1"), "");
    let m = toml_msg(&text);
    assert!(
        m.starts_with("robot.toml: tubes[1]: give the stiffness either directly"),
        "{m}"
    );
    assert!(
        m.contains("not both; found `bending_stiffness` and `youngs_modulus`"),
        "{m}"
    );
}

#[test]
fn poisson_ratio_and_shear_modulus_both() {
    let text = one_tube(&format!("{MATERIAL}\nshear_modulus = 2e10"), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: give `poisson_ratio` or `shear_modulus`, not both"
    );
}

#[test]
fn material_missing_and_bad_values() {
    let text = one_tube(&MATERIAL.replace("outer_diameter = 0.002\n", ""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: missing key `outer_diameter` (needed with `youngs_modulus`)"
    );
    let text = one_tube(&MATERIAL.replace("poisson_ratio = 0.3\n", ""), "");
    assert!(toml_msg(&text)
        .starts_with("robot.toml: tubes[1]: missing key `poisson_ratio` (or `shear_modulus`)"));
    let text = one_tube(&MATERIAL.replace("youngs_modulus = 50e9\n", ""), "");
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1]: missing key `youngs_modulus` (needed with `poisson_ratio`)"
    );
    let text = one_tube(
        &MATERIAL.replace("youngs_modulus = 50e9", "youngs_modulus = -1"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].youngs_modulus: must be positive, got -1"
    );
    let text = one_tube(
        &MATERIAL.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].poisson_ratio: must be in (-1, 0.5], got 0.7"
    );
    let text = one_tube(
        &MATERIAL.replace("inner_diameter = 0.0016", "inner_diameter = 0.003"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].inner_diameter: 0.003 is not below the outer diameter 0.002"
    );
    let text = one_tube(
        &MATERIAL.replace("outer_diameter = 0.002", "outer_diameter = 0"),
        "",
    );
    assert_eq!(
        toml_msg(&text),
        "robot.toml: tubes[1].outer_diameter: must be positive, got 0"
    );
    let text = one_tube("length = 0.3\ncurvature = 1", "");
    assert!(toml_msg(&text)
        .starts_with("robot.toml: tubes[1]: missing stiffness: give `bending_stiffness`"));
}

const DEPLOYMENT: &str = r#"
[deployment]
steps = 20
samples = 50

[[deployment.waypoints]]
t = 0.0
extension = [0.0, 0.0]
rotation = [0.0, 2.792526803190927]

[[deployment.waypoints]]
t = 1
extension = [0.1, 0.1]
rotation = [0.0, 2.792526803190927]
"#;

#[test]
fn deployment_is_read() {
    let f = parse_str(&format!("{BASE}{DEPLOYMENT}"), Format::Toml, FILE).unwrap();
    let d = f.deployment.unwrap();
    assert_eq!((d.steps, d.samples, d.waypoints.len()), (20, 50, 2));
    assert_eq!(d.waypoints[1].t, 1.0);
    assert_eq!(d.waypoints[1].configuration.extension, vec![0.1, 0.1]);
}

#[test]
fn deployment_errors() {
    let with = |from: &str, to: &str| format!("{BASE}{}", DEPLOYMENT.replacen(from, to, 1));
    assert_eq!(
        toml_msg(&with("steps = 20", "steps = 0")),
        "robot.toml: deployment.steps: must be a positive integer, got 0"
    );
    assert_eq!(
        toml_msg(&with("steps = 20", "steps = 2.5")),
        "robot.toml: deployment.steps: must be a positive integer, got 2.5"
    );
    assert_eq!(
        toml_msg(&with("samples = 50", "samples = \"many\"")),
        "robot.toml: deployment.samples: must be a positive integer, got a string"
    );
    assert_eq!(
        toml_msg(&with("samples = 50", "samples = 1")),
        "robot.toml: deployment.samples: must be at least 2, got 1"
    );
    assert_eq!(
        toml_msg(&with("steps = 20\n", "")),
        "robot.toml: deployment: missing key `steps`"
    );
    assert_eq!(
        toml_msg(&with("samples = 50", "samples = 50\nstep = 3")),
        "robot.toml: deployment: unknown key `step` (known keys: steps, samples, waypoints)"
    );
    assert_eq!(
        toml_msg(&with("t = 1\n", "t = 0.5\n")),
        "robot.toml: deployment.waypoints[2].t: the last waypoint must be at t = 1, got 0.5"
    );
    assert_eq!(
        toml_msg(&with("t = 0.0\n", "t = 0.1\n")),
        "robot.toml: deployment.waypoints[1].t: the first waypoint must be at t = 0, got 0.1"
    );
    assert_eq!(
        toml_msg(&with("t = 1\n", "t = 1.5\n")),
        "robot.toml: deployment.waypoints[2].t: must be a number in [0, 1], got 1.5"
    );
    assert_eq!(
        toml_msg(&with("extension = [0.1, 0.1]", "extension = [0.1, 0.4]")),
        "robot.toml: deployment.waypoints[2].extension[2]: 0.4 is more than the tube's length 0.3"
    );
    assert_eq!(
        toml_msg(&with("extension = [0.1, 0.1]", "extension = [0.1]")),
        "robot.toml: deployment.waypoints[2].extension: has 1 values but there are 2 tubes"
    );
    let m = toml_msg(&with(
        "extension = [0.1, 0.1]\nrotation = [0.0, 2.792526803190927]",
        "extension = [0.1, 0.1]\nactuator_rotation = [0.0, 2.792526803190927]",
    ));
    assert_eq!(
        m,
        "robot.toml: deployment.waypoints[2].actuator_rotation: every waypoint must give the same rotation input; waypoints[1] gives `rotation`"
    );
    let m = toml_msg(&with("t = 1\n", "t = 1\nactuator_rotation = [0, 0]\n"));
    assert!(
        m.starts_with("robot.toml: deployment.waypoints[2]: give exactly one of `rotation` and `actuator_rotation`"),
        "{m}"
    );
    let m = toml_msg(&with("t = 0.0\n", "t = 0.0\nspeed = 1\n"));
    assert!(
        m.starts_with("robot.toml: deployment.waypoints[1]: unknown key `speed`"),
        "{m}"
    );
    let one = format!(
        "{BASE}\n[deployment]\nsteps = 2\nsamples = 5\n[[deployment.waypoints]]\nt = 0\nextension = [0, 0]\nrotation = [0, 0]\n"
    );
    assert_eq!(
        toml_msg(&one),
        "robot.toml: deployment.waypoints: needs at least two waypoints (t = 0 and t = 1), got 1"
    );
    let three = format!(
        "{BASE}{DEPLOYMENT}\n[[deployment.waypoints]]\nt = 0.5\nextension = [0.1, 0.1]\nrotation = [0, 0]\n"
    );
    // The third waypoint's t = 0.5 comes after the second's t = 1.
    let m = toml_msg(&three);
    assert!(
        m.starts_with("robot.toml: deployment.waypoints[3].t: 0.5 does not come after the previous waypoint's t = 1"),
        "{m}"
    );
}

#[test]
fn json_with_the_same_structure() {
    let text = r#"{
  "tubes": [
    {"name": "inner", "length": 0.3, "curvature": 12, "bending_stiffness": 1, "torsional_stiffness": 0.7692307692307692},
    {"name": "outer", "length": 0.3, "curvature": 12, "bending_stiffness": 1, "torsional_stiffness": 0.7692307692307692}
  ],
  "configuration": {"extension": [0.1, 0.1], "rotation": [0.0, 2.792526803190927]}
}"#;
    let json = parse_str(text, Format::Json, "robot.json").unwrap();
    let toml = parse_str(BASE, Format::Toml, FILE).unwrap();
    assert_eq!(json, toml);

    let bad = text.replacen("\"curvature\": 12,", "\"curvatur\": 12,", 1);
    let m = json_err(&bad).to_string();
    assert!(
        m.starts_with("robot.json: tubes[1]: unknown key `curvatur` (known keys: "),
        "{m}"
    );
    let bad = text.replacen("[0.1, 0.1]", "[0.1, 0.5]", 1);
    assert_eq!(
        json_err(&bad).to_string(),
        "robot.json: configuration.extension[2]: 0.5 is more than the tube's length 0.3"
    );
}

#[test]
fn load_picks_the_format_by_extension_or_content() {
    let dir = std::env::temp_dir().join(format!("cannula-input-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = r#"{"tubes": [{"length": 0.3, "curvature": 1, "bending_stiffness": 1, "torsional_stiffness": 1}]}"#;
    let toml = one_tube(TUBE, "");
    for (name, text) in [
        ("a.toml", toml.as_str()),
        ("a.json", json),
        ("a.txt", json),
        ("b.cfg", toml.as_str()),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let f = load(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(f.robot.len(), 1);
    }
    // A JSON file named .toml is read as TOML and the error says so.
    let p = dir.join("wrong.toml");
    std::fs::write(&p, json).unwrap();
    let m = load(&p).unwrap_err().to_string();
    assert!(
        m.starts_with(&format!("{}: line 1, column ", p.display())),
        "{m}"
    );
    assert!(m.contains("TOML syntax error"), "{m}");

    let missing = dir.join("missing.toml");
    let e = load(&missing).unwrap_err();
    assert!(matches!(e, InputError::Read { .. }));
    let m = e.to_string();
    assert!(
        m.starts_with(&format!("{}: cannot read the file: ", missing.display())),
        "{m}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
