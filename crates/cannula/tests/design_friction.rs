//! `design` under `[friction]` (docs/design.md, "Under friction"): the band of reachable
//! shapes at every step of a design's deployment keeps the clearance, or the design is missed.
//!
//! Checked against what does not use the design code: zero friction gives the frictionless
//! designs bit for bit; the band's least clearance is the least of every step's band shapes,
//! solved here with the friction solver and measured here to the spheres; a planar design's
//! band is mirror-symmetric (the sides' tips equally far from a target in the plane); an
//! obstacle that only the band reaches misses the design under friction and not without; a
//! keyed catalog under friction and a catalog tube of another form are refused.

use std::path::PathBuf;

use cannula::ftl::analyze;
use cannula::io::{load_task, parse_task_str, Format, InputError};
use cannula::mechanics::friction::{FrictionOptions, FrictionSolver};
use cannula::mechanics::Model;
use cannula::model::Friction;
use cannula::study::design::{check, design, Design, DesignTask, Miss, Obstacle, BAND_SAMPLES};
use cannula::SolverOptions;
use nalgebra::Vector3;

fn example_task() -> DesignTask {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/design-task.toml");
    let mut task = load_task(&path).unwrap();
    // Exact designs do not depend on the number of steps; fewer keep the test quick.
    task.design.steps = 24;
    task.design.samples = 200;
    task
}

fn with_friction(mut task: DesignTask, tau: f64) -> DesignTask {
    task.friction = Friction::new(tau);
    task
}

fn best(task: &DesignTask) -> Design {
    design(task, 1, &SolverOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .designs
        .remove(0)
}

/// The least distance from the surface of a shape to the task's spheres: the backbone sampled
/// every 20 µm, less the outer radius of the outermost tube out at s (tubes innermost first,
/// extension e₁ ≥ e₂ ≥ …).
fn sphere_clearance(
    task: &DesignTask,
    d: &Design,
    extension: &[f64],
    position: impl Fn(f64) -> Vector3<f64>,
) -> f64 {
    let length = extension[0];
    let count = (length / 2e-5).ceil() as usize;
    let mut least = f64::INFINITY;
    for k in 0..=count {
        let s = (length * k as f64 / count as f64).min(length);
        let outer = (0..extension.len())
            .rev()
            .find(|&m| extension[m] >= s)
            .unwrap();
        let radius = task.catalog[d.tubes[outer]].outer_diameter.unwrap() / 2.0;
        for o in &task.obstacles {
            least = least.min((position(s) - o.center).norm() - o.radius - radius);
        }
    }
    least
}

#[test]
fn zero_friction_gives_the_frictionless_designs_bit_for_bit() {
    let task = example_task();
    let zero = with_friction(task.clone(), 0.0);
    let options = SolverOptions::default();
    let a = design(&task, 3, &options).unwrap();
    let b = design(&zero, 3, &options).unwrap();
    assert_eq!(a.designs, b.designs);
    assert!(b.designs.iter().all(|d| d.band.is_none()));
}

/// The task with one more sphere beyond the band's high side at the final step, `margin`
/// from that side's tip, so that the band comes closer to it than the frictionless shape.
fn beyond_the_band(task: &DesignTask, d: &Design, margin: f64) -> DesignTask {
    let robot = d.robot(task).unwrap();
    let mut solver = FrictionSolver::new(task.friction, FrictionOptions::default()).unwrap();
    let band = solver.band(&robot, &d.configuration()).unwrap();
    let frictionless = cannula::solve(&robot, &d.configuration(), &SolverOptions::default())
        .unwrap()
        .tip_position();
    let hi = band.high.tip_position();
    let away = (hi - frictionless).normalize();
    let radius = 2e-3;
    let mut t = task.clone();
    t.obstacles.push(Obstacle {
        center: hi + away * (radius + margin),
        radius,
    });
    t.design.clearance = 0.0;
    t
}

#[test]
fn the_band_clearance_is_the_least_over_every_step_of_the_band() {
    let plain = with_friction(example_task(), 0.05);
    let d = best(&plain);
    let task = beyond_the_band(&plain, &d, 1e-3);
    let options = SolverOptions::default();
    let (checked, _) = check(&task, &d, &options);
    assert_eq!(checked.miss, None);
    let band = checked.band.as_ref().expect("checked under friction");
    let least = band.clearance.expect("obstacles").value;

    // Every step of its deployment, solved here: the frictionless shape and the band's
    // samples, measured here to the spheres.
    let robot = d.robot(&task).unwrap();
    let deployment = d.deployment(task.design.steps, task.design.samples);
    let report = analyze(&robot, &deployment, &Model::Torsion, &options).unwrap();
    let mut solver = FrictionSolver::new(task.friction, FrictionOptions::default()).unwrap();
    let mut expected = f64::INFINITY;
    let mut steps = 0;
    for config in &report.run.configurations {
        if config.extension.iter().all(|&e| e == 0.0) {
            continue;
        }
        steps += 1;
        for sigma in [0.0].iter().chain(&BAND_SAMPLES) {
            let shape = solver.saturated(&robot, config, *sigma).unwrap();
            let c = sphere_clearance(&task, &d, &config.extension, |s| {
                cannula::geometry::DenseCurve::position(&shape, s)
            });
            expected = expected.min(c);
        }
    }
    assert_eq!(band.steps, steps);
    // The design samples every 5 µm, this test every 20 µm: the least distance of a smooth
    // curve is found to the square of the spacing over its radius of curvature.
    assert!(
        (least - expected).abs() < 1e-8,
        "design: {least:e}, here: {expected:e}"
    );
    // Near the tube's radius (0.45 mm) less than the 1 mm margin from the tip, and well below
    // the frictionless shape's clearance.
    assert!((least - (1e-3 - 0.45e-3)).abs() < 1e-4, "{least:e}");
    assert!(least < checked.clearance.unwrap().value - 1e-3);
}

#[test]
fn a_planar_design_has_a_mirror_symmetric_band() {
    // The best design is an opposed pair in one plane through the target (Sec. V.D): friction
    // twists the inner tube one way on one side of the band and the other way on the other,
    // so the two tips are mirror images in that plane.
    let task = with_friction(example_task(), 0.05);
    let d = best(&task);
    let robot = d.robot(&task).unwrap();
    let mut solver = FrictionSolver::new(task.friction, FrictionOptions::default()).unwrap();
    let band = solver.band(&robot, &d.configuration()).unwrap();
    let (lo, hi) = (band.low.tip_position(), band.high.tip_position());
    let frictionless = cannula::solve(&robot, &d.configuration(), &SolverOptions::default())
        .unwrap()
        .tip_position();
    // The plane holds the z axis and the frictionless tip.
    let normal = Vector3::z().cross(&frictionless).normalize();
    let mirror = |p: Vector3<f64>| p - 2.0 * p.dot(&normal) * normal;
    assert!((mirror(lo) - hi).norm() < 1e-9, "{lo} {hi}");
    assert!(
        (lo - hi).norm() > 1e-3,
        "friction of this size moves the tip by millimetres"
    );
    let tips = d.band.as_ref().unwrap().tip_error;
    assert!((tips[0] - tips[1]).abs() < 1e-9, "{tips:?}");
    assert!(((lo - task.target.point).norm() - tips[0]).abs() < 1e-12);
}

#[test]
fn an_obstacle_that_only_the_band_reaches_misses_the_design_under_friction() {
    let task = with_friction(example_task(), 0.05);
    let d = best(&task);
    // A sphere that the band's high side enters by 0.5 mm at the final step.
    let blocked = beyond_the_band(&task, &d, -0.5e-3);

    let options = SolverOptions::default();
    let (unblocked, _) = check(&with_friction(blocked.clone(), 0.0), &d, &options);
    assert_eq!(unblocked.miss, None, "without friction the sphere is clear");
    let (missed, _) = check(&blocked, &d, &options);
    match &missed.miss {
        Some(Miss::FrictionBand { clearance, t }) => {
            assert!(
                clearance.value < 0.0,
                "the band enters the sphere: {clearance:?}"
            );
            assert_eq!(*t, 1.0, "at the final step, where the sphere is");
        }
        other => panic!("expected a miss by the band, got {other:?}"),
    }
    // The whole search then reports it, or finds another design that keeps clear of it.
    match design(&blocked, 1, &options) {
        Ok(r) => assert!(r.designs[0].extension != d.extension || r.designs[0].tubes != d.tubes),
        Err(e) => assert!(e.to_string().contains("under friction"), "{e}"),
    }
}

const TWO_TUBES: &str = r#"
[[catalog]]
name = "inner"
length = 0.3
curvature = 10
bending_stiffness = 1
torsional_stiffness = 0.77

[[catalog]]
name = "outer"
length = 0.2
curvature = 0
bending_stiffness = 2
torsional_stiffness = 1.5
keyed = true

[target]
point = [0.0, -0.05, 0.08]

[friction]
torque_per_length = 0.5
"#;

#[test]
fn keyed_catalog_tubes_under_friction_are_refused() {
    let e = parse_task_str(TWO_TUBES, Format::Toml, "task.toml").unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, InputError::Invalid { .. }), "{e:?}");
    assert!(text.starts_with("task.toml: friction: "), "{text}");
    assert!(text.contains("catalog[2] (`outer`) is keyed"), "{text}");
    // Without friction the same catalog is read.
    let zero = TWO_TUBES.replace("torque_per_length = 0.5", "torque_per_length = 0.0");
    parse_task_str(&zero, Format::Toml, "task.toml").unwrap();
}

#[test]
fn catalog_tubes_of_another_form_are_refused() {
    let text = r#"
[[catalog]]
name = "a"
length = 0.3
bending_stiffness = 1
torsional_stiffness = 0.77
[[catalog.segments]]
length = 0.3
precurvature = [1, 2, 0]

[target]
point = [0.0, -0.05, 0.08]
"#;
    let e = parse_task_str(text, Format::Toml, "task.toml").unwrap_err();
    assert!(
        e.to_string().starts_with(
            "task.toml: catalog[1].segments: `design` takes catalog tubes of the constant form"
        ),
        "{e}"
    );
}
