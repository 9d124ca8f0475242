//! `study::design` with keyed catalog tubes (docs/design.md, "Keyed tubes"): the closed form
//! of keyed sets against the solver, keyed designs that reach a target no unkeyed set
//! reaches, and the sets a keyed catalog gives.

use std::f64::consts::FRAC_PI_2;

use cannula::study::design::{design, tube_sets, Design, DesignTask, Miss};
use cannula::{SolverOptions, Tube};
use nalgebra::Vector3;

fn tube(name: &str, kappa: f64, od: f64, id: f64) -> Tube {
    let e = 50e9;
    Tube::from_material(0.30, kappa, e, e / 2.66, od, id)
        .with_curved_length(0.20)
        .with_name(name)
}

/// Inner (keyed at 90° to the middle), middle (keyed at 200° to the outer), outer, and a
/// straight tube that fits inside the inner one.
fn catalog() -> Vec<Tube> {
    vec![
        tube("inner", 16.0, 1.0e-3, 0.8e-3).with_key(FRAC_PI_2),
        tube("middle", 9.0, 1.6e-3, 1.2e-3).with_key(200f64.to_radians()),
        tube("outer", 5.0, 2.2e-3, 1.8e-3),
        tube("wire", 0.0, 0.6e-3, 0.4e-3),
    ]
}

fn unkeyed(mut c: Vec<Tube>) -> Vec<Tube> {
    for t in &mut c {
        t.key = None;
    }
    c
}

#[test]
fn the_closed_form_of_keyed_sets_is_the_solver_s() {
    let t = DesignTask::new(catalog(), Vector3::new(0.0, 0.0, 0.1));
    for (set, extension) in [
        (vec![0, 1], vec![0.16, 0.07]),
        (vec![1, 2], vec![0.15, 0.05]),
        (vec![0, 1, 2], vec![0.17, 0.1, 0.04]),
        (vec![3, 0, 2], vec![0.18, 0.12, 0.05]),
    ] {
        let sets = tube_sets(&{
            let mut t = t.clone();
            t.design.max_tubes = 3;
            t
        })
        .0;
        let s = sets.iter().find(|s| s.tubes == set).expect("a set");
        assert!(s.keyed);
        let theta = 0.9;
        let offset = s.offset(&t);
        let mut rotation = vec![0.0; set.len()];
        for i in (0..set.len()).rev() {
            rotation[i] = match (t.catalog[set[i]].key, i + 1 < set.len()) {
                (Some(k), true) => rotation[i + 1] + k,
                _ => theta,
            };
            assert!((rotation[i] - theta - offset[i]).abs() < 1e-15);
        }
        let d = Design {
            names: set.iter().map(|&i| t.name(i)).collect(),
            rotation,
            tubes: set.clone(),
            opposed: vec![false; set.len()],
            extension,
            set_rotation: theta,
            ..Design::default()
        };
        let chain = d.chain(&t);
        let robot = d.robot(&t).unwrap();
        let sol = cannula::solve(&robot, &d.configuration(), &SolverOptions::default()).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..=400 {
            let s = sol.length() * k as f64 / 400.0;
            worst = worst.max((sol.position(s) - chain.position(s)).norm());
        }
        assert!(worst < 1e-12, "{set:?}: {worst:e}");
        // Not planar: the keyed tubes bend out of each other's planes.
        let tip = chain.position(chain.length());
        let (_, r) = chain.pose(chain.length());
        let tangent = r * Vector3::z();
        let sideways = Vector3::z().cross(&tip).normalize();
        assert!(tangent.dot(&sideways).abs() > 0.05, "{set:?}");
    }
}

#[test]
fn the_sets_of_a_keyed_catalog() {
    let mut t = DesignTask::new(catalog(), Vector3::new(0.0, 0.0, 0.1));
    t.design.max_tubes = 3;
    let (sets, _) = tube_sets(&t);
    for s in &sets {
        // Keyed: a tube but the outermost is keyed, and the keys fix the relative angles.
        let inner_keyed = s.tubes[..s.len() - 1]
            .iter()
            .any(|&i| t.catalog[i].key.is_some());
        assert_eq!(s.keyed, inner_keyed, "{:?}", s.tubes);
        if s.keyed {
            assert!(s.opposed.iter().all(|&o| !o));
        }
    }
    let has = |tubes: &[usize]| sets.iter().any(|s| s.tubes == tubes);
    assert!(has(&[0, 1]) && has(&[0, 1, 2]) && has(&[1, 2]) && has(&[3, 1, 2]));
    // The inner tube keyed straight to the outer one: one chain holds both precurved tubes.
    assert!(has(&[0, 2]) && has(&[3, 0, 2]));
    // A keyed tube as the outermost has nothing to be keyed to: it is used as it is.
    assert!(has(&[0]) && has(&[3, 0]) && has(&[1]));
    // Two precurved tubes not in one chain: the wire between them breaks it.
    let mut c = catalog();
    c[3] = tube("sleeve", 0.0, 1.15e-3, 1.05e-3);
    let mut t2 = DesignTask::new(c, Vector3::new(0.0, 0.0, 0.1));
    t2.design.max_tubes = 3;
    let (sets2, _) = tube_sets(&t2);
    assert!(!sets2.iter().any(|s| s.tubes == [0, 3, 1]));
    assert!(sets2.iter().any(|s| s.tubes == [0, 3] && s.keyed));
    // Unkeyed sets are as before: the wire inside the outer tube.
    assert!(sets.iter().any(|s| s.tubes == [3, 2] && !s.keyed));
}

/// A target whose tip direction points sideways, out of every plane through the z axis:
/// planar designs (every unkeyed set of circular tubes) cannot meet it.
fn sideways_task(catalog: Vec<Tube>) -> DesignTask {
    let t0 = DesignTask::new(catalog.clone(), Vector3::zeros());
    // The target: the tip and tangent of a keyed design, solved.
    let d = Design {
        rotation: vec![0.3 + FRAC_PI_2, 0.3],
        tubes: vec![0, 1],
        opposed: vec![false, false],
        extension: vec![0.15, 0.07],
        set_rotation: 0.3,
        ..Design::default()
    };
    let keyed = DesignTask::new(self::catalog(), Vector3::zeros());
    let robot = d.robot(&keyed).unwrap();
    let sol = cannula::solve(&robot, &d.configuration(), &SolverOptions::default()).unwrap();
    let mut t = t0;
    t.target.point = sol.tip_position();
    t.target.direction = Some(sol.tip_rotation() * Vector3::z());
    t.target.direction_tolerance = 0.05;
    t.target.tolerance = 0.5e-3;
    t.design.max_tubes = 3;
    t.design.steps = 40;
    t.design.samples = 200;
    t
}

#[test]
fn keyed_designs_reach_what_no_unkeyed_set_reaches() {
    let t = sideways_task(catalog());
    let found = design(&t, 3, &SolverOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(!found.designs.is_empty());
    for d in &found.designs {
        assert!(d.miss.is_none());
        let (e, reason) = d.checked.as_ref().unwrap();
        assert!(*e <= 1e-9, "E = {e:e}: {reason}");
        assert!(reason.contains("keyed"), "{reason}");
        assert!(d.tubes.len() >= 2 && t.catalog[d.tubes[0]].key.is_some());
        assert!(d.tip_error <= t.target.tolerance);
        assert!(d.direction_error.unwrap() <= t.target.direction_tolerance);
    }
    // The same tubes unkeyed: every set is planar, and none meets the direction.
    let plain = sideways_task(unkeyed(catalog()));
    let none = design(&plain, 3, &SolverOptions::default()).unwrap_err();
    let nearest = none.nearest.as_ref().expect("a nearest miss");
    assert!(matches!(nearest.miss, Some(Miss::Direction(_))), "{none}");
}

#[test]
fn four_keyed_tubes_are_searched_and_checked_exact() {
    use cannula::study::design::{check, search};
    // Four nested circular tubes, the inner three keyed: one chain of four.
    let catalog = vec![
        tube("a", 18.0, 0.8e-3, 0.6e-3).with_key(FRAC_PI_2),
        tube("b", 12.0, 1.2e-3, 0.9e-3).with_key(2.2),
        tube("c", 8.0, 1.7e-3, 1.3e-3).with_key(-1.0),
        tube("d", 5.0, 2.3e-3, 1.9e-3),
    ];
    let mut t = DesignTask::new(catalog.clone(), Vector3::zeros());
    // The target: the tip of the four at stops 0.17, 0.12, 0.08, 0.04.
    let d = Design {
        rotation: vec![0.0; 4],
        tubes: vec![0, 1, 2, 3],
        opposed: vec![false; 4],
        extension: vec![0.17, 0.12, 0.08, 0.04],
        ..Design::default()
    };
    let mut d = d;
    let mut rotation = vec![0.0; 4];
    for i in (0..3).rev() {
        rotation[i] = rotation[i + 1] + catalog[i].key.unwrap();
    }
    d.rotation = rotation;
    t.target.point = d.chain(&t).position(0.17);
    t.design.max_tubes = 4;
    t.design.steps = 40;
    t.design.samples = 200;
    let found = search(&t);
    let four: Vec<&Design> = found
        .candidates
        .iter()
        .filter(|c| c.tubes.len() == 4 && c.miss.is_none())
        .collect();
    assert!(
        !four.is_empty(),
        "no four-tube candidate among {}",
        found.candidates.len()
    );
    let (checked, report) = check(&t, four[0], &SolverOptions::default());
    assert!(checked.miss.is_none(), "{:?}", checked.miss);
    let report = report.expect("solved");
    assert!(report.exact.possible, "{}", report.exact.reason);
    assert!(report.error.value <= 1e-9, "E = {:e}", report.error.value);
    // Unkeyed, four tubes are not a set.
    let mut plain = t.clone();
    plain.catalog = unkeyed(catalog);
    assert!(tube_sets(&plain).0.iter().all(|s| s.len() <= 3));
}

#[test]
fn key_angles_are_read_in_the_file_s_angle_unit() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/keyed-design-task.toml"
    ))
    .unwrap();
    let t = cannula::io::parse_task_str(&text, cannula::io::Format::Toml, "task.toml").unwrap();
    let keys: Vec<f64> = t.catalog.iter().filter_map(|c| c.key).collect();
    assert_eq!(keys, vec![90f64.to_radians(), 200f64.to_radians()]);
    assert_eq!(t.target.direction_tolerance, 3f64.to_radians());
}
