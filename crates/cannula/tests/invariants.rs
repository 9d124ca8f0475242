//! Invariants of solved shapes, and a second, independent integration of the same model.

use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::{Matrix3, Rotation3, Vector3};

fn three_tubes() -> Robot {
    Robot::new(vec![
        Tube::new(0.4, 14.0, 0.8, 0.6).with_curved_length(0.12),
        Tube::new(0.3, 9.0, 1.5, 1.2)
            .with_torsion(4.0)
            .with_curved_length(0.1),
        Tube::new(0.2, 6.0, 3.0, 2.1).with_curved_length(0.08),
    ])
    .unwrap()
}

fn paper_pair() -> Robot {
    cannula::test_problems::paper_pair(12.0)
}

fn solve(robot: &Robot, config: &Configuration) -> Solution {
    cannula::solve(robot, config, &SolverOptions::default()).unwrap()
}

fn cases() -> Vec<(Robot, Configuration)> {
    vec![
        (
            paper_pair(),
            Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]),
        ),
        (
            paper_pair(),
            Configuration::with_base_rotation(vec![0.12, 0.05], vec![0.3, 2.0]),
        ),
        (
            three_tubes(),
            Configuration::with_base_rotation(vec![0.16, 0.11, 0.06], vec![0.0, 2.0, 4.0]),
        ),
        (
            three_tubes(),
            Configuration::with_actuator_rotation(vec![0.16, 0.11, 0.06], vec![0.5, 2.5, -1.0]),
        ),
        (
            three_tubes(),
            Configuration::with_base_rotation(vec![0.06, 0.11, 0.09], vec![1.0, -1.0, 2.5]),
        ),
    ]
}

#[test]
fn turning_every_base_angle_turns_the_shape_about_z() {
    for (robot, config) in cases() {
        let a = solve(&robot, &config);
        let gamma = 0.83;
        let mut turned = config.clone();
        turned.rotation = match &config.rotation {
            cannula::Rotation::Base(v) => {
                cannula::Rotation::Base(v.iter().map(|x| x + gamma).collect())
            }
            cannula::Rotation::Actuator(v) => {
                cannula::Rotation::Actuator(v.iter().map(|x| x + gamma).collect())
            }
        };
        let b = solve(&robot, &turned);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), gamma);
        for i in 0..=50 {
            let s = a.length() * i as f64 / 50.0;
            assert!((rz * a.position(s) - b.position(s)).norm() < 1e-12);
            assert!((rz.matrix() * a.frame(s) - b.frame(s)).abs().max() < 1e-10);
        }
    }
}

#[test]
fn frames_stay_orthonormal_and_the_backbone_has_unit_speed() {
    for (robot, config) in cases() {
        let sol = solve(&robot, &config);
        let l = sol.length();
        for i in 0..=200 {
            let s = l * i as f64 / 200.0;
            let r = sol.frame(s);
            let ortho = (r * r.transpose() - Matrix3::identity()).abs().max();
            assert!(ortho < 1e-12, "s = {s}: RRᵀ − I = {ortho:e}");
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            // p' = R e₃ (central differences of the dense positions, between the sample
            // points: at a step change of precurvature p'' jumps and central differences
            // lose their second order).
            let h = 1e-5;
            let s = l * (i as f64 + 0.371) / 200.0;
            let r = sol.frame(s);
            if s > h && s < l - h {
                let dp = (sol.position(s + h) - sol.position(s - h)) / (2.0 * h);
                let z: Vector3<f64> = r.column(2).into_owned();
                assert!((dp - z).norm() < 1e-8, "s = {s}: {dp:?} vs {z:?}");
            }
        }
        assert!(sol.position(0.0).norm() == 0.0);
    }
}

#[test]
fn boundary_conditions_and_the_moment_balance_hold() {
    for (robot, config) in cases() {
        let sol = solve(&robot, &config);
        let tubes = robot.tubes();
        let ext = &config.extension;
        for i in 0..tubes.len() {
            if ext[i] <= 0.0 {
                continue;
            }
            // Free tip: no torsional moment at s = e_i (eq. 8).
            let m_tip = sol.torsional_strain(i, ext[i]).unwrap();
            assert!(m_tip.abs() < 1e-10, "tube {i}: strain at tip {m_tip:e}");
            let psi0 = sol.psi(i, 0.0).unwrap();
            match &config.rotation {
                cannula::Rotation::Base(v) => assert!((psi0 - v[i]).abs() < 1e-10),
                cannula::Rotation::Actuator(a) => {
                    let d = tubes[i].length - ext[i];
                    let held_curved =
                        (tubes[i].precurvature.constant_form().unwrap().curved_length - ext[i])
                            .max(0.0);
                    let m0 = sol.torsional_strain(i, 0.0).unwrap();
                    let alpha = psi0
                        - d * m0
                        - tubes[i].precurvature.constant_form().unwrap().torsion * held_curved;
                    let diff = (alpha - a[i] + std::f64::consts::PI)
                        .rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    assert!(diff.abs() < 1e-10, "tube {i}: α off by {diff:e}");
                }
            }
        }
        // Σ G_iJ_i (u_iz − u_iz*) = 0 along the whole robot: the tubes' torsional moments
        // balance (eq. 7 sums to zero and every tube starts free at its tip).
        for k in 0..=100 {
            let s = sol.length() * k as f64 / 100.0;
            let total: f64 = (0..tubes.len())
                .filter_map(|i| {
                    sol.torsional_strain(i, s)
                        .map(|m| m * tubes[i].torsional_stiffness)
                })
                .sum();
            assert!(total.abs() < 1e-10, "moment sum {total:e} at s = {s}");
        }
    }
}

/// An independent method: classical RK4 with many small steps, forward from s = 0 in the
/// material frame of tube 1 (eq. 1 with u from eq. 9 and u_z = u_1z), started from the
/// solution's ψ_i(0) and u_iz(0). It must reach the same tip and find every tube free there.
#[test]
fn forward_material_frame_integration_agrees() {
    let robot = paper_pair();
    for angle in [60.0f64, 120.0, 160.0] {
        let config =
            Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, angle.to_radians()]);
        let sol = solve(&robot, &config);
        let (k, ei, gj) = (12.0, 1.0, 1.0 / 1.3);
        // State: ψ1, ψ2, u1z, u2z, R (9), p (3).
        let f = |y: &[f64; 16]| -> [f64; 16] {
            let mut d = [0.0; 16];
            let (p1, p2, u1, u2) = (y[0], y[1], y[2], y[3]);
            d[0] = u1;
            d[1] = u2;
            let c = ei * k * k / (2.0 * ei) * ei / gj;
            d[2] = c * (p1 - p2).sin();
            d[3] = c * (p2 - p1).sin();
            let ux = (ei * k + ei * k * (p2 - p1).cos()) / (2.0 * ei);
            let uy = ei * k * (p2 - p1).sin() / (2.0 * ei);
            let r = Matrix3::from_row_slice(&y[4..13]);
            let uhat = Matrix3::new(0.0, -u1, uy, u1, 0.0, -ux, -uy, ux, 0.0);
            let dr = r * uhat;
            for i in 0..3 {
                for j in 0..3 {
                    d[4 + 3 * i + j] = dr[(i, j)];
                }
                d[13 + i] = r[(i, 2)];
            }
            d
        };
        let mut y = [0.0; 16];
        y[0] = sol.psi(0, 0.0).unwrap();
        y[1] = sol.psi(1, 0.0).unwrap();
        y[2] = sol.twist(0, 0.0).unwrap();
        y[3] = sol.twist(1, 0.0).unwrap();
        let r0 = Rotation3::from_axis_angle(&Vector3::z_axis(), y[0]).into_inner();
        for i in 0..3 {
            for j in 0..3 {
                y[4 + 3 * i + j] = r0[(i, j)];
            }
        }
        let n = 4000;
        let h = 0.1 / n as f64;
        let add = |a: &[f64; 16], b: &[f64; 16], s: f64| -> [f64; 16] {
            let mut o = *a;
            for i in 0..16 {
                o[i] += s * b[i];
            }
            o
        };
        for _ in 0..n {
            let k1 = f(&y);
            let k2 = f(&add(&y, &k1, h / 2.0));
            let k3 = f(&add(&y, &k2, h / 2.0));
            let k4 = f(&add(&y, &k3, h));
            for i in 0..16 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        let tip = Vector3::new(y[13], y[14], y[15]);
        assert!(
            (tip - sol.tip_position()).norm() < 1e-10,
            "{angle}°: tip off by {:e}",
            (tip - sol.tip_position()).norm()
        );
        assert!(
            y[2].abs() < 1e-8 && y[3].abs() < 1e-8,
            "{angle}°: tip twist {} {}",
            y[2],
            y[3]
        );
    }
}

#[test]
fn newton_iteration_counts_do_not_regress() {
    let sol = solve(
        &paper_pair(),
        &Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]),
    );
    let st = sol.stats();
    assert_eq!(
        (st.iterations, st.integrations, st.steps),
        (5, 7, 5),
        "{st:?}"
    );
    assert!(st.residual < 1e-11);
    // A warm start from the solution itself converges at once.
    let mut solver = cannula::Solver::new(SolverOptions::default()).unwrap();
    let config = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let again = solver.solve_warm(&paper_pair(), &config, &sol).unwrap();
    assert!(again.stats().warm_started);
    assert!(again.stats().iterations <= 1, "{:?}", again.stats());
    assert!((again.tip_position() - sol.tip_position()).norm() < 1e-13);
}
