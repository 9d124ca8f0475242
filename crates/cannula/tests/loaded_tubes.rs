//! The loaded model (Cosserat rods) on tubes as they are made (docs/tubes.md, docs/loads.md):
//! precurvature segments, sampled profiles and keyed chains. At zero load it must be the
//! torsion model's general form; segments that describe the constant form must give the
//! constant form's loaded answer; a straight segmented tube under a small load is a beam;
//! the solutions keep their invariants and boundary conditions; the tip compliance and the
//! actuation Jacobian agree with central differences.

use cannula::mechanics::loaded::sensitivity::sensitivity;
use cannula::mechanics::loaded::{LoadedSolution, LoadedSolver};
use cannula::model::{Loads, PointForce, Precurvature, Profile, Segment};
use cannula::{Configuration, Robot, Rotation, Solution, SolverOptions, Tube};
use nalgebra::{Matrix3, Matrix6, Vector3};

fn loaded(robot: &Robot, config: &Configuration, loads: &Loads) -> LoadedSolution {
    LoadedSolver::new(SolverOptions::default(), loads.clone())
        .unwrap()
        .solve(robot, config)
        .unwrap()
}

fn torsion(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

fn seg(length: f64, u: [f64; 3]) -> Segment {
    Segment {
        length,
        precurvature: Vector3::from(u),
    }
}

fn segmented(length: f64, segments: Vec<Segment>, ei: f64, gj: f64) -> Tube {
    Tube::new(length, 0.0, ei, gj).with_precurvature(Precurvature::Segments(segments))
}

fn profiled(length: f64, arc: Vec<f64>, u: Vec<[f64; 3]>, ei: f64, gj: f64) -> Tube {
    let profile = Profile {
        arc_length: arc,
        precurvature: u.into_iter().map(Vector3::from).collect(),
    };
    Tube::new(length, 0.0, ei, gj).with_precurvature(Precurvature::Profile(profile))
}

/// A tube with a cross-section and nitinol's density, for gravity.
fn heavy(t: Tube, od: f64, id: f64) -> Tube {
    t.with_diameters(od, id).with_density(6450.0)
}

fn example(name: &str) -> (Robot, Configuration) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    let file = cannula::io::load(std::path::Path::new(&format!("{root}/{name}.toml"))).unwrap();
    (file.robot, file.configuration.unwrap())
}

/// Base rotations agreeing with the keys: ψ_i = ψ_{i+1} + key_angle, from `root` outward.
fn keyed_rotations(robot: &Robot, mut rot: Vec<f64>) -> Vec<f64> {
    for i in (0..rot.len() - 1).rev() {
        if let Some(k) = robot.tubes()[i].key {
            rot[i] = rot[i + 1] + k;
        }
    }
    rot
}

/// Robots of every form: the examples, out-of-plane segments, profiles (with an actuator
/// input), keyed chains with a member ending inside the chain, beside an unkeyed tube and
/// split by a retracted member.
fn robots() -> Vec<(String, Robot, Configuration)> {
    let mut out = Vec::new();
    for name in ["segmented-tube", "profiled-tube", "keyed-three"] {
        let (r, c) = example(name);
        out.push((name.to_string(), r, c));
    }
    let shaped = segmented(
        0.30,
        vec![
            seg(0.20, [0.0, 0.0, 0.0]),
            seg(0.06, [10.0, 0.0, 0.0]),
            seg(0.04, [3.0, -8.0, 20.0]),
        ],
        1.0,
        0.77,
    );
    let ramp = profiled(
        0.40,
        vec![0.0, 0.28, 0.34, 0.40],
        vec![[0.0; 3], [0.0; 3], [8.0, 0.0, 0.0], [20.0, 3.0, -5.0]],
        1.4,
        1.1,
    );
    let outer = Tube::new(0.25, 6.0, 2.0, 1.5).with_curved_length(0.07);
    let pair = Robot::new(vec![shaped.clone(), outer.clone()]).unwrap();
    out.push((
        "segments with u*_y and a jump of u*_z, beside a circular tube".into(),
        pair,
        Configuration::with_base_rotation(vec![0.13, 0.05], vec![0.4, 2.2]),
    ));
    let three = Robot::new(vec![ramp.clone(), shaped.clone(), outer.clone()]).unwrap();
    out.push((
        "profile, segments and a circular tube, actuator rotation".into(),
        three,
        Configuration::with_actuator_rotation(vec![0.15, 0.11, 0.06], vec![0.3, -1.2, 2.0]),
    ));
    let keyed = Robot::new(vec![
        Tube::new(0.3, 14.0, 0.4, 0.31).with_key(1.1),
        shaped.clone().with_key(-0.6),
        Tube::new(0.3, 5.0, 1.6, 1.23).with_curved_length(0.2),
    ])
    .unwrap();
    out.push((
        "keyed chain of three, the middle member segmented, ending inside the chain".into(),
        keyed.clone(),
        Configuration::with_base_rotation(
            vec![0.12, 0.08, 0.10],
            keyed_rotations(&keyed, vec![0.0, 0.0, 0.4]),
        ),
    ));
    out.push((
        "keyed chain split by a retracted member".into(),
        keyed.clone(),
        Configuration::with_base_rotation(
            vec![0.12, -0.01, 0.07],
            keyed_rotations(&keyed, vec![0.0, 0.0, -0.3]),
        ),
    ));
    let beside = Robot::new(vec![
        ramp.with_key(0.7),
        Tube::new(0.3, 9.0, 0.9, 0.69).with_torsion(4.0),
        outer,
    ])
    .unwrap();
    out.push((
        "keyed profile and helix beside an unkeyed circular tube".into(),
        beside.clone(),
        Configuration::with_base_rotation(
            vec![0.14, 0.09, 0.05],
            keyed_rotations(&beside, vec![0.0, 1.0, -2.5]),
        ),
    ));
    out
}

/// Largest position and frame difference over 201 arc lengths, of the tip angles and of
/// the base twists.
fn difference(a: &LoadedSolution, b: &Solution) -> [f64; 4] {
    assert_eq!(a.length(), b.length());
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for i in 0..=200 {
        let s = a.length() * i as f64 / 200.0;
        dp = dp.max((a.position(s) - b.position(s)).norm());
        dr = dr.max((a.frame(s) - b.frame(s)).abs().max());
    }
    let most = |x: Vec<Option<f64>>, y: Vec<Option<f64>>| {
        x.iter()
            .zip(&y)
            .map(|(x, y)| match (x, y) {
                (Some(x), Some(y)) => (x - y).abs(),
                (None, None) => 0.0,
                _ => f64::INFINITY,
            })
            .fold(0.0, f64::max)
    };
    let da = most(a.tip_angles(), b.tip_angles());
    let dt = most(a.base_twist(), b.base_twist());
    [dp, dr, da, dt]
}

#[test]
fn zero_load_equals_the_torsion_model() {
    let mut worst = 0.0f64;
    for (name, robot, config) in robots() {
        let a = loaded(&robot, &config, &Loads::default());
        let b = torsion(&robot, &config);
        let [dp, dr, da, dt] = difference(&a, &b);
        eprintln!("{name}: |Δp| ≤ {dp:.2e} m, |ΔR| ≤ {dr:.2e}, tip angles {da:.2e} rad, base twist {dt:.2e} 1/m");
        assert!(dp <= 1e-12, "{name}: positions differ by {dp:e} m");
        assert!(dr <= 1e-11, "{name}: frames differ by {dr:e}");
        assert!(da <= 1e-10, "{name}: tip angles differ by {da:e} rad");
        assert!(dt <= 1e-9, "{name}: base twists differ by {dt:e} 1/m");
        for s in [0.0, 0.3 * a.length(), a.length()] {
            for tube in 0..robot.len() {
                let (x, y) = (a.psi(tube, s), b.psi(tube, s));
                assert_eq!(x.is_some(), y.is_some(), "{name}: ψ of tube {tube} at {s}");
                if let (Some(x), Some(y)) = (x, y) {
                    assert!((x - y).abs() <= 1e-10, "{name}: ψ_{tube}({s}): {x} vs {y}");
                }
            }
        }
        assert!(a.base_force().norm() < 1e-12 && a.base_moment().norm() < 1e-12);
        worst = worst.max(dp);
    }
    eprintln!("largest position difference at zero load: {worst:.2e} m");
}

/// A constant-form robot (a helix, a circular tube with a straight part) and the same
/// tubes given as segments (the curved part split in two, so that the general equations
/// integrate it); and a constant-form robot curved over the whole length of its tubes and
/// the same tubes as profiles of constant samples.
fn constant_form_twins() -> Vec<[(&'static str, Robot); 2]> {
    let (od, id) = (2.0e-3, 1.6e-3);
    let pair = |a: Tube, b: Tube| {
        Robot::new(vec![heavy(a, od, id), heavy(b, od + 0.6e-3, id + 0.6e-3)]).unwrap()
    };
    let helix = Tube::new(0.30, 10.0, 0.8, 0.6).with_torsion(4.0);
    let arc = Tube::new(0.25, 7.0, 1.5, 1.2);
    let constant = pair(
        helix.clone().with_curved_length(0.09),
        arc.clone().with_curved_length(0.06),
    );
    let split = pair(
        segmented(
            0.30,
            vec![
                seg(0.21, [0.0; 3]),
                seg(0.05, [10.0, 0.0, 4.0]),
                seg(0.04, [10.0, 0.0, 4.0]),
            ],
            0.8,
            0.6,
        ),
        segmented(
            0.25,
            vec![
                seg(0.19, [0.0; 3]),
                seg(0.03, [7.0, 0.0, 0.0]),
                seg(0.03, [7.0, 0.0, 0.0]),
            ],
            1.5,
            1.2,
        ),
    );
    let sampled = pair(
        profiled(
            0.30,
            vec![0.0, 0.21, 0.30],
            vec![[10.0, 0.0, 4.0]; 3],
            0.8,
            0.6,
        ),
        profiled(
            0.25,
            vec![0.0, 0.1, 0.19, 0.25],
            vec![[7.0, 0.0, 0.0]; 4],
            1.5,
            1.2,
        ),
    );
    [
        [("constant form", constant), ("segments", split)],
        [
            ("constant form, curved throughout", pair(helix, arc)),
            ("profile of constant samples", sampled),
        ],
    ]
    .into()
}

fn twin_loads() -> Loads {
    Loads {
        tip_force: Vector3::new(0.3, -0.5, 0.2),
        tip_moment: Vector3::new(0.01, 0.0, -0.02),
        gravity: Vector3::new(0.0, -9.81, 0.0),
        point_forces: vec![PointForce {
            s: 0.05,
            force: Vector3::new(-0.2, 0.1, 0.0),
        }],
        ..Loads::default()
    }
}

#[test]
fn segments_equal_to_the_constant_form_give_its_loaded_answer() {
    let loads = twin_loads();
    let configs = [
        Configuration::with_actuator_rotation(vec![0.14, 0.08], vec![0.5, 2.4]),
        Configuration::with_base_rotation(vec![0.11, 0.09], vec![-0.3, 1.0]),
    ];
    for config in &configs {
        for [(_, constant), (name, robot)] in constant_form_twins() {
            let reference = loaded(&constant, config, &loads);
            let ref_sens = sensitivity(&reference).unwrap();
            let sol = loaded(&robot, config, &loads);
            let dp = (0..=200)
                .map(|i| {
                    let s = sol.length() * i as f64 / 200.0;
                    (sol.position(s) - reference.position(s)).norm()
                })
                .fold(0.0, f64::max);
            let dr = (sol.tip_rotation() - reference.tip_rotation()).abs().max();
            let dm = (sol.base_moment() - reference.base_moment()).norm();
            eprintln!("{name}: |Δp| ≤ {dp:.2e} m, tip frame {dr:.2e}, base moment {dm:.2e} N·m");
            assert!(dp <= 1e-12, "{name}: positions differ by {dp:e} m");
            assert!(dr <= 1e-11, "{name}: tip frames differ by {dr:e}");
            assert!(dm <= 1e-12, "{name}: base moments differ by {dm:e} N·m");
            // The general code's matrices are the classic code's.
            let sens = sensitivity(&sol).unwrap();
            let c = &ref_sens.tip_compliance;
            let err = (sens.tip_compliance - c).abs().max();
            assert!(err <= 1e-9 * c.abs().max(), "{name}: compliance {err:e}");
            let j = &ref_sens.actuation_jacobian;
            let err = (&sens.actuation_jacobian - j).abs().max();
            assert!(err <= 1e-9 * j.abs().max(), "{name}: Jacobian {err:e}");
        }
    }
}

/// A straight tube (u*_xy = 0) given as segments of pure twist u*_z, and a keyed pair of
/// such tubes: under a small tip force and moment the beam of the summed stiffness, its
/// compliance that of a cantilever (δ = FL³/3EI, θ = FL²/2EI, ML/EI, ML/ΣGJ).
#[test]
fn a_straight_segmented_tube_is_a_beam() {
    let twisted = |length: f64, ei: f64, gj: f64| {
        segmented(
            length,
            vec![
                seg(0.5 * length, [0.0, 0.0, 6.0]),
                seg(0.5 * length, [0.0, 0.0, -15.0]),
            ],
            ei,
            gj,
        )
    };
    let l = 0.12;
    let one = Robot::new(vec![twisted(0.3, 1.3, 0.9)]).unwrap();
    let keyed = Robot::new(vec![
        twisted(0.3, 0.6, 0.4).with_key(0.8),
        twisted(0.28, 1.1, 0.95),
    ])
    .unwrap();
    let cases = [
        (
            one,
            Configuration::with_base_rotation(vec![l], vec![0.2]),
            1.3,
            0.9,
        ),
        (
            keyed,
            Configuration::with_base_rotation(vec![l, l], vec![1.1, 0.3]),
            1.7,
            1.35,
        ),
    ];
    for (robot, config, ei, gj) in cases {
        // F L²/EI = 1e-4: the nonlinear part of the deflection is ~1e-8 of it.
        let f = 1e-4 * ei / (l * l);
        let m = 1e-4 * gj / l;
        let loads = Loads {
            tip_force: Vector3::new(f, 0.0, 0.0),
            tip_moment: Vector3::new(0.0, 0.0, m),
            ..Loads::default()
        };
        let sol = loaded(&robot, &config, &loads);
        let free = loaded(&robot, &config, &Loads::default());
        let tip = sol.tip_position();
        let beam = f * l.powi(3) / (3.0 * ei);
        assert!(free.tip_position().xy().norm() < 1e-15);
        assert!(
            (tip.x - beam).abs() < 1e-6 * beam,
            "deflection {} vs {beam}",
            tip.x
        );
        // The tip turns about z by M L/ΣGJ against the free tube.
        let turn = sol.tip_rotation() * free.tip_rotation().transpose();
        let angle = turn[(1, 0)].atan2(turn[(0, 0)]);
        let expected = m * l / gj;
        assert!(
            (angle - expected).abs() < 1e-5 * expected,
            "twist {angle} vs {expected}"
        );
        let c = sensitivity(&free).unwrap().tip_compliance;
        let mut beam_c = Matrix6::zeros();
        let (a, b, e, t) = (l.powi(3) / (3.0 * ei), l * l / (2.0 * ei), l / ei, l / gj);
        beam_c[(0, 0)] = a;
        beam_c[(1, 1)] = a;
        beam_c[(0, 4)] = b;
        beam_c[(4, 0)] = b;
        beam_c[(1, 3)] = -b;
        beam_c[(3, 1)] = -b;
        beam_c[(3, 3)] = e;
        beam_c[(4, 4)] = e;
        beam_c[(5, 5)] = t;
        let err = (c - beam_c).abs().max();
        assert!(
            err < 1e-10 * beam_c.abs().max(),
            "compliance off by {err:e}:\n{c}"
        );
    }
}

/// Loads of every kind for the invariants and the derivatives: tip force and moment, a
/// lateral line force, gravity across the axis and a point force.
fn all_loads() -> Loads {
    Loads {
        tip_force: Vector3::new(-0.2, 0.15, 0.05),
        tip_moment: Vector3::new(0.004, -0.003, 0.006),
        distributed_force: Vector3::new(0.3, 0.0, -0.2),
        gravity: Vector3::new(0.0, -9.81, 0.0),
        point_forces: vec![PointForce {
            s: 0.045,
            force: Vector3::new(0.0, 0.2, 0.1),
        }],
    }
}

/// The robots of [`robots`] with cross-sections (for gravity).
fn heavy_robots() -> Vec<(String, Robot, Configuration)> {
    robots()
        .into_iter()
        .map(|(name, robot, config)| {
            let tubes = robot
                .tubes()
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    let od = 1.2e-3 + 0.5e-3 * i as f64;
                    heavy(t.clone(), od, od - 0.3e-3)
                })
                .collect();
            (name, Robot::new(tubes).unwrap(), config)
        })
        .collect()
}

#[test]
fn loaded_solutions_keep_their_invariants_and_boundary_conditions() {
    let loads = all_loads();
    for (name, robot, config) in heavy_robots() {
        let sol = loaded(&robot, &config, &loads);
        let l = sol.length();
        let h = 1e-6 * l;
        // Off the break points, where p'' jumps (the differences would see it).
        for i in 0..=100 {
            let s = l * (i as f64 + 0.37) / 101.4;
            let r = sol.frame(s);
            let orth = (r.transpose() * r - Matrix3::identity()).abs().max();
            assert!(orth < 1e-11, "{name}: RᵀR − I = {orth:e} at {s}");
            assert!(
                (r.determinant() - 1.0).abs() < 1e-11,
                "{name}: det R at {s}"
            );
            let dp = (sol.position(s + h) - sol.position(s - h)) / (2.0 * h);
            assert!(
                (dp.norm() - 1.0).abs() < 1e-7,
                "{name}: |p'| = {} at {s}",
                dp.norm()
            );
            assert!((dp - r.column(2)).norm() < 1e-7, "{name}: p' ≠ R e₃ at {s}");
        }
        assert_eq!(sol.position(0.0), Vector3::zeros());
        // n(L) = F, m(L) = M to the solver's tolerance (1e-11 on each residual scaled by
        // L²/EI, L/EI or L/GJ: n is exact by construction), n(0) in closed form.
        let tip_n = (sol.internal_force(l) - loads.tip_force).norm();
        let tip_m = (sol.internal_moment(l) - loads.tip_moment).norm();
        let stiff = stiffness_scale(&robot, &config);
        assert!(tip_n < 1e-12, "{name}: n(L) − F = {tip_n:e} N");
        assert!(
            tip_m * l / stiff < 2e-11,
            "{name}: m(L) − M = {tip_m:e} N·m"
        );
        let weight: Vector3<f64> = (0..robot.len())
            .filter(|&i| config.extension[i] > 0.0)
            .map(|i| {
                let t = &robot.tubes()[i];
                loads.gravity * (6450.0 * t.area().unwrap()) * config.extension[i]
            })
            .sum();
        let n0 =
            loads.tip_force + loads.point_forces[0].force + loads.distributed_force * l + weight;
        let base = (sol.base_force() - n0).norm();
        assert!(base < 1e-12, "{name}: n(0) off by {base:e} N");
        torsional_ends(&name, &robot, &config, &sol, &loads);
    }
}

/// The larger of Σ EI and Σ GJ over the tubes present at s = 0 (N·m²): a moment of the
/// solver's tolerance (on residuals scaled by L/EI or L/GJ) is about 1e-11 of it over L.
fn stiffness_scale(robot: &Robot, config: &Configuration) -> f64 {
    let present = || (0..robot.len()).filter(|&i| config.extension[i] > 0.0);
    let ei: f64 = present().map(|i| robot.tubes()[i].bending_stiffness).sum();
    let gj: f64 = present()
        .map(|i| robot.tubes()[i].torsional_stiffness)
        .sum();
    ei.max(gj)
}

/// Zero torsional moment where each body (tube or keyed chain) ends, M·t at the tip for
/// the tube carrying the tip moment; rotations as given at s = 0.
fn torsional_ends(
    name: &str,
    robot: &Robot,
    config: &Configuration,
    sol: &LoadedSolution,
    loads: &Loads,
) {
    let l = sol.length();
    let e = &config.extension;
    // Bodies: the runs of a keyed chain's present members (a retracted one splits it).
    let bodies = robot.chains().into_iter().flat_map(|chain| {
        let mut runs = vec![Vec::new()];
        for i in chain {
            match e[i] > 0.0 {
                true => runs.last_mut().unwrap().push(i),
                false => runs.push(Vec::new()),
            }
        }
        runs.into_iter().filter(|r| !r.is_empty())
    });
    let carrier = (0..robot.len()).find(|&i| e[i] == l).unwrap();
    for body in bodies {
        let end = body.iter().map(|&i| e[i]).fold(f64::MIN, f64::max);
        let level: Vec<usize> = body.iter().copied().filter(|&i| e[i] == end).collect();
        let moment: f64 = level
            .iter()
            .map(|&i| robot.tubes()[i].torsional_stiffness * sol.torsional_strain(i, e[i]).unwrap())
            .sum();
        let expected = if level.contains(&carrier) {
            loads
                .tip_moment
                .dot(&sol.tip_rotation().column(2).into_owned())
        } else {
            0.0
        };
        assert!(
            (moment - expected).abs() * l / stiffness_scale(robot, config) < 2e-11,
            "{name}: torsional moment {moment:e} at the end of tubes {level:?}, expected {expected:e}"
        );
    }
    if let Rotation::Base(psi) = &config.rotation {
        for (i, want) in psi.iter().enumerate() {
            if let Some(got) = sol.psi(i, 0.0) {
                assert!(
                    (got - want).abs() < 1e-12,
                    "{name}: ψ_{i}(0) = {got}, {want}"
                );
            }
        }
    }
}

/// Tip position and rotation of a loaded solve.
fn tip_pose(robot: &Robot, config: &Configuration, loads: &Loads) -> (Vector3<f64>, Matrix3<f64>) {
    let sol = loaded(robot, config, loads);
    (sol.tip_position(), sol.tip_rotation())
}

/// Central difference of [tip position; rotation vector] (δR = [δθ]× R).
fn central(
    plus: (Vector3<f64>, Matrix3<f64>),
    minus: (Vector3<f64>, Matrix3<f64>),
    r0: &Matrix3<f64>,
    h: f64,
) -> [f64; 6] {
    let dp = (plus.0 - minus.0) / (2.0 * h);
    let w = (plus.1 - minus.1) * r0.transpose() / (2.0 * h);
    [
        dp[0],
        dp[1],
        dp[2],
        0.5 * (w[(2, 1)] - w[(1, 2)]),
        0.5 * (w[(0, 2)] - w[(2, 0)]),
        0.5 * (w[(1, 0)] - w[(0, 1)]),
    ]
}

/// The robots whose derivatives are checked: no two break points of a tube level (the
/// derivative in extension would be one-sided there).
fn derivative_cases() -> Vec<(String, Robot, Configuration)> {
    heavy_robots()
        .into_iter()
        .filter(|(name, ..)| !name.contains("split"))
        .collect()
}

#[test]
fn compliance_matches_central_differences() {
    let loads = all_loads();
    for (name, robot, config) in derivative_cases() {
        let sol = loaded(&robot, &config, &loads);
        let c = sensitivity(&sol).unwrap().tip_compliance;
        let r0 = sol.tip_rotation();
        let l = sol.length();
        let ei: f64 = (0..robot.len())
            .filter(|&i| config.extension[i] > 0.0)
            .map(|i| robot.tubes()[i].bending_stiffness)
            .sum();
        for k in 0..6 {
            let h = 2e-5 * if k < 3 { ei / (l * l) } else { ei / l };
            let shifted = |d: f64| {
                let mut lo = loads.clone();
                match k < 3 {
                    true => lo.tip_force[k] += d,
                    false => lo.tip_moment[k - 3] += d,
                }
                tip_pose(&robot, &config, &lo)
            };
            let fd = central(shifted(h), shifted(-h), &r0, h);
            for i in 0..6 {
                let scale = c.abs().max();
                assert!(
                    (c[(i, k)] - fd[i]).abs() < 1e-6 * scale,
                    "{name}: C[{i}][{k}] = {} vs {}",
                    c[(i, k)],
                    fd[i]
                );
            }
        }
    }
}

/// The configuration with input `k` moved by `d`: extension k < N of one tube, or the
/// rotation of tube k − N with every tube keyed to it (a keyed chain turns as one).
fn moved(robot: &Robot, config: &Configuration, k: usize, d: f64) -> Configuration {
    let n = robot.len();
    let mut c = config.clone();
    if k < n {
        c.extension[k] += d;
        return c;
    }
    let mut v = c.rotation.values().to_vec();
    let chain = robot
        .chains()
        .into_iter()
        .find(|ch| ch.contains(&(k - n)))
        .unwrap();
    for i in chain {
        v[i] += d;
    }
    c.rotation = match c.rotation {
        Rotation::Base(_) => Rotation::Base(v),
        Rotation::Actuator(_) => Rotation::Actuator(v),
    };
    c
}

#[test]
fn actuation_jacobian_matches_central_differences() {
    let loads = all_loads();
    for (name, robot, config) in derivative_cases() {
        let sol = loaded(&robot, &config, &loads);
        let jac = sensitivity(&sol).unwrap().actuation_jacobian;
        let r0 = sol.tip_rotation();
        let n = robot.len();
        let h = 1e-6;
        for k in 0..2 * n {
            let fd = central(
                tip_pose(&robot, &moved(&robot, &config, k, h), &loads),
                tip_pose(&robot, &moved(&robot, &config, k, -h), &loads),
                &r0,
                h,
            );
            // A chain's rotation is reported in its root's (outermost member's) column.
            let root = k >= n && robot.tubes()[k - n].key.is_none();
            let keyed_member = k >= n && !root;
            for i in 0..6 {
                let (an, want) = match keyed_member {
                    true => (jac[(i, k)], 0.0),
                    false => (jac[(i, k)], fd[i]),
                };
                assert!(
                    (an - want).abs() < 1e-6 * (1.0 + an.abs()),
                    "{name}: ∂{i}/∂{k}: {an} vs {want}"
                );
            }
        }
    }
}
