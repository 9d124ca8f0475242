//! The loaded model (Cosserat rod of concentric tubes) against the torsion model at zero load
//! and against closed forms: the Euler elastica cantilever and pure tip moments on arcs.

use cannula::mechanics::loaded::{LoadedSolution, LoadedSolver};
use cannula::model::{Loads, PointForce};
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair, single_arc_tip};
use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn loaded(robot: &Robot, config: &Configuration, loads: Loads) -> LoadedSolution {
    LoadedSolver::new(SolverOptions::default(), loads)
        .unwrap()
        .solve(robot, config)
        .unwrap()
}

fn torsion(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

/// Largest position and frame difference over 201 arc lengths, and of the tip angles.
fn difference(a: &LoadedSolution, b: &Solution) -> (f64, f64, f64) {
    assert_eq!(a.length(), b.length());
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for i in 0..=200 {
        let s = a.length() * i as f64 / 200.0;
        dp = dp.max((a.position(s) - b.position(s)).norm());
        dr = dr.max((a.frame(s) - b.frame(s)).abs().max());
    }
    let mut da = 0.0f64;
    for (x, y) in a.tip_angles().iter().zip(b.tip_angles()) {
        if let (Some(x), Some(y)) = (x, y) {
            da = da.max((x - y).abs());
        }
    }
    (dp, dr, da)
}

fn test_robots() -> Vec<(String, Robot, Configuration)> {
    let mut out = Vec::new();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    for name in [
        "paper-pair",
        "helical-pair",
        "nitinol-three-tube",
        "loaded-pair",
    ] {
        let file = cannula::io::load(std::path::Path::new(&format!("{root}/{name}.toml"))).unwrap();
        out.push((name.to_string(), file.robot, file.configuration.unwrap()));
    }
    for angle in [0.0, 1.0, 2.792526803190927, PI] {
        out.push((
            format!("paper pair at {angle}"),
            paper_pair(12.0),
            paper_configuration(0.1, angle),
        ));
    }
    let (r, c) = nitinol_three();
    out.push(("nitinol three".into(), r, c));
    // Tubes ending at different arc lengths, straight parts, a helix, actuator rotation.
    let tubes = vec![
        Tube::new(0.35, 14.0, 0.8, 0.6).with_curved_length(0.08),
        Tube::new(0.3, 8.0, 1.5, 1.1)
            .with_torsion(3.0)
            .with_curved_length(0.12),
        Tube::new(0.2, 4.0, 2.5, 2.0).with_curved_length(0.05),
    ];
    let robot = Robot::new(tubes).unwrap();
    out.push((
        "staggered, base rotation".into(),
        robot.clone(),
        Configuration::with_base_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
    ));
    out.push((
        "staggered, actuator rotation".into(),
        robot.clone(),
        Configuration::with_actuator_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
    ));
    out.push((
        "tied extensions, one retracted".into(),
        robot,
        Configuration::with_base_rotation(vec![0.12, 0.12, -0.01], vec![0.0, 1.5, 0.0]),
    ));
    out
}

#[test]
fn zero_load_equals_the_torsion_model() {
    for (name, robot, config) in test_robots() {
        let a = loaded(&robot, &config, Loads::default());
        let b = torsion(&robot, &config);
        let (dp, dr, da) = difference(&a, &b);
        assert!(dp <= 1e-12, "{name}: positions differ by {dp:e} m");
        assert!(dr <= 1e-11, "{name}: frames differ by {dr:e}");
        assert!(da <= 1e-10, "{name}: tip angles differ by {da:e} rad");
        assert!(a.base_force().norm() < 1e-12 && a.base_moment().norm() < 1e-12);
        assert_eq!(a.stats().load_steps, 0);
    }
}

fn straight(length: f64, ei: f64) -> Tube {
    Tube::new(length, 0.0, ei, ei / 1.3)
}

/// Tip of the cantilever elastica for α = F L²/EI = 1, force perpendicular to the base
/// tangent (classical values).
fn check_elastica(robot: &Robot, config: &Configuration, ei: f64, l: f64) {
    let f = ei / (l * l);
    let loads = Loads {
        tip_force: Vector3::new(0.0, f, 0.0),
        ..Loads::default()
    };
    let sol = loaded(robot, config, loads);
    let tip = sol.tip_position();
    let t = sol.tip_rotation().column(2).into_owned();
    let angle = t[1].atan2(t[2]);
    assert!(
        (tip[1] / l - 0.3017208).abs() < 1e-7,
        "y/L = {}",
        tip[1] / l
    );
    assert!(
        (tip[2] / l - 0.9435668).abs() < 1e-7,
        "x/L = {}",
        tip[2] / l
    );
    assert!((angle - 0.4613520).abs() < 1e-7, "tip angle {angle}");
    assert!(tip[0].abs() < 1e-14);
    // The base carries the whole force and its moment about the base.
    assert!((sol.base_force() - Vector3::new(0.0, f, 0.0)).norm() < 1e-9 * f);
    let moment = tip.cross(&Vector3::new(0.0, f, 0.0));
    assert!((sol.base_moment() - moment).norm() < 1e-9 * f * l);
}

#[test]
fn elastica_one_straight_tube() {
    let (l, ei) = (0.12, 0.7);
    let robot = Robot::new(vec![straight(0.3, ei)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.4]);
    check_elastica(&robot, &config, ei, l);
}

#[test]
fn elastica_several_straight_tubes_with_their_stiffness_summed() {
    let l = 0.1;
    let robot = Robot::new(vec![
        straight(0.3, 0.5),
        straight(0.25, 1.2),
        straight(0.2, 2.0),
    ])
    .unwrap();
    let config = Configuration::with_base_rotation(vec![l, l, l], vec![0.0, 1.0, 2.0]);
    check_elastica(&robot, &config, 3.7, l);
}

/// Largest distance of the backbone from the arc of curvature `kappa` in the plane of angle θ.
fn arc_deviation(sol: &LoadedSolution, kappa: f64, theta: f64) -> f64 {
    (0..=100)
        .map(|i| {
            let s = sol.length() * i as f64 / 100.0;
            (sol.position(s) - single_arc_tip(kappa, theta, s)).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn pure_tip_moment_bends_an_arc_by_m_over_ei() {
    let (kappa, ei, l, theta) = (10.0, 0.8, 0.15, 0.7);
    let robot = Robot::new(vec![Tube::new(0.3, kappa, ei, ei / 1.3)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![theta]);
    for m in [-3.0, 1.5, 6.0] {
        let axis = Vector3::new(theta.cos(), theta.sin(), 0.0);
        let sol = loaded(
            &robot,
            &config,
            Loads {
                tip_moment: axis * m,
                ..Loads::default()
            },
        );
        let dev = arc_deviation(&sol, kappa + m / ei, theta);
        assert!(dev < 1e-12, "M = {m}: off the arc by {dev:e} m");
    }
}

#[test]
fn pure_tip_moment_on_coplanar_tubes() {
    let (ei1, ei2, k1, k2, l) = (0.6, 1.4, 14.0, 5.0, 0.1);
    let robot = Robot::new(vec![
        Tube::new(0.3, k1, ei1, 0.5),
        Tube::new(0.25, k2, ei2, 1.1),
    ])
    .unwrap();
    let m = 0.9;
    for (second, sign) in [(0.0, 1.0), (PI, -1.0)] {
        let config = Configuration::with_base_rotation(vec![l, l], vec![0.0, second]);
        let sol = loaded(
            &robot,
            &config,
            Loads {
                tip_moment: Vector3::new(m, 0.0, 0.0),
                ..Loads::default()
            },
        );
        let kappa = (ei1 * k1 + sign * ei2 * k2 + m) / (ei1 + ei2);
        let dev = arc_deviation(&sol, kappa, 0.0);
        assert!(
            dev < 1e-12,
            "second tube at {second}: off the arc by {dev:e} m"
        );
    }
}

#[test]
fn point_force_at_the_tip_equals_a_tip_force() {
    let robot = paper_pair(12.0);
    let config = paper_configuration(0.1, 1.0);
    let f = Vector3::new(0.3, -0.2, 0.1);
    let a = loaded(
        &robot,
        &config,
        Loads {
            tip_force: f,
            ..Loads::default()
        },
    );
    let b = loaded(
        &robot,
        &config,
        Loads {
            point_forces: vec![PointForce { s: 0.1, force: f }],
            ..Loads::default()
        },
    );
    assert!((a.tip_position() - b.tip_position()).norm() < 1e-14);
    // Halfway, the force is carried on the proximal half only: n jumps by −F there.
    let c = loaded(
        &robot,
        &config,
        Loads {
            point_forces: vec![PointForce { s: 0.05, force: f }],
            ..Loads::default()
        },
    );
    assert!((c.internal_force(0.02) - f).norm() < 1e-9);
    assert!(c.internal_force(0.08).norm() < 1e-9);
}

#[test]
fn uniform_load_on_a_straight_cantilever_matches_small_deflection_theory() {
    // w L⁴/(8 EI) for a small distributed load; the gravity path gives the same shape.
    let (l, ei) = (0.1, 2.0);
    let robot = Robot::new(vec![straight(0.3, ei)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.0]);
    let w = 1e-3;
    let sol = loaded(
        &robot,
        &config,
        Loads {
            distributed_force: Vector3::new(w, 0.0, 0.0),
            ..Loads::default()
        },
    );
    let expected = w * l.powi(4) / (8.0 * ei);
    let got = sol.tip_position()[0];
    assert!(
        (got - expected).abs() < 1e-6 * expected,
        "{got} vs {expected}"
    );
    let tube = straight(0.3, ei)
        .with_diameters(2e-3, 1e-3)
        .with_density(6450.0);
    let area = tube.area().unwrap();
    let robot = Robot::new(vec![tube]).unwrap();
    let g = w / (6450.0 * area);
    let sol_g = loaded(
        &robot,
        &config,
        Loads {
            gravity: Vector3::new(g, 0.0, 0.0),
            ..Loads::default()
        },
    );
    assert!((sol_g.tip_position() - sol.tip_position()).norm() < 1e-15);
}

use cannula::mechanics::loaded::sensitivity::sensitivity;
use nalgebra::{Matrix3, Matrix6};

/// Tip position and rotation of a loaded solve.
fn tip_pose(robot: &Robot, config: &Configuration, loads: &Loads) -> (Vector3<f64>, Matrix3<f64>) {
    let sol = loaded(robot, config, loads.clone());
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

/// Steps of 2e-5 of the load scales EI/L² and EI/L: round-off and truncation both ≲1e-8.
fn compliance_by_differences(robot: &Robot, config: &Configuration, loads: &Loads) -> Matrix6<f64> {
    let r0 = tip_pose(robot, config, loads).1;
    let l = config.robot_length();
    let ei: f64 = robot
        .tubes()
        .iter()
        .zip(&config.extension)
        .filter(|(_, &e)| e > 0.0)
        .map(|(t, _)| t.bending_stiffness)
        .sum();
    let mut c = Matrix6::zeros();
    for k in 0..6 {
        let h = 2e-5 * if k < 3 { ei / (l * l) } else { ei / l };
        let mut lp = loads.clone();
        let mut lm = loads.clone();
        if k < 3 {
            lp.tip_force[k] += h;
            lm.tip_force[k] -= h;
        } else {
            lp.tip_moment[k - 3] += h;
            lm.tip_moment[k - 3] -= h;
        }
        let col = central(
            tip_pose(robot, config, &lp),
            tip_pose(robot, config, &lm),
            &r0,
            h,
        );
        for i in 0..6 {
            c[(i, k)] = col[i];
        }
    }
    c
}

#[test]
fn small_load_compliance_of_a_straight_tube() {
    let (l, ei, gj) = (0.1, 2.0, 1.5);
    let robot = Robot::new(vec![Tube::new(0.3, 0.0, ei, gj)]).unwrap();
    let config = Configuration::with_base_rotation(vec![l], vec![0.3]);
    let sol = loaded(&robot, &config, Loads::default());
    let c = sensitivity(&sol).unwrap().tip_compliance;
    let mut expected = Matrix6::zeros();
    let (a, b, e, t) = (l.powi(3) / (3.0 * ei), l * l / (2.0 * ei), l / ei, l / gj);
    expected[(0, 0)] = a;
    expected[(1, 1)] = a;
    expected[(0, 4)] = b;
    expected[(4, 0)] = b;
    expected[(1, 3)] = -b;
    expected[(3, 1)] = -b;
    expected[(3, 3)] = e;
    expected[(4, 4)] = e;
    expected[(5, 5)] = t;
    let err = (c - expected).abs().max();
    assert!(
        err < 1e-10 * expected.abs().max(),
        "compliance off by {err:e}:\n{c}"
    );
}

fn loaded_cases() -> Vec<(String, Robot, Configuration, Loads)> {
    let tubes = vec![
        Tube::new(0.35, 14.0, 0.8, 0.6).with_curved_length(0.08),
        Tube::new(0.3, 8.0, 1.5, 1.1)
            .with_torsion(3.0)
            .with_curved_length(0.12),
        Tube::new(0.2, 4.0, 2.5, 2.0).with_curved_length(0.05),
    ];
    let staggered = Robot::new(tubes).unwrap();
    let (nit, mut nit_config) = nitinol_three();
    // Outer tube at 0.055 m: no break points coincide (at 0.05 m its end would meet the inner
    // tube's transition, where the derivative in extension is one-sided).
    nit_config.extension[2] = 0.055;
    let dense: Vec<Tube> = nit
        .tubes()
        .iter()
        .map(|t| t.clone().with_density(6450.0))
        .collect();
    // Four and five tubes (the columns' right-hand side for four tubes is unrolled, for more
    // it is not): staggered ends, transitions between them, actuator rotation.
    let many = |count: usize| {
        let tubes: Vec<Tube> = (0..count)
            .map(|i| {
                let ei = [0.5, 0.8, 1.2, 1.8, 2.5][i];
                Tube::new(
                    0.4 - 0.05 * i as f64,
                    [14.0, 10.0, 8.0, 5.0, 3.0][i],
                    ei,
                    0.75 * ei,
                )
                .with_curved_length([0.06, 0.09, 0.07, 0.05, 0.03][i])
            })
            .collect();
        let config = Configuration::with_actuator_rotation(
            (0..count).map(|i| 0.2 - 0.04 * i as f64).collect(),
            [0.3, 2.0, -1.0, 1.2, -0.4][..count].to_vec(),
        );
        (Robot::new(tubes).unwrap(), config)
    };
    let many_loads = Loads {
        tip_force: Vector3::new(-0.2, 0.1, 0.05),
        distributed_force: Vector3::new(0.3, 0.0, -0.2),
        ..Loads::default()
    };
    let (four, four_config) = many(4);
    let (five, five_config) = many(5);
    vec![
        (
            "four tubes, tip and distributed forces".into(),
            four,
            four_config,
            many_loads.clone(),
        ),
        (
            "five tubes, tip and distributed forces".into(),
            five,
            five_config,
            many_loads,
        ),
        (
            "paper pair, tip force".into(),
            paper_pair(12.0),
            paper_configuration(0.1, 1.0),
            Loads {
                tip_force: Vector3::new(0.3, -0.2, 0.1),
                ..Loads::default()
            },
        ),
        (
            "staggered actuator, distributed and point forces".into(),
            staggered.clone(),
            Configuration::with_actuator_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
            Loads {
                tip_force: Vector3::new(-0.2, 0.1, 0.05),
                distributed_force: Vector3::new(0.5, 0.0, -0.3),
                point_forces: vec![PointForce {
                    s: 0.07,
                    force: Vector3::new(0.0, 0.4, 0.0),
                }],
                ..Loads::default()
            },
        ),
        (
            "staggered base rotation, tip moment".into(),
            staggered,
            Configuration::with_base_rotation(vec![0.16, 0.11, 0.04], vec![0.3, 2.0, -1.0]),
            Loads {
                tip_force: Vector3::new(0.1, 0.2, 0.0),
                tip_moment: Vector3::new(0.01, -0.02, 0.015),
                ..Loads::default()
            },
        ),
        (
            // Along the base axis, gravity leaves the turn of the whole robot a symmetry:
            // one rotation's column is found from it, not integrated.
            "nitinol three-tube, actuator, tip force and gravity along the axis".into(),
            Robot::new(dense.clone()).unwrap(),
            nit_config.clone(),
            Loads {
                tip_force: Vector3::new(0.05, -0.1, 0.02),
                gravity: Vector3::new(0.0, 0.0, -9.81),
                ..Loads::default()
            },
        ),
        (
            "nitinol three-tube under gravity".into(),
            Robot::new(dense).unwrap(),
            nit_config,
            Loads {
                gravity: Vector3::new(0.0, -9.81, 0.0),
                ..Loads::default()
            },
        ),
    ]
}

#[test]
fn compliance_matches_central_differences_and_is_symmetric_without_tip_moment() {
    for (name, robot, config, loads) in loaded_cases() {
        let sol = loaded(&robot, &config, loads.clone());
        let c = sensitivity(&sol).unwrap().tip_compliance;
        let fd = compliance_by_differences(&robot, &config, &loads);
        let scale = c.abs().max();
        let err = (c - fd).abs().max();
        assert!(
            err < 1e-6 * scale,
            "{name}: compliance vs differences {err:e} (scale {scale:e})"
        );
        let asym = (c - c.transpose()).abs().max();
        if loads.tip_moment == Vector3::zeros() {
            assert!(asym < 1e-9 * scale, "{name}: asymmetry {asym:e}");
        }
    }
}

#[test]
fn actuation_jacobian_matches_central_differences() {
    for (name, robot, config, loads) in loaded_cases() {
        let sol = loaded(&robot, &config, loads.clone());
        let jac = sensitivity(&sol).unwrap().actuation_jacobian;
        let r0 = sol.tip_rotation();
        let n = robot.len();
        let h = 1e-6;
        for k in 0..2 * n {
            let shifted = |delta: f64| {
                let mut c = config.clone();
                if k < n {
                    c.extension[k] += delta;
                } else {
                    let mut v = c.rotation.values().to_vec();
                    v[k - n] += delta;
                    c.rotation = match c.rotation {
                        cannula::Rotation::Base(_) => cannula::Rotation::Base(v),
                        cannula::Rotation::Actuator(_) => cannula::Rotation::Actuator(v),
                    };
                }
                tip_pose(&robot, &c, &loads)
            };
            // A tube level with another has a one-sided derivative (for a growing extension):
            // second-order forward differences there, central ones elsewhere.
            let tied =
                k < n && (0..n).any(|i| i != k && config.extension[i] == config.extension[k]);
            let fd = if tied {
                let hf = 1e-5;
                let (a, b) = (
                    central(shifted(hf), shifted(0.0), &r0, hf / 2.0),
                    central(shifted(2.0 * hf), shifted(0.0), &r0, hf),
                );
                let mut out = [0.0; 6];
                for i in 0..6 {
                    out[i] = 2.0 * a[i] - b[i];
                }
                out
            } else {
                central(shifted(h), shifted(-h), &r0, h)
            };
            // Growing a tube level with the tip tube makes it the tip tube: the tip frame jumps
            // to its material frame, so only positions have a derivative to compare there.
            let rows = if tied && sol.tip_angles()[k].is_some() && k != innermost_at_tip(&config) {
                3
            } else {
                6
            };
            for i in 0..rows {
                let an = jac[(i, k)];
                assert!(
                    (an - fd[i]).abs() < 1e-6 * (1.0 + an.abs()),
                    "{name}: ∂{i}/∂{k}: {an} vs {}",
                    fd[i]
                );
            }
        }
    }
}

fn innermost_at_tip(config: &Configuration) -> usize {
    let l = config.robot_length();
    config.extension.iter().position(|&e| e == l).unwrap()
}

/// A straight tube extended under a small constant transverse tip force: at every step of the
/// deployment the tip deflects by F L(t)³/3EI for the current length L(t) (the force follows
/// the tip), and the last step equals a cold loaded solve of the last configuration.
#[test]
fn in_a_deployment_the_tip_force_follows_the_tip() {
    use cannula::ftl::{analyze, run_deployment_with};
    use cannula::{Deployment, Waypoint};
    let (ei, gj) = (2.0, 1.5);
    let robot = Robot::new(vec![Tube::new(0.3, 0.0, ei, gj)]).unwrap();
    let f = 2e-3;
    let loads = Loads {
        tip_force: Vector3::new(0.0, f, 0.0),
        ..Loads::default()
    };
    let deployment = Deployment {
        steps: 10,
        samples: 50,
        waypoints: vec![
            Waypoint {
                t: 0.0,
                configuration: Configuration::with_base_rotation(vec![0.0], vec![0.0]),
            },
            Waypoint {
                t: 1.0,
                configuration: Configuration::with_base_rotation(vec![0.12], vec![0.0]),
            },
        ],
    };
    let mut solver = LoadedSolver::new(SolverOptions::default(), loads.clone())
        .unwrap()
        .for_deployment();
    let run = run_deployment_with(&mut solver, &robot, &deployment).unwrap();
    for (sol, config) in run.solutions.iter().zip(&run.configurations) {
        let l = config.robot_length();
        let expected = f * l.powi(3) / (3.0 * ei);
        let got = sol.tip_position()[1];
        // The elastica's first correction is of relative size (F L²/EI)² ~ 1e-10.
        assert!(
            (got - expected).abs() < 1e-7 * expected,
            "L = {l}: tip deflection {got:e}, F L³/3EI = {expected:e}"
        );
    }
    let last = run.configurations.last().unwrap();
    let cold = loaded(&robot, last, loads.clone());
    let dp = (cold.tip_position() - run.solutions.last().unwrap().tip_position()).norm();
    assert!(dp < 1e-12, "warm and cold differ by {dp:e} m");
    // A straight tube follows the leader exactly without load. Under the force, shape b at
    // the end s = L_a of a shorter shape a is y_b(L_a) = F L_a²(3L_b − L_a)/6EI, shape a
    // F L_a³/3EI: they differ by F L_a²(L_b − L_a)/2EI, and E (eq. 14) is the largest of these.
    let model = cannula::Model::Loaded(loads.clone());
    let report = analyze(&robot, &deployment, &model, &SolverOptions::default()).unwrap();
    let unloaded = report.unloaded_error().unwrap().value;
    assert!(unloaded < 1e-12, "unloaded E = {unloaded:e}");
    assert!(report.exact.possible);
    let lengths: Vec<f64> = run
        .configurations
        .iter()
        .map(|c| c.robot_length())
        .collect();
    let mut expected: f64 = 0.0;
    for (a, la) in lengths.iter().enumerate() {
        for lb in &lengths[a + 1..] {
            expected = expected.max(f * la * la * (lb - la) / (2.0 * ei));
        }
    }
    let e = report.error.value;
    assert!(
        (e - expected).abs() < 1e-5 * expected,
        "loaded E = {e:e}, small-deflection value {expected:e}"
    );
}

#[test]
fn sweep_paths_reach_load_components() {
    use cannula::study::sweep::{apply, ParamPath};
    let text = r#"
[[tubes]]
length = 0.3
curvature = 0.0
bending_stiffness = 2.0
torsional_stiffness = 1.5

[configuration]
extension = [0.1]
rotation = [0.0]
"#;
    let file = cannula::io::parse_str(text, cannula::io::Format::Toml, "t.toml").unwrap();
    let path: ParamPath = "loads.tip_force[2]".parse().unwrap();
    assert_eq!(path.to_string(), "loads.tip_force[2]");
    assert_eq!(path.unit(), "N");
    let varied = apply(&file, &path, 0.5).unwrap();
    assert_eq!(
        varied.model.loads().unwrap().tip_force,
        Vector3::new(0.0, 0.5, 0.0)
    );
    let err = "loads.tip_force[4]".parse::<ParamPath>().unwrap_err();
    assert!(err.to_string().contains("components 1 to 3"), "{err}");
    assert!("loads.weight[1]".parse::<ParamPath>().is_err());
    // Gravity needs densities and diameters: the variant is invalid, naming the key.
    let err = apply(&file, &"loads.gravity[2]".parse().unwrap(), -9.81).unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("loads.gravity[2] = -9.81: "), "{msg}");
    assert!(msg.contains("density"), "{msg}");
}
