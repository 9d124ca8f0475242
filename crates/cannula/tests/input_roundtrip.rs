//! `to_toml_string` writes files that read back to the same robot, configuration and deployment.

use cannula::io::{parse_str, to_toml_string, Format, InputFile};
use cannula::{Configuration, Deployment, Robot, Tube, Waypoint};
use proptest::prelude::*;

fn roundtrip(robot: &Robot, c: Option<&Configuration>, d: Option<&Deployment>) -> InputFile {
    let text = to_toml_string(robot, c, d);
    parse_str(&text, Format::Toml, "written.toml")
        .unwrap_or_else(|e| panic!("{e}\n--- file ---\n{text}"))
}

#[test]
fn everything_round_trips() {
    let inner = Tube::from_material(0.4, 10.0 / 3.0, 50e9, 50e9 / 2.6, 0.00121, 0.000933)
        .with_name("inner \"nitinol\" \\ tube")
        .with_curved_length(0.1)
        .with_torsion(-1.0 / 7.0);
    let middle = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3).with_diameters(0.0015, 0.00125);
    let outer = Tube::new(0.2, 1e-300, 123.456, 7e-5).with_name("outer");
    let robot = Robot::new(vec![inner, middle, outer]).unwrap();
    let config = Configuration::with_actuator_rotation(
        vec![0.1, -0.05, 0.0],
        vec![0.0, 2.792526803190927, -1e-17],
    );
    let deployment = Deployment {
        steps: 7,
        samples: 1001,
        waypoints: vec![
            Waypoint {
                t: 0.0,
                configuration: Configuration::with_base_rotation(vec![0.0; 3], vec![0.1, 0.2, 0.3]),
            },
            Waypoint {
                t: 1.0 / 3.0,
                configuration: Configuration::with_base_rotation(
                    vec![0.01, 0.0, -0.2],
                    vec![0.1, 0.2, 0.3],
                ),
            },
            Waypoint {
                t: 1.0,
                configuration: Configuration::with_base_rotation(
                    vec![0.3, 0.2, 0.1],
                    vec![0.0, std::f64::consts::PI, 0.0],
                ),
            },
        ],
    };
    let back = roundtrip(&robot, Some(&config), Some(&deployment));
    assert_eq!(back.robot, robot);
    assert_eq!(back.configuration.as_ref(), Some(&config));
    assert_eq!(back.deployment.as_ref(), Some(&deployment));

    let back = roundtrip(&robot, None, None);
    assert_eq!((back.configuration, back.deployment), (None, None));

    // The text is stable and uses the file keys.
    let text = to_toml_string(&robot, Some(&config), Some(&deployment));
    for key in [
        "[[tubes]]",
        "name = ",
        "curved_length = 0.1",
        "torsion = ",
        "bending_stiffness = ",
        "outer_diameter = 0.0015",
        "[configuration]",
        "actuator_rotation = [",
        "[deployment]",
        "steps = 7",
        "samples = 1001",
        "[[deployment.waypoints]]",
        "t = 1.0",
    ] {
        assert!(text.contains(key), "missing {key:?} in\n{text}");
    }
}

#[test]
fn parsed_file_round_trips() {
    let text = r#"
[[tubes]]
length = 0.3
curvature = 12
youngs_modulus = 6e10
poisson_ratio = 0.33
outer_diameter = 0.001
inner_diameter = 0.0008

[[tubes]]
name = "outer"
length = 0.25
curved_length = 0.05
curvature = 5
torsion = 3
bending_stiffness = 2
torsional_stiffness = 1.5

[configuration]
extension = [0.1, 0.05]
rotation = [0, 1]
"#;
    let a = parse_str(text, Format::Toml, "a.toml").unwrap();
    let b = roundtrip(&a.robot, a.configuration.as_ref(), a.deployment.as_ref());
    assert_eq!(a, b);
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3f64,
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        Just(0.0),
        Just(-0.0),
    ]
}

/// m·2^e with a random mantissa m ∈ [1, 2): every bit of the value is random, within the
/// binade range [2^lo, 2^hi).
fn binades(lo: i32, hi: i32) -> impl Strategy<Value = f64> {
    (1.0..2.0f64, lo..hi).prop_map(|(m, e)| m * 2f64.powi(e))
}

/// A curvature or torsion (1/m): any sign, from subnormal to 32 1/m.
fn rate() -> impl Strategy<Value = f64> {
    prop_oneof![
        -20.0..20.0f64,
        (any::<bool>(), binades(-1074, 5)).prop_map(|(neg, x)| if neg { -x } else { x }),
        Just(0.0),
        Just(-0.0),
    ]
}

/// Random tubes that the model accepts (docs/limits.md: at most 100 turns of curvature,
/// torsion or twist rate over a tube, stiffness within [1e-30, 1e30]), every bit of their
/// values random: lengths up to 4 m, rates up to 32 1/m, GJ within a factor 2 of EI.
fn tube() -> impl Strategy<Value = Tube> {
    (
        binades(-10, 2),
        0.0..=1.0f64,
        rate(),
        rate(),
        binades(-20, 10),
        0.5..2.0f64,
        proptest::option::of("[ -~]{0,12}"),
    )
        .prop_map(|(length, frac, curvature, torsion, ei, ratio, name)| {
            let mut t = Tube::new(length, curvature, ei, ei * ratio)
                .with_torsion(torsion)
                .with_curved_length(length * frac);
            t.name = name;
            t
        })
}

proptest! {
    #[test]
    fn random_robots_round_trip(tubes in proptest::collection::vec(tube(), 1..4), rot in finite()) {
        let robot = Robot::new(tubes).unwrap();
        let n = robot.len();
        let extension: Vec<f64> = robot.tubes().iter().map(|t| t.length * 0.5).collect();
        let config = Configuration::with_base_rotation(extension, vec![rot; n]);
        let back = roundtrip(&robot, Some(&config), None);
        prop_assert_eq!(back.robot, robot);
        prop_assert_eq!(back.configuration, Some(config));
    }
}
