//! Sweep paths into precurvature segments, profiles and keys (docs/sweep.md): parsing,
//! the values they cover, the variants they make (against the constant form and against
//! files edited by hand), and the errors.

use cannula::io::{parse_str, Format};
use cannula::study::sweep::{apply, ParamPath};
use cannula::study::Scenario;
use cannula::SolverOptions;
use nalgebra::Vector3;

fn file(text: &str) -> Scenario {
    parse_str(text, Format::Toml, "robot.toml").unwrap()
}

fn path(p: &str) -> ParamPath {
    p.parse().unwrap()
}

fn tip(s: &Scenario) -> Vector3<f64> {
    let c = s.configuration.as_ref().unwrap();
    let sol = cannula::solve(&s.robot, c, &SolverOptions::default()).unwrap();
    sol.position(sol.length())
}

const SEGMENTED: &str = r#"
[[tubes]]
length = 0.30
bending_stiffness = 1.0
torsional_stiffness = 0.77
[[tubes.segments]]
length = 0.20
[[tubes.segments]]
length = 0.10
precurvature = [10.0, 0.0, 0.0]

[[tubes]]
length = 0.24
curvature = 6.0
bending_stiffness = 1.5
torsional_stiffness = 1.15

[configuration]
extension = [0.14, 0.08]
rotation = [0.0, 1.0]
"#;

/// SEGMENTED with its inner tube in the constant form, curvature `k` over `curved` m of a
/// tube `length` long.
fn constant(k: f64, curved: f64, length: f64) -> Scenario {
    let text = SEGMENTED.replacen(
        "[[tubes.segments]]\nlength = 0.20\n[[tubes.segments]]\nlength = 0.10\nprecurvature = [10.0, 0.0, 0.0]\n",
        &format!("curvature = {k:?}\ncurved_length = {curved:?}\n"),
        1,
    );
    file(&text.replacen("length = 0.30", &format!("length = {length:?}"), 1))
}

#[test]
fn a_segment_swept_is_the_constant_form_swept() {
    let segmented = file(SEGMENTED);
    let p = path("tubes[1].segments[2].precurvature[1]");
    assert_eq!(p.unit(), "1/m");
    assert_eq!(p.values_in(&segmented).unwrap(), vec![10.0]);
    for k in [0.0, 4.0, 12.5, 20.0] {
        let swept = apply(&segmented, &p, k).unwrap();
        let by_hand = constant(k, 0.10, 0.30);
        assert!((tip(&swept) - tip(&by_hand)).norm() < 1e-13, "κ = {k}");
    }
    // The distal segment's length: the tube's length follows.
    let p = path("tubes[1].segments[2].length");
    assert_eq!(p.values_in(&segmented).unwrap(), vec![0.10]);
    for l in [0.05, 0.12] {
        let swept = apply(&segmented, &p, l).unwrap();
        assert_eq!(swept.robot.tubes()[0].length, 0.20 + l);
        let by_hand = constant(10.0, l, 0.20 + l);
        assert!((tip(&swept) - tip(&by_hand)).norm() < 1e-13, "ℓ = {l}");
    }
    // Every component at once, and every segment of every segmented tube.
    let all = apply(&segmented, &path("tubes.segments.precurvature"), 2.0).unwrap();
    assert_eq!(
        path("tubes[1].segments.precurvature")
            .values_in(&all)
            .unwrap(),
        vec![2.0; 6]
    );
}

const PROFILED: &str = r#"
[[tubes]]
length = 0.40
bending_stiffness = 1.0
torsional_stiffness = 0.77
[tubes.profile]
arc_length = [0.0, 0.28, 0.34, 0.40]
precurvature = [[0, 0, 0], [0, 0, 0], [8, 0, 0], [20, 3, 0]]

[configuration]
extension = [0.2]
rotation = [0.0]
"#;

#[test]
fn a_profile_sample_swept_is_the_file_edited() {
    let profiled = file(PROFILED);
    let p = path("tubes[1].profile.precurvature[4][2]");
    assert_eq!(p.to_string(), "tubes[1].profile.precurvature[4][2]");
    assert_eq!(p.values_in(&profiled).unwrap(), vec![3.0]);
    let swept = apply(&profiled, &p, -5.0).unwrap();
    let by_hand = file(&PROFILED.replace("[20, 3, 0]", "[20, -5, 0]"));
    assert_eq!(tip(&swept), tip(&by_hand));
    let p = path("tubes[1].profile.arc_length[3]");
    let swept = apply(&profiled, &p, 0.31).unwrap();
    let by_hand = file(&PROFILED.replace("0.28, 0.34", "0.28, 0.31"));
    assert_eq!(tip(&swept), tip(&by_hand));
    // Moving the last sample moves the tube's end.
    let swept = apply(&profiled, &path("tubes[1].profile.arc_length[4]"), 0.45).unwrap();
    assert_eq!(swept.robot.tubes()[0].length, 0.45);
    // Out of order: the profile's own error, with the path and the value.
    let e = apply(&profiled, &p, 0.25).unwrap_err().to_string();
    assert!(
        e.starts_with("tubes[1].profile.arc_length[3] = 0.25: "),
        "{e}"
    );
    assert!(e.contains("arc_length"), "{e}");
}

#[test]
fn a_key_angle_swept_turns_the_tubes_it_keys() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/keyed-three.toml"
    ))
    .unwrap();
    let keyed = file(&text);
    let p = path("tubes[2].key_angle");
    assert_eq!(p.unit(), "rad");
    assert_eq!(
        p.values_in(&keyed).unwrap(),
        vec![std::f64::consts::FRAC_PI_2]
    );
    assert_eq!(path("tubes.key_angle").values_in(&keyed).unwrap().len(), 2);
    let angle = 0.7;
    let swept = apply(&keyed, &p, angle).unwrap();
    // The middle tube turns to 0.7, the inner one with it (110° further).
    let inner = 0.7 + 1.9198621771937625;
    let rotation = swept
        .configuration
        .as_ref()
        .unwrap()
        .rotation
        .values()
        .to_vec();
    assert_eq!(rotation, vec![inner, 0.7, 0.0]);
    for w in &swept.deployment.as_ref().unwrap().waypoints {
        assert_eq!(w.configuration.rotation.values(), &rotation[..]);
    }
    let by_hand = file(
        &text
            .replace(
                "key_angle = 1.5707963267948966",
                &format!("key_angle = {angle:?}"),
            )
            .replace(
                "rotation = [3.490658503988659, 1.5707963267948966, 0.0]",
                &format!("rotation = [{inner:?}, {angle:?}, 0.0]"),
            ),
    );
    assert_eq!(tip(&swept), tip(&by_hand));
}

#[test]
fn paths_that_do_not_fit_the_file_are_refused() {
    let segmented = file(SEGMENTED);
    let err = |f: &Scenario, p: &str, v: f64| apply(f, &path(p), v).unwrap_err().to_string();
    assert!(err(&segmented, "tubes[2].segments[1].length", 0.1)
        .contains("tubes[2] gives its precurvature as `curvature`, not `segments`"));
    assert!(err(&segmented, "tubes[1].segments[3].length", 0.1)
        .contains("there is no segment 3: tubes[1] has 2"));
    assert!(err(&segmented, "tubes[1].profile.precurvature[1][1]", 1.0).contains("not `profile`"));
    assert!(err(&segmented, "tubes[1].key_angle", 1.0)
        .contains("tubes[1] is not keyed (`keyed = true`)"));
    assert!(err(&segmented, "tubes.key_angle", 1.0).contains("no tube the path covers are keyed"));
    assert!(err(&segmented, "tubes[1].segments[1].length", -0.1).contains("length"));
    for bad in [
        "tubes[1].segments[1].precurvature[4]",
        "tubes[1].segments[1][2].length",
        "tubes[1].curvature[1][2]",
        "tubes[1].profile.arc_length[1][1]",
        "tubes[1].segments[0].length",
    ] {
        assert!(bad.parse::<ParamPath>().is_err(), "{bad} parsed");
    }
}
