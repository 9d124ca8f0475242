//! The Jacobi test (docs/stability.md) against closed forms and an independent second
//! variation of the discretised energy.

use std::f64::consts::PI;

use cannula::mechanics::torsion::equilibrium_at_tip_angles;
use cannula::{Configuration, Robot, Solution, SolverOptions, Tube};
use nalgebra::DMatrix;

const GJ: f64 = 1.0 / 1.3;

/// Two equal tubes of length `len`, precurved at κ, with λ of eq. 13 over `ext` equal to
/// `lambda`.
fn pair_with_lambda(lambda: f64, len: f64, ext: f64) -> Robot {
    // λ = ext² κ² EI²·2GJ / (GJ²·2EI) = ext² κ² EI / GJ with EI = 1.
    let kappa = (lambda * GJ).sqrt() / ext;
    let t = Tube::new(len, kappa, 1.0, GJ);
    Robot::new(vec![t.clone(), t]).unwrap()
}

fn untwisted_opposed(robot: &Robot, ext: f64, actuator: bool) -> Solution {
    let e = vec![ext, ext];
    let r = vec![0.0, PI];
    let config = if actuator {
        Configuration::with_actuator_rotation(e, r)
    } else {
        Configuration::with_base_rotation(e, r)
    };
    let plain = SolverOptions {
        prefer_stable: false,
        ..SolverOptions::default()
    };
    cannula::solve(robot, &config, &plain).unwrap()
}

#[test]
fn opposed_equal_tubes_have_the_closed_form_conjugate_points() {
    let ext = 0.1;
    for (lambda, expected) in [
        (1.0, 0),
        (0.99 * PI * PI / 4.0, 0),
        (1.01 * PI * PI / 4.0, 1),
        (10.0, 1),
        (0.99 * 9.0 * PI * PI / 4.0, 1),
        (1.01 * 9.0 * PI * PI / 4.0, 2),
        (30.0, 2),
    ] {
        let robot = pair_with_lambda(lambda, 0.3, ext);
        let sol = untwisted_opposed(&robot, ext, false);
        let st = sol.stability();
        assert_eq!(st.count(), expected, "λ = {lambda}: {st:?}");
        assert_eq!(st.stable, expected == 0);
        // Relative mode η = cos(k(L − s)), k = √λ/L: zeros at L − s = (2m+1)π/(2k).
        let k = lambda.sqrt() / ext;
        for (m, &s) in st.conjugate_points.iter().rev().enumerate() {
            let exact = ext - (2 * m + 1) as f64 * PI / (2.0 * k);
            assert!((s - exact).abs() < 1e-6, "λ = {lambda}: {s} vs {exact}");
        }
        // The measure is the S-curve slope ∂Δφ/∂Δψ_tip = cos √λ.
        let slope = lambda.sqrt().cos();
        assert!(
            (st.measure.abs() - slope.abs()).abs() < 1e-8,
            "λ = {lambda}: {} vs {slope}",
            st.measure
        );
        assert_eq!(st.measure > 0.0, st.stable);
    }
}

/// The root of √λ·tan√λ = L/β below π²/4, by bisection.
fn transmission_critical_lambda(ratio: f64) -> f64 {
    let f = |l: f64| l.sqrt() * l.sqrt().tan() - ratio;
    let (mut a, mut b) = (1e-9, PI * PI / 4.0 - 1e-12);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn transmissions_lower_the_critical_lambda_to_the_closed_form() {
    let (ext, beta) = (0.1, 0.05);
    let exact = transmission_critical_lambda(ext / beta);
    assert!((exact - 1.1597).abs() < 1e-4, "{exact}");
    let stable_at = |lambda: f64| {
        let robot = pair_with_lambda(lambda, ext + beta, ext);
        untwisted_opposed(&robot, ext, true).stability().stable
    };
    let (mut a, mut b) = (0.5, 2.0);
    assert!(stable_at(a) && !stable_at(b));
    while b - a > 1e-8 {
        let m = 0.5 * (a + b);
        if stable_at(m) {
            a = m;
        } else {
            b = m;
        }
    }
    assert!((a - exact).abs() < 1e-6, "{a} vs {exact}");
    // Without the transmissions the same tubes are stable up to π²/4.
    let robot = pair_with_lambda(2.0, ext + beta, ext);
    assert!(untwisted_opposed(&robot, ext, false).stability().stable);
    // The conjugate point lies in the transmissions (s < 0).
    let robot = pair_with_lambda(1.5, ext + beta, ext);
    let st = untwisted_opposed(&robot, ext, true).stability().clone();
    assert_eq!(st.count(), 1, "{st:?}");
    assert!(st.conjugate_points[0] < 0.0 && st.conjugate_points[0] > -beta);
}

#[test]
fn the_issue_example_is_flagged_and_the_stable_equilibrium_found() {
    let t = Tube::new(0.3853, 12.0, 1.0, GJ);
    let robot = Robot::new(vec![t.clone(), t]).unwrap();
    let config = Configuration::with_base_rotation(vec![0.3853, 0.3853], vec![0.0, 3.0]);
    let plain = SolverOptions {
        prefer_stable: false,
        ..SolverOptions::default()
    };
    let unstable = cannula::solve(&robot, &config, &plain).unwrap();
    let st = unstable.stability();
    assert!(!st.stable);
    assert_eq!(st.count(), 2, "{st:?}");
    // Two conjugate points: the determinant is positive although the equilibrium is a saddle.
    assert!(unstable.stats().jacobian_determinant.unwrap() > 0.0);
    let stable = cannula::solve(&robot, &config, &SolverOptions::default()).unwrap();
    assert!(stable.stability().stable, "{:?}", stable.stability());
    let tw = stable.base_twist();
    let rel = tw[1].unwrap() - tw[0].unwrap();
    assert!((rel.abs() - 27.3).abs() < 0.3, "relative base twist {rel}");
    assert!(stable.elastic_energy() < unstable.elastic_energy());
}

/// Morse index of the discretised energy: the number of negative eigenvalues of its Hessian,
/// by central second differences, over ψ at `cells` cells per segment between the cuts.
/// Returns (index, smallest |eigenvalue| relative to the largest).
fn discrete_index(
    robot: &Robot,
    config: &Configuration,
    sol: &Solution,
    cells: usize,
) -> (usize, f64) {
    let tubes = robot.tubes();
    let ext = &config.extension;
    let actuator = matches!(config.rotation, cannula::Rotation::Actuator(_));
    let l = sol.length();
    let mut cuts = vec![0.0, l];
    for (i, t) in tubes.iter().enumerate() {
        if ext[i] > 0.0 {
            cuts.push(ext[i]);
            let c = ext[i] - t.precurvature.constant_form().unwrap().curved_length;
            if c > 0.0 {
                cuts.push(c);
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let mut nodes = Vec::new();
    for w in cuts.windows(2) {
        for k in 0..cells {
            nodes.push(w[0] + (w[1] - w[0]) * k as f64 / cells as f64);
        }
    }
    nodes.push(l);
    // Variables: ψ_i at every node where tube i is present, s = 0 excluded unless actuated.
    let mut var = Vec::new();
    for (i, _) in tubes.iter().enumerate() {
        for (k, &s) in nodes.iter().enumerate() {
            if s <= ext[i] + 1e-12 && (k > 0 || actuator) {
                var.push((i, k));
            }
        }
    }
    let index_of = |i: usize, k: usize| var.iter().position(|&v| v == (i, k));
    let psi0: Vec<Vec<f64>> = (0..tubes.len())
        .map(|i| {
            nodes
                .iter()
                .map(|&s| sol.psi(i, s.min(ext[i])).unwrap_or(0.0))
                .collect()
        })
        .collect();
    // Local energy of cell [k, k+1] (and the transmissions at k = 0).
    let cell_energy = |psi: &dyn Fn(usize, usize) -> f64, k: usize| -> f64 {
        let (s0, s1) = (nodes[k], nodes[k + 1]);
        let (h, mid) = (s1 - s0, 0.5 * (s0 + s1));
        let (mut e, mut sx, mut sy, mut ei) = (0.0, 0.0, 0.0, 0.0);
        for (i, t) in tubes.iter().enumerate() {
            if mid > ext[i] {
                continue;
            }
            let d = (psi(i, k + 1) - psi(i, k)) / h;
            e += 0.5 * t.torsional_stiffness * d * d * h;
            let curved = mid > ext[i] - t.precurvature.constant_form().unwrap().curved_length;
            let kk = if curved {
                t.bending_stiffness * t.precurvature.constant_form().unwrap().curvature
            } else {
                0.0
            };
            let a = 0.5 * (psi(i, k) + psi(i, k + 1));
            sx += kk * a.cos();
            sy += kk * a.sin();
            ei += t.bending_stiffness;
        }
        e -= h * (sx * sx + sy * sy) / (2.0 * ei);
        if k == 0 && actuator {
            for (i, t) in tubes.iter().enumerate() {
                let d = t.length - ext[i];
                e += 0.5 * t.torsional_stiffness * psi(i, 0).powi(2) / d;
            }
        }
        e
    };
    let nv = var.len();
    let mut hess = DMatrix::zeros(nv, nv);
    let eps = 1e-4;
    for (a, &(ia, ka)) in var.iter().enumerate() {
        for (b, &(ib, kb)) in var.iter().enumerate() {
            if b < a || ka.abs_diff(kb) > 1 {
                continue;
            }
            let mut total = 0.0;
            for (sa, sb, w) in [
                (1.0, 1.0, 1.0),
                (1.0, -1.0, -1.0),
                (-1.0, 1.0, -1.0),
                (-1.0, -1.0, 1.0),
            ] {
                let psi = |i: usize, k: usize| {
                    let mut v = psi0[i][k];
                    if (i, k) == (ia, ka) {
                        v += sa * eps;
                    }
                    if (i, k) == (ib, kb) {
                        v += sb * eps;
                    }
                    v
                };
                let lo = ka.min(kb).saturating_sub(1);
                let hi = (ka.max(kb) + 1).min(nodes.len() - 1);
                for k in lo..hi {
                    total += w * cell_energy(&psi, k);
                }
            }
            let v = total / (4.0 * eps * eps);
            hess[(a, b)] = v;
            hess[(b, a)] = v;
        }
    }
    let _ = index_of;
    let eig = hess.symmetric_eigenvalues();
    let big = eig.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let small = eig.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    (eig.iter().filter(|&&v| v < 0.0).count(), small / big)
}

/// A small deterministic generator (xorshift), so the random robots are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn random_robot(rng: &mut Rng, n: usize) -> (Robot, Configuration, Vec<f64>) {
    let mut tubes = Vec::new();
    let mut ext = Vec::new();
    for _ in 0..n {
        let len = rng.range(0.15, 0.3);
        let t = Tube::new(
            len,
            rng.range(5.0, 25.0),
            rng.range(0.3, 2.0),
            rng.range(0.3, 2.0),
        )
        .with_curved_length(len * rng.range(0.3, 1.0))
        .with_torsion(if rng.next() < 0.3 {
            rng.range(-8.0, 8.0)
        } else {
            0.0
        });
        ext.push(rng.range(0.05, 1.0) * len);
        tubes.push(t);
    }
    let robot = Robot::new(tubes).unwrap();
    let rot: Vec<f64> = (0..n).map(|_| rng.range(-PI, PI)).collect();
    let config = if rng.next() < 0.5 {
        Configuration::with_actuator_rotation(ext, rot)
    } else {
        Configuration::with_base_rotation(ext, rot)
    };
    let tips: Vec<f64> = (0..n).map(|_| rng.range(-PI, PI)).collect();
    (robot, config, tips)
}

#[test]
fn labels_agree_with_the_second_variation_of_the_discretised_energy() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let (mut checked, mut unstable) = (0, 0);
    for case in 0..40 {
        let n = 2 + case % 2;
        let (robot, config, tips) = random_robot(&mut rng, n);
        let sol =
            equilibrium_at_tip_angles(&robot, &config, &tips, &SolverOptions::default()).unwrap();
        let st = sol.stability().clone();
        let (index, gap) = discrete_index(&robot, &config, &sol, 60);
        let _ = gap;
        if st.measure.abs() < 0.05 {
            continue; // too close to a fold for a discretisation to tell
        }
        checked += 1;
        unstable += usize::from(!st.stable);
        assert_eq!(
            index,
            st.count(),
            "case {case}: {st:?}, discrete index {index}"
        );
    }
    eprintln!("{checked} checked, {unstable} unstable");
    assert!(
        checked >= 25 && unstable >= 5,
        "{checked} checked, {unstable} unstable"
    );
}

/// Tube 2 of the issue's pair (λ ≈ 27.8) turned through a full turn at fixed extensions.
fn turning_deployment(steps: usize) -> (Robot, cannula::Deployment) {
    let t = Tube::new(0.3853, 12.0, 1.0, GJ);
    let robot = Robot::new(vec![t.clone(), t]).unwrap();
    let e = vec![0.3853, 0.3853];
    let wp = |t: f64, r: f64| cannula::Waypoint {
        t,
        configuration: Configuration::with_base_rotation(e.clone(), vec![0.0, r]),
    };
    let d = cannula::Deployment {
        steps,
        samples: 11,
        waypoints: vec![wp(0.0, 0.0), wp(1.0, 2.0 * PI)],
    };
    (robot, d)
}

#[test]
fn a_turn_past_a_fold_snaps_at_every_step_count_where_the_branches_fold() {
    use cannula::analysis::stability::branches;
    let (robot, d) = turning_deployment(50);
    let curve = branches(
        &robot,
        &d.configuration_at(0.0),
        1,
        360,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(!curve.folds.is_empty());
    // The folds' inputs, mod 2π, in [0, 2π).
    let folds: Vec<f64> = curve
        .folds
        .iter()
        .map(|f| f.rotation.rem_euclid(2.0 * PI))
        .collect();
    let mut located = Vec::new();
    for steps in [5, 50] {
        let (robot, d) = turning_deployment(steps);
        let run = cannula::ftl::run_deployment(
            &robot,
            &d,
            &cannula::Model::Torsion,
            &SolverOptions::default(),
        )
        .unwrap();
        assert!(!run.snaps.is_empty(), "{steps} steps: no snap");
        for s in &run.snaps {
            assert!(s.resolved, "{steps} steps: {s:?}");
            // Input (tube 2's rotation) at the located interval: 2π t.
            let (a, b) = (2.0 * PI * s.between[0], 2.0 * PI * s.between[1]);
            assert!(b - a < 2.0 * PI / steps as f64 / 1000.0, "{s:?}");
            assert!(
                folds
                    .iter()
                    .any(|&f| (f - a).abs() < 1e-3 || (f - b).abs() < 1e-3),
                "{steps} steps: snap at input {a}..{b}, folds at {folds:?}"
            );
        }
        located.push(2.0 * PI * run.snaps[0].between[0]);
        // Every step after a resolved snap is stable again.
        let st = run.stability.as_ref().unwrap();
        assert!(st.unstable_steps.is_empty(), "{st:?}");
    }
    // The first snap is at the same input whatever the step count.
    assert!((located[0] - located[1]).abs() < 1e-3, "{located:?}");
}

#[test]
fn a_continuous_deployment_with_coarse_steps_has_no_snap() {
    // The paper pair at λ = 1.872 (below π²/4): monotone, so a turn never snaps, however
    // coarse the steps; the large changes of twist are bisected and found continuous.
    let t = Tube::new(0.3, 12.0, 1.0, GJ);
    let robot = Robot::new(vec![t.clone(), t]).unwrap();
    let e = vec![0.1, 0.1];
    let wp = |t: f64, r: f64| cannula::Waypoint {
        t,
        configuration: Configuration::with_base_rotation(e.clone(), vec![0.0, r]),
    };
    let d = cannula::Deployment {
        steps: 4,
        samples: 11,
        waypoints: vec![wp(0.0, 0.0), wp(1.0, 2.0 * PI)],
    };
    let run = cannula::ftl::run_deployment(
        &robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    assert!(run.snaps.is_empty(), "{:?}", run.snaps);
    assert!(!run.refined_steps.is_empty());
    let st = run.stability.unwrap();
    assert!(
        st.unstable_steps.is_empty() && st.least_measure > 0.0,
        "{st:?}"
    );
}

/// Wraps an angle into (−π, π].
fn wrap(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

#[test]
fn the_solver_returns_a_stable_equilibrium_whenever_a_scan_finds_one() {
    // Two-tube robots far past the bifurcation, cross-checked by scanning the relative tip
    // angle: every equilibrium with the file's inputs is a zero of the input difference.
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let options = SolverOptions::default();
    let mut with_stable = 0;
    for case in 0..12 {
        let (robot, config, _) = random_robot(&mut rng, 2);
        let mut config = config;
        // Push λ up: both tubes fully overlapped over a long stretch.
        let e = robot.tubes()[0].length.min(robot.tubes()[1].length);
        config.extension = vec![e, e];
        let inputs = config.rotation.values().to_vec();
        let target = inputs[1] - inputs[0];
        let gap = |theta: f64| {
            let sol = equilibrium_at_tip_angles(&robot, &config, &[0.0, theta], &options).unwrap();
            let r = sol.input_rotations();
            (
                wrap(r[1].unwrap() - r[0].unwrap() - target),
                sol.stability().stable,
            )
        };
        let m = 720;
        let thetas: Vec<f64> = (0..=m).map(|i| 2.0 * PI * i as f64 / m as f64).collect();
        let vals: Vec<(f64, bool)> = thetas.iter().map(|&t| gap(t)).collect();
        let mut stable_exists = false;
        for i in 0..m {
            let (a, b) = (vals[i].0, vals[i + 1].0);
            if a.signum() != b.signum() && (a - b).abs() < PI {
                let (mut lo, mut hi) = (thetas[i], thetas[i + 1]);
                for _ in 0..50 {
                    let mid = 0.5 * (lo + hi);
                    if gap(mid).0.signum() == a.signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let (_, stable) = gap(0.5 * (lo + hi));
                stable_exists |= stable;
            }
        }
        let sol = cannula::solve(&robot, &config, &options).unwrap();
        if stable_exists {
            with_stable += 1;
            assert!(sol.stability().stable, "case {case}: {:?}", sol.stability());
        }
    }
    assert!(with_stable >= 10, "{with_stable}");
}
