//! The `[units]` table (docs/file-format.md "Units"): a file in degrees reads to exactly the
//! scenario of the file in radians that holds `x.to_radians()`, every angle key is
//! converted, radians above a turn warn, and bad tables are errors naming `units…`.

use cannula::ftl::analyze;
use cannula::io::{
    parse_str, parse_task_str, read_str, read_task_str, AngleUnit, Format, InputError,
    InputWarning, TASK_TOP_KEYS, TOP_KEYS,
};
use cannula::{Rotation, SolverOptions};

const TUBES: &str = r#"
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

/// A file with angles `a` (configuration), `b`, `c` (the two waypoints) and an
/// `[optimize]` excursion `x`, every angle written by `show`.
fn file(header: &str, key: &str, a: [f64; 2], b: [f64; 2], c: [f64; 2], x: f64) -> String {
    let show = |v: [f64; 2]| format!("[{:?}, {:?}]", v[0], v[1]);
    format!(
        "{header}{TUBES}\n[configuration]\nextension = [0.10, 0.08]\n{key} = {}\n\n\
         [deployment]\nsteps = 24\nsamples = 40\n\
         [[deployment.waypoints]]\nt = 0.0\nextension = [0.0, 0.0]\n{key} = {}\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.10, 0.08]\n{key} = {}\n\n\
         [optimize]\nmax_rotation_excursion = {x:?}\n",
        show(a),
        show(b),
        show(c)
    )
}

fn rad(v: [f64; 2]) -> [f64; 2] {
    v.map(f64::to_radians)
}

#[test]
fn top_level_keys_list_units() {
    assert!(TOP_KEYS.contains(&"units"));
    assert!(TASK_TOP_KEYS.contains(&"units"));
}

#[test]
fn a_file_in_degrees_reads_as_the_same_file_in_radians() {
    let (a, b, c, x) = ([0.0, 160.0], [-37.5, 0.25], [12.0, 179.0], 45.0);
    for key in ["rotation", "actuator_rotation"] {
        let degrees = file("[units]\nangle = \"degree\"\n", key, a, b, c, x);
        let radians = file("", key, rad(a), rad(b), rad(c), x.to_radians());
        let d = read_str(&degrees, Format::Toml, "deg.toml").unwrap();
        let r = read_str(&radians, Format::Toml, "rad.toml").unwrap();
        assert_eq!(d.units.angle, AngleUnit::Degree);
        assert_eq!(r.units.angle, AngleUnit::Radian);
        assert!(d.warnings.is_empty() && r.warnings.is_empty());
        // The whole scenario, every number bit for bit.
        assert_eq!(d.value, r.value, "{key}");
        let config = d.value.configuration.as_ref().unwrap();
        assert_eq!(config.rotation.key(), key);
        assert_eq!(config.rotation.values()[1], 160f64.to_radians());
        assert_eq!(
            d.value.optimize.as_ref().unwrap().max_rotation_excursion,
            Some(std::f64::consts::FRAC_PI_4)
        );
    }
}

#[test]
fn a_deployment_in_degrees_solves_bit_for_bit_as_in_radians() {
    let (a, b, c) = ([0.0, 160.0], [0.0, 160.0], [30.0, 200.0]);
    let degrees = file("[units]\nangle = \"degree\"\n", "rotation", a, b, c, 90.0);
    let radians = file("", "rotation", rad(a), rad(b), rad(c), 90f64.to_radians());
    let d = parse_str(&degrees, Format::Toml, "deg.toml").unwrap();
    let r = parse_str(&radians, Format::Toml, "rad.toml").unwrap();
    let options = SolverOptions::default();
    let run = |s: &cannula::io::InputFile| {
        analyze(&s.robot, s.deployment.as_ref().unwrap(), &s.model, &options).unwrap()
    };
    let (ed, er) = (run(&d), run(&r));
    assert!(ed.error.value > 1e-4, "a deployment with a real error");
    assert_eq!(ed.error.value.to_bits(), er.error.value.to_bits());
    assert_eq!(ed.error.profile, er.error.profile);
}

#[test]
fn json_files_take_units_too() {
    let text = r#"{"units": {"angle": "degree"},
        "tubes": [{"length": 0.3, "curvature": 10, "bending_stiffness": 1, "torsional_stiffness": 0.77}],
        "configuration": {"extension": [0.1], "rotation": [90]}}"#;
    let f = parse_str(text, Format::Json, "a.json").unwrap();
    let c = f.configuration.unwrap();
    assert_eq!(c.rotation, Rotation::Base(vec![90f64.to_radians()]));
}

#[test]
fn radians_above_a_turn_warn_with_the_fix() {
    let text = file("", "rotation", [0.0, 160.0], [0.0, 6.0], [-7.0, 6.0], 1.0);
    let r = read_str(&text, Format::Toml, "robot.toml").unwrap();
    let shown: Vec<String> = r.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        shown,
        [
            "robot.toml: configuration.rotation[2] = 160 rad is more than a turn; if you meant \
             degrees, add [units] angle = \"degree\"",
            "robot.toml: deployment.waypoints[2].rotation[1] = -7 rad is more than a turn; if \
             you meant degrees, add [units] angle = \"degree\"",
        ]
    );
    assert_eq!(
        r.warnings[0],
        InputWarning::AngleOverTurn {
            file: "robot.toml".into(),
            key: "configuration.rotation[2]".into(),
            value: 160.0,
            format: Format::Toml,
        }
    );
    // The angle is read as written: a warning, not an error.
    assert_eq!(r.value.configuration.unwrap().rotation.values()[1], 160.0);

    // Exactly a turn does not warn; just above does; the excursion is an angle too.
    let turn = std::f64::consts::TAU;
    let next = f64::from_bits(turn.to_bits() + 1);
    let r = read_str(
        &file("", "rotation", [turn, -turn], [0.0; 2], [0.0; 2], next),
        Format::Toml,
        "t.toml",
    )
    .unwrap();
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(r.warnings[0]
        .to_string()
        .starts_with("t.toml: optimize.max_rotation_excursion = 6.283185307179587 rad"));

    // In degrees, large angles are turns the user meant: no warning.
    let r = read_str(
        &file(
            "[units]\nangle = \"degree\"\n",
            "rotation",
            [720.0, -400.0],
            [0.0; 2],
            [0.0; 2],
            10.0,
        ),
        Format::Toml,
        "d.toml",
    )
    .unwrap();
    assert!(r.warnings.is_empty());
}

#[test]
fn a_json_file_is_told_the_json_spelling_of_the_fix() {
    let text = r#"{"tubes": [{"length": 0.3, "curvature": 10, "bending_stiffness": 1, "torsional_stiffness": 0.77}],
        "configuration": {"extension": [0.1], "actuator_rotation": [90]}}"#;
    let r = read_str(text, Format::Json, "a.json").unwrap();
    assert_eq!(
        r.warnings[0].to_string(),
        "a.json: configuration.actuator_rotation[1] = 90 rad is more than a turn; if you meant \
         degrees, add \"units\": {\"angle\": \"degree\"}"
    );
}

fn error(units: &str) -> String {
    let text =
        format!("{units}{TUBES}\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0, 1]\n");
    parse_str(&text, Format::Toml, "robot.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_units_are_errors_naming_units_angle() {
    assert_eq!(
        error("[units]\nangle = \"deg\"\n"),
        "robot.toml: units.angle: must be \"radian\" or \"degree\", got \"deg\""
    );
    assert_eq!(
        error("[units]\nangle = 1\n"),
        "robot.toml: units.angle: must be \"radian\" or \"degree\", got a number"
    );
    assert_eq!(
        error("[units]\nlength = \"mm\"\n"),
        "robot.toml: units: unknown key `length` (known keys: angle)"
    );
    assert_eq!(
        error("units = \"degree\"\n"),
        "robot.toml: units: must be a table ([units]), got a string"
    );
    // An empty table and "radian" are the default.
    let plain = format!("{TUBES}\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0, 1]\n");
    let p = parse_str(&plain, Format::Toml, "a.toml").unwrap();
    for units in ["[units]\n", "[units]\nangle = \"radian\"\n"] {
        let text = format!("{units}{plain}");
        assert_eq!(parse_str(&text, Format::Toml, "b.toml").unwrap(), p);
    }
}

const TASK: &str = r#"
[[catalog]]
name = "a"
length = 0.3
curvature = 10
bending_stiffness = 1
torsional_stiffness = 0.77

[target]
point = [0.0, -0.05, 0.08]
direction = [0.0, -0.5, 0.8]
"#;

#[test]
fn task_files_take_units_for_their_angles() {
    let degrees = format!("[units]\nangle = \"degree\"\n{TASK}direction_tolerance = 5.0\n");
    let radians = format!("{TASK}direction_tolerance = {:?}\n", 5f64.to_radians());
    let d = read_task_str(&degrees, Format::Toml, "t.toml").unwrap();
    let r = parse_task_str(&radians, Format::Toml, "t.toml").unwrap();
    assert_eq!(d.units.angle, AngleUnit::Degree);
    assert_eq!(d.value.target.direction_tolerance, 5f64.to_radians());
    assert_eq!(d.value, r);
    // A negative tolerance is refused as written.
    let bad = format!("[units]\nangle = \"degree\"\n{TASK}direction_tolerance = -5\n");
    assert_eq!(
        parse_task_str(&bad, Format::Toml, "t.toml")
            .unwrap_err()
            .to_string(),
        "t.toml: target.direction_tolerance: must be positive, got -5"
    );
    let warned = read_task_str(
        &format!("{TASK}direction_tolerance = 10\n"),
        Format::Toml,
        "t.toml",
    )
    .unwrap();
    assert_eq!(warned.warnings.len(), 1);
}

#[test]
fn a_design_task_is_not_a_robot_file() {
    let e = parse_str(TASK, Format::Toml, "task.toml").unwrap_err();
    assert!(matches!(&e, InputError::DesignTask { file } if file == "task.toml"));
    assert_eq!(e.file(), "task.toml");
    assert_eq!(
        e.to_string(),
        "task.toml: this is a design task ([[catalog]], [target]), not a robot input file"
    );
}
