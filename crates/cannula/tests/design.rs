//! `study::design`: known designs found again, obstacles and lumen respected on the solved
//! backbone, clear failures, and the closed form against the solver.

use std::f64::consts::PI;

use cannula::study::design::{
    design, polyline_distance, Design, DesignTask, Lumen, Miss, NoDesign, Obstacle,
};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use nalgebra::Vector3;

fn tube(name: &str, kappa: f64, tau: f64, od: f64, id: f64) -> Tube {
    // Nitinol-like: E = 50 GPa, G from ν = 0.33.
    let e = 50e9;
    Tube::from_material(0.30, kappa, e, e / 2.66, od, id)
        .with_curved_length(0.20)
        .with_torsion(tau)
        .with_name(name)
}

fn solved_tip(tubes: &[Tube], extension: &[f64], rotation: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let robot = Robot::new(tubes.to_vec()).unwrap();
    let config = Configuration::with_base_rotation(extension.to_vec(), rotation.to_vec());
    let sol = cannula::solve(&robot, &config, &SolverOptions::default()).unwrap();
    (sol.tip_position(), sol.tip_rotation() * Vector3::z())
}

fn task(catalog: Vec<Tube>, point: Vector3<f64>, max_tubes: usize) -> DesignTask {
    let mut t = DesignTask::new(catalog, point);
    t.design.max_tubes = max_tubes;
    // Exact FTL does not depend on the number of steps; fewer keep the tests quick.
    t.design.steps = 40;
    t.design.samples = 200;
    t
}

fn run(t: &DesignTask, top: usize) -> Vec<Design> {
    design(t, top, &SolverOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .designs
}

/// The returned designs meet the target by their checked numbers, and are exact.
fn assert_checked(t: &DesignTask, designs: &[Design]) {
    assert!(!designs.is_empty());
    for d in designs {
        assert!(d.miss.is_none());
        assert!(d.tip_error <= t.target.tolerance, "{d:?}");
        let (e, reason) = d.checked.as_ref().expect("checked by the mechanics");
        assert!(*e <= 1e-9, "E = {e:e}: {reason}");
        // The checked tip is the solver's.
        let tubes: Vec<Tube> = d.tubes.iter().map(|&i| t.catalog[i].clone()).collect();
        let (tip, _) = solved_tip(&tubes, &d.extension, &d.rotation);
        assert!(((tip - t.target.point).norm() - d.tip_error).abs() < 1e-12);
    }
}

fn names(d: &Design) -> Vec<&str> {
    d.names.iter().map(String::as_str).collect()
}

#[test]
fn single_tube_found_again() {
    let a = tube("a", 10.0, 0.0, 1.0e-3, 0.8e-3);
    let b = tube("b", 25.0, 0.0, 1.0e-3, 0.8e-3);
    let (tip, _) = solved_tip(std::slice::from_ref(&a), &[0.12], &[0.7]);
    let t = task(vec![b, a], tip, 1);
    let designs = run(&t, 3);
    assert_checked(&t, &designs);
    let d = designs
        .iter()
        .find(|d| names(d) == ["a"])
        .expect("tube a found");
    assert!((d.extension[0] - 0.12).abs() < 1e-9, "{:?}", d.extension);
    assert!(d.tip_error < 1e-9);
    assert!((cannula::geometry::wrap(d.rotation[0] - 0.7)).abs() < 1e-9);
}

fn pair_found_again(inner: Tube, outer: Tube, extension: [f64; 2], rotation: [f64; 2]) {
    let (tip, _) = solved_tip(&[inner.clone(), outer.clone()], &extension, &rotation);
    let decoy = tube("decoy", 30.0, 0.0, 0.5e-3, 0.3e-3);
    let t = task(vec![outer, decoy, inner], tip, 2);
    let designs = run(&t, 4);
    assert_checked(&t, &designs);
    let found = designs.iter().any(|d| {
        names(d) == ["inner", "outer"]
            && (d.extension[0] - extension[0]).abs() < 1e-7
            && (d.extension[1] - extension[1]).abs() < 1e-7
    });
    assert!(
        found,
        "{:#?}",
        designs
            .iter()
            .map(|d| (&d.names, &d.extension))
            .collect::<Vec<_>>()
    );
}

#[test]
fn aligned_circular_pair_found_again() {
    pair_found_again(
        tube("inner", 14.0, 0.0, 1.0e-3, 0.8e-3),
        tube("outer", 6.0, 0.0, 1.6e-3, 1.2e-3),
        [0.16, 0.07],
        [-1.1, -1.1],
    );
}

#[test]
fn opposed_circular_pair_found_again() {
    pair_found_again(
        tube("inner", 16.0, 0.0, 1.0e-3, 0.8e-3),
        tube("outer", 5.0, 0.0, 1.6e-3, 1.2e-3),
        [0.15, 0.06],
        [0.4, 0.4 + PI],
    );
}

#[test]
fn equal_torsion_helical_pair_found_again() {
    pair_found_again(
        tube("inner", 12.0, 6.0, 1.0e-3, 0.8e-3),
        tube("outer", 7.0, 6.0, 1.6e-3, 1.2e-3),
        [0.17, 0.09],
        [2.0, 2.0],
    );
}

#[test]
fn three_tube_set_found_with_a_direction() {
    let tubes = [
        tube("inner", 18.0, 0.0, 1.0e-3, 0.8e-3),
        tube("middle", 9.0, 0.0, 1.6e-3, 1.2e-3),
        tube("outer", 5.0, 0.0, 2.2e-3, 1.8e-3),
    ];
    let (ext, rot) = ([0.16, 0.11, 0.05], [0.3, 0.3 + PI, 0.3]);
    let (tip, tangent) = solved_tip(&tubes, &ext, &rot);
    let mut t = task(tubes.to_vec(), tip, 3);
    t.target.direction = Some(tangent);
    t.target.direction_tolerance = 0.01;
    let designs = run(&t, 2);
    assert_checked(&t, &designs);
    for d in &designs {
        assert!(d.direction_error.unwrap() <= 0.01);
    }
    assert!(designs.iter().any(|d| d.tubes.len() == 3), "{designs:#?}");
}

#[test]
fn closed_form_agrees_with_the_solver() {
    let tubes = [
        tube("inner", 18.0, 4.0, 1.0e-3, 0.8e-3),
        tube("middle", 9.0, 4.0, 1.6e-3, 1.2e-3),
        tube("outer", 5.0, 4.0, 2.2e-3, 1.8e-3),
        tube("straight", 0.0, 0.0, 0.6e-3, 0.4e-3),
    ];
    let cases: Vec<(Vec<usize>, Vec<f64>, Vec<bool>)> = vec![
        (vec![0], vec![0.13], vec![false]),
        (vec![0, 1], vec![0.16, 0.08], vec![false, false]),
        (vec![0, 1], vec![0.16, 0.08], vec![false, true]),
        (
            vec![0, 1, 2],
            vec![0.17, 0.1, 0.04],
            vec![false, true, false],
        ),
        (vec![3, 1], vec![0.14, 0.06], vec![false, false]),
    ];
    let t = DesignTask::new(tubes.to_vec(), Vector3::new(0.0, 0.0, 0.1));
    for (set, extension, opposed) in cases {
        let theta = 0.9;
        let d = Design {
            names: set.iter().map(|&i| t.name(i)).collect(),
            rotation: opposed
                .iter()
                .map(|&o| theta + if o { PI } else { 0.0 })
                .collect(),
            tubes: set.clone(),
            opposed,
            extension: extension.clone(),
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
    }
}

fn obstacle_catalog() -> Vec<Tube> {
    vec![
        tube("i12", 12.0, 0.0, 1.0e-3, 0.8e-3),
        tube("i20", 20.0, 0.0, 1.0e-3, 0.8e-3),
        tube("o6", 6.0, 0.0, 1.6e-3, 1.2e-3),
        tube("o10", 10.0, 0.0, 1.6e-3, 1.2e-3),
        tube("straight", 0.0, 0.0, 1.6e-3, 1.2e-3),
    ]
}

/// Smallest clearance over the solved backbone at 20 001 points, counting the outer radius.
fn fine_clearance(t: &DesignTask, d: &Design) -> f64 {
    let robot = d.robot(t).unwrap();
    let sol = cannula::solve(&robot, &d.configuration(), &SolverOptions::default()).unwrap();
    let mut worst = f64::INFINITY;
    for k in 0..=20_000 {
        let s = sol.length() * k as f64 / 20_000.0;
        let outer = (0..d.tubes.len())
            .rev()
            .find(|&i| d.extension[i] >= s)
            .unwrap_or(0);
        let r = t.catalog[d.tubes[outer]].outer_diameter.unwrap() / 2.0;
        let p = sol.position(s);
        for o in &t.obstacles {
            worst = worst.min((p - o.center).norm() - o.radius - r);
        }
        if let Some(l) = &t.lumen {
            worst = worst.min(l.radius - polyline_distance(&l.centreline, &p) - r);
        }
    }
    worst
}

#[test]
fn obstacles_are_kept_clear_on_the_solved_backbone() {
    let (tip, _) = solved_tip(
        &[obstacle_catalog()[0].clone(), obstacle_catalog()[2].clone()],
        &[0.17, 0.09],
        &[0.0, 0.0],
    );
    // An obstacle on the straight line to the target.
    let mid = tip * 0.5;
    let mut t = task(obstacle_catalog(), tip, 2);
    t.obstacles.push(Obstacle {
        center: mid,
        radius: 0.01,
    });
    t.design.clearance = 0.002;
    let designs = run(&t, 3);
    assert_checked(&t, &designs);
    for d in &designs {
        let c = d.clearance.unwrap().value;
        assert!(c >= 0.002, "{c}");
        let fine = fine_clearance(&t, d);
        assert!(fine >= 0.002 - 1e-9, "{fine}");
        assert!((fine - c).abs() < 1e-6, "{fine} vs {c}");
    }
}

#[test]
fn lumen_is_respected_and_too_narrow_fails() {
    let (tip, _) = solved_tip(
        &[obstacle_catalog()[0].clone(), obstacle_catalog()[2].clone()],
        &[0.17, 0.09],
        &[0.0, 0.0],
    );
    let chain: Vec<Vector3<f64>> = {
        let robot = Robot::new(vec![
            obstacle_catalog()[0].clone(),
            obstacle_catalog()[2].clone(),
        ])
        .unwrap();
        let c = Configuration::with_base_rotation(vec![0.17, 0.09], vec![0.0, 0.0]);
        let sol = cannula::solve(&robot, &c, &SolverOptions::default()).unwrap();
        (0..=20)
            .map(|k| sol.position(0.17 * k as f64 / 20.0))
            .collect()
    };
    let mut t = task(obstacle_catalog(), tip, 2);
    t.lumen = Some(Lumen {
        centreline: chain.clone(),
        radius: 0.004,
    });
    let designs = run(&t, 2);
    assert_checked(&t, &designs);
    for d in &designs {
        assert!(fine_clearance(&t, d) >= -1e-9);
    }
    // Narrower than the outer tube (radius 0.8 mm).
    t.lumen = Some(Lumen {
        centreline: chain,
        radius: 0.0005,
    });
    let err = design(&t, 2, &SolverOptions::default()).unwrap_err();
    let near = err.nearest.as_ref().expect("a nearest miss");
    assert!(matches!(near.miss, Some(Miss::Clearance(_))), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("nearest miss: tubes") && text.contains("lumen wall"),
        "{text}"
    );
}

#[test]
fn out_of_reach_fails_naming_the_distance() {
    let t = task(obstacle_catalog(), Vector3::new(0.3, 0.0, 0.2), 2);
    let err: NoDesign = design(&t, 1, &SolverOptions::default()).unwrap_err();
    let near = err.nearest.as_ref().expect("a nearest miss");
    let Some(Miss::Target(d)) = near.miss else {
        panic!("{err}")
    };
    assert!(d > 0.05, "{d}");
    assert!(err.to_string().contains("from the target"), "{err}");
}

#[test]
fn nothing_nests_fails_saying_so() {
    // Two tubes of the same size: no pair nests; the target needs a pair.
    let a = tube("a", 14.0, 0.0, 1.0e-3, 0.8e-3);
    let b = tube("b", 6.0, 0.0, 1.0e-3, 0.8e-3);
    let mut b_out = b.clone();
    b_out.inner_diameter = Some(1.2e-3);
    b_out.outer_diameter = Some(1.6e-3);
    let (tip, _) = solved_tip(&[a.clone(), b_out], &[0.16, 0.08], &[0.0, PI]);
    let t = task(vec![a, b], tip, 2);
    let err = design(&t, 1, &SolverOptions::default()).unwrap_err();
    assert_eq!(err.nesting, 0);
    let text = err.to_string();
    assert!(text.contains("no two catalog tubes nest"), "{text}");
    assert!(text.contains("nearest miss: tubes"), "{text}");
}

/// An opposed pair of λ = 1.33·L²κ₁κ₂ ≈ 2.25 at its final overlap (below π²/4 = 2.467 but
/// above π²/4 − 0.25): the default margin rejects it, a margin of 0.1 accepts it.
#[test]
fn stability_margin_is_honoured() {
    let inner = tube("inner", 10.0, 0.0, 1.0e-3, 0.8e-3);
    let outer = tube("outer", 10.0, 0.0, 1.6e-3, 1.2e-3);
    let (extension, rotation) = ([0.18, 0.13], [0.5, 0.5 + PI]);
    let lambda = cannula::model::bifurcation_parameter(&inner, &outer, extension[1]);
    let limit = PI * PI / 4.0;
    assert!(
        lambda < limit - 0.1 && lambda > limit - 0.25,
        "λ = {lambda}"
    );
    let (tip, _) = solved_tip(&[inner.clone(), outer.clone()], &extension, &rotation);
    let mut t = task(vec![inner, outer], tip, 2);
    t.target.tolerance = 1e-4;
    let is_known = |d: &Design| {
        d.tubes.len() == 2
            && d.opposed[1]
            && (d.extension[0] - extension[0]).abs() < 1e-7
            && (d.extension[1] - extension[1]).abs() < 1e-7
    };
    // Default margin 0.25: no returned design is an opposed pair at or above the limit.
    match design(&t, 8, &SolverOptions::default()) {
        Ok(r) => {
            assert!(!r.designs.iter().any(is_known), "{:#?}", r.designs);
            for d in r.designs.iter().filter(|d| d.is_opposed(&t)) {
                assert!(d.bifurcation_parameter.unwrap() < limit - 0.25, "{d:?}");
            }
        }
        Err(e) => {
            let near = e.nearest.as_ref().expect("a nearest miss");
            assert!(matches!(near.miss, Some(Miss::Stability(..))), "{e}");
            assert!(e.to_string().contains("stability_margin"), "{e}");
        }
    }
    // A margin of 0.1 lets it through, and its checked λ is the known one.
    t.design.stability_margin = 0.1;
    let designs = run(&t, 8);
    assert_checked(&t, &designs);
    let d = designs
        .iter()
        .find(|d| is_known(d))
        .expect("the opposed pair");
    assert!((d.bifurcation_parameter.unwrap() - lambda).abs() < 1e-9);
}

#[test]
fn obstacle_on_the_target_fails_naming_it() {
    let (tip, _) = solved_tip(
        &[obstacle_catalog()[0].clone(), obstacle_catalog()[2].clone()],
        &[0.17, 0.09],
        &[0.0, 0.0],
    );
    let mut t = task(obstacle_catalog(), tip, 2);
    t.obstacles.push(Obstacle {
        center: tip,
        radius: 0.004,
    });
    let err = design(&t, 1, &SolverOptions::default()).unwrap_err();
    let near = err.nearest.as_ref().expect("a nearest miss");
    let Some(Miss::Clearance(c)) = near.miss else {
        panic!("{err}")
    };
    assert!(c.value < 0.0, "{c:?}");
    let text = err.to_string();
    assert!(
        text.contains("hits obstacle 1") && text.contains("deep"),
        "{text}"
    );
}

/// The bug shared with issue 8: a design whose stop falls between two steps (here the outer
/// tube stops at t = 0.07/0.16 = 0.4375, between steps 87 and 88 of 200) follows the leader
/// exactly, and `ftl`'s verdict must say so, as design's does on the grid.
#[test]
fn a_stop_between_two_steps_is_judged_exact() {
    let inner = tube("inner", 14.0, 0.0, 1.0e-3, 0.8e-3);
    let outer = tube("outer", 6.0, 0.0, 1.6e-3, 1.2e-3);
    let (tip, _) = solved_tip(
        &[inner.clone(), outer.clone()],
        &[0.16, 0.07],
        &[-1.1, -1.1],
    );
    let t = task(vec![inner, outer], tip, 2);
    let d = run(&t, 4)
        .into_iter()
        .find(|d| d.tubes.len() == 2 && !d.opposed[1])
        .expect("the aligned pair");
    let robot = d.robot(&t).unwrap();
    let at = |e: f64| cannula::Waypoint {
        t: e / d.extension[0],
        configuration: Configuration::with_base_rotation(
            d.extension.iter().map(|&x| x.min(e)).collect(),
            d.rotation.clone(),
        ),
    };
    let deployment = cannula::Deployment {
        steps: 200,
        samples: 200,
        waypoints: vec![at(0.0), at(d.extension[1]), at(d.extension[0])],
    };
    let k = deployment.waypoints[1].t * 200.0;
    assert!((k - k.round()).abs() > 0.1, "the stop is between two steps");
    let report = cannula::ftl::analyze(
        &robot,
        &deployment,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(report.error.value <= 1e-9, "E = {:e}", report.error.value);
    assert!(report.exact.possible, "{}", report.exact.reason);
}
