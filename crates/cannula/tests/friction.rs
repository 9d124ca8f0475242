//! The frictional model (docs/friction.md) against closed forms that do not use it, and against
//! the frictionless torsion model.

use cannula::mechanics::friction::{
    hysteresis, relative_tip_angle, rotation_inputs, run_rotation, FrictionOptions,
    FrictionSolution, FrictionSolver, HysteresisError, HysteresisSpec, Slip,
};
use cannula::model::{Friction, FrictionInitial, ModelError};
use cannula::test_problems::{five_tubes, nitinol_three, paper_configuration, paper_pair};
use cannula::{Configuration, Robot, SolveError, Solver, SolverOptions, Tube};

const L: f64 = 0.1;

/// A co-terminating pair with one straight tube (λ = 0): tube 1 precurved (κ = 10 1/m,
/// EI = 1, GJ = 0.5), tube 2 straight (EI = 2, GJ = 0.8). Returns the robot and
/// g = G₁J₁G₂J₂/(G₁J₁ + G₂J₂).
fn straight_pair() -> (Robot, f64) {
    let (k1, k2) = (0.5, 0.8);
    let robot = Robot::new(vec![
        Tube::new(0.3, 10.0, 1.0, k1),
        Tube::new(0.3, 0.0, 2.0, k2),
    ])
    .unwrap();
    (robot, k1 * k2 / (k1 + k2))
}

fn pair_config(r1: f64, r2: f64) -> Configuration {
    Configuration::with_base_rotation(vec![L, L], vec![r1, r2])
}

fn solver(friction: Friction) -> FrictionSolver {
    FrictionSolver::new(friction, FrictionOptions::default()).unwrap()
}

fn rel(sol: &FrictionSolution) -> f64 {
    relative_tip_angle(&sol.tip_angles())
}

fn bits(sol: &FrictionSolution) -> Vec<u64> {
    let mut v: Vec<f64> = sol.tip_position().iter().copied().collect();
    v.extend(sol.tip_rotation().iter());
    v.extend(sol.tip_angles().iter().flatten());
    for p in sol.sample(57).position {
        v.extend(p.iter());
    }
    v.push(sol.position(0.37 * sol.length())[0]);
    v.into_iter().map(f64::to_bits).collect()
}

fn torsion_bits(sol: &cannula::Solution) -> Vec<u64> {
    bits(&FrictionSolution::Frictionless(sol.clone()))
}

/// τ = 0 and μ_c = 0: solve, a step and the band are the torsion model's, bit for bit.
#[test]
fn frictionless_is_the_torsion_model_bit_for_bit() {
    let cases = [
        (
            paper_pair(12.0),
            paper_configuration(0.1, 160f64.to_radians()),
        ),
        nitinol_three(),
        five_tubes(),
    ];
    for (robot, config) in &cases {
        let mut torsion = Solver::new(SolverOptions::default()).unwrap();
        let mut fs = solver(Friction::default());
        let t = torsion.solve(robot, config).unwrap();
        let f = fs.solve(robot, config).unwrap();
        assert_eq!(torsion_bits(&t), bits(&f));
        assert!(f.frictionless().is_some());
        assert_eq!(f.dissipation(), 0.0);
        let mut next = config.clone();
        match &mut next.rotation {
            cannula::Rotation::Base(v) | cannula::Rotation::Actuator(v) => v[0] += 0.1,
        }
        let t2 = torsion.solve_warm(robot, &next, &t).unwrap();
        let f2 = fs.solve_step(robot, &next, &f, config).unwrap();
        assert_eq!(torsion_bits(&t2), bits(&f2));
        let band = fs.band(robot, config).unwrap();
        assert_eq!(bits(&band.low), torsion_bits(&t));
        assert_eq!(bits(&band.high), torsion_bits(&t));
    }
}

/// Without friction the grid converges to the torsion model at second order (linear elements):
/// tip position and relative tip angle against the torsion solution (accurate to ~1e-12), on
/// the paper's pair and on the three-tube robot (actuator input, precurvature steps, tube ends).
#[test]
fn grid_converges_to_the_frictionless_model_at_second_order() {
    let cases = [
        (
            paper_pair(12.0),
            paper_configuration(0.1, 160f64.to_radians()),
        ),
        nitinol_three(),
    ];
    for (robot, config) in &cases {
        let t = Solver::new(SolverOptions::default())
            .unwrap()
            .solve(robot, config)
            .unwrap();
        let mut errors = Vec::new();
        for h in [0.002, 0.001, 0.0005] {
            let o = FrictionOptions {
                grid_without_friction: true,
                max_element_length: h,
                ..Default::default()
            };
            let f = FrictionSolver::new(Friction::default(), o)
                .unwrap()
                .solve(robot, config)
                .unwrap();
            let ep = (f.tip_position() - t.tip_position()).norm();
            let ea =
                (relative_tip_angle(&f.tip_angles()) - relative_tip_angle(&t.tip_angles())).abs();
            errors.push((ep, ea));
        }
        for w in errors.windows(2) {
            let (op, oa) = ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2());
            assert!((1.8..2.3).contains(&op), "position order {op}: {errors:?}");
            // The nodal angles of linear elements can be far more accurate than their order
            // (the pair's relative tip angle is within 1e-13); the order is read above rounding.
            assert!(
                w[1].1 < 1e-12 || (1.8..2.3).contains(&oa),
                "angle order {oa}: {errors:?}"
            );
        }
        // At the default grid (0.5 mm elements) the tip is within a few micrometres.
        assert!(errors[2].0 < 5e-6, "{errors:?}");
    }
}

/// One straight tube (λ = 0): the relative tip angle θ(L) follows a play operator of half-width
/// α_f = τL²/(2g) of the relative base angle θ(0); after a reversal it waits 2α_f; a cycle of
/// amplitude A ≥ α_f dissipates 4τL(A − 2α_f/3).
#[test]
fn straight_pair_is_a_play_operator() {
    let (robot, g) = straight_pair();
    let tau = 10.0;
    let alpha = tau * L * L / (2.0 * g);
    let (a, step) = (0.4, 0.01);
    let mut fs = solver(Friction::new(tau));
    let spec = HysteresisSpec {
        tube: 1,
        amplitude: a,
        cycles: 1,
        step,
    };
    let lp = hysteresis(&mut fs, &robot, &pair_config(0.0, 0.0), &spec).unwrap();
    let (_, ends) = rotation_inputs(0.0, &spec);
    let mut saturated = 0;
    for (k, p) in lp.points.iter().enumerate().skip(1) {
        let y = relative_tip_angle(&p.tip_angles);
        // Input travel since the last reversal (or since the start on the first leg).
        let (from, sign) = if k <= ends[0] {
            (0.0, 1.0)
        } else if k <= ends[1] {
            (a, -1.0)
        } else {
            (-a, 1.0)
        };
        let travel = (p.rotation - from).abs();
        let wait = if k <= ends[0] { alpha } else { 2.0 * alpha };
        if travel > wait + step {
            assert!(
                (p.rotation - y - sign * alpha).abs() < 1e-12,
                "point {k}: r {} y {y}",
                p.rotation
            );
            saturated += 1;
        }
        assert!(p.dissipation >= 0.0);
    }
    assert!(saturated > 60, "{saturated}");
    assert!(
        (lp.width - 2.0 * alpha).abs() < 1e-12,
        "width {} vs {}",
        lp.width,
        2.0 * alpha
    );
    assert!(
        (lp.dead_band - 2.0 * alpha).abs() <= step,
        "dead band {} vs {}",
        lp.dead_band,
        2.0 * alpha
    );
    let energy = 4.0 * tau * L * (a - 2.0 * alpha / 3.0);
    let e = (lp.dissipated_energy - energy).abs() / energy;
    assert!(
        e < 1e-5,
        "dissipation {} vs {energy}: {e:e}",
        lp.dissipated_energy
    );
}

/// Point friction at the tip only (τ = 0, μ_c > 0, the straight pair: the bending moments jump
/// only at s = 0, where both angles are held, and at the tip): a play operator of half-width
/// T·L/g, T = μ_c × the inner tube's bending moment there, E₁I₁κ₁·E₂I₂/(E₁I₁ + E₂I₂).
#[test]
fn tip_point_friction_is_a_play_operator() {
    let (robot, g) = straight_pair();
    let mu = 0.05;
    let torque = mu * 1.0 * 10.0 * 2.0 / 3.0;
    let half = torque * L / g;
    let (a, step) = (0.3, 0.01);
    let mut fs = solver(Friction::new(0.0).with_moment_jump_coefficient(mu));
    let spec = HysteresisSpec {
        tube: 1,
        amplitude: a,
        cycles: 1,
        step,
    };
    let lp = hysteresis(&mut fs, &robot, &pair_config(0.0, 0.0), &spec).unwrap();
    let (_, ends) = rotation_inputs(0.0, &spec);
    let mut saturated = 0;
    for (k, p) in lp.points.iter().enumerate().skip(ends[0] + 1) {
        let y = relative_tip_angle(&p.tip_angles);
        let (from, sign) = if k <= ends[1] { (a, -1.0) } else { (-a, 1.0) };
        if (p.rotation - from).abs() > 2.0 * half + step {
            assert!(
                (p.rotation - y - sign * half).abs() < 1e-12,
                "point {k}: r {} y {y}",
                p.rotation
            );
            saturated += 1;
        } else if (p.rotation - from).abs() < 2.0 * half - step {
            // Waiting: the tip has not moved since the reversal.
            let y0 = relative_tip_angle(
                &lp.points[if k <= ends[1] { ends[0] } else { ends[1] }].tip_angles,
            );
            assert!((y - y0).abs() < 1e-12, "point {k}: {y} vs {y0}");
        }
    }
    assert!(saturated > 40, "{saturated}");
    assert!(
        (lp.width - 2.0 * half).abs() < 1e-12,
        "width {} vs {}",
        lp.width,
        2.0 * half
    );
}

/// A uniform relative twist θ_c of the paper's pair, assembled, stays put exactly when
/// τ ≥ β|sin θ_c|, β = E₁I₁E₂I₂κ₁κ₂/(E₁I₁ + E₂I₂), held by f = −β sin θ_c; below, it slips.
#[test]
fn assembled_uniform_twist_stays_iff_friction_holds_it() {
    let robot = paper_pair(12.0);
    let beta = 12.0 * 12.0 / 2.0;
    for theta in [1.0f64, 2.5, -0.7] {
        let need = beta * theta.sin().abs();
        let config = paper_configuration(L, theta);
        for (factor, stays) in [(1.0 + 1e-6, true), (0.999, false)] {
            let f = Friction::new(need * factor).with_initial(FrictionInitial::Assembled);
            let sol = solver(f).solve(&robot, &config).unwrap();
            let moved = (rel(&sol) - theta).abs();
            if stays {
                assert!(moved < 1e-12, "θ_c {theta}: moved {moved}");
                assert_eq!(sol.dissipation(), 0.0);
                let st = sol.friction_state().unwrap();
                for c in st.contacts.iter().filter(|c| c.s > 0.0 && c.s < L) {
                    let want = -beta * theta.sin();
                    assert!(
                        (c.torque_per_length - want).abs() < 1e-9 * need,
                        "{} vs {want}",
                        c.torque_per_length
                    );
                    assert_eq!(c.slip, Slip::Stick);
                }
            } else {
                assert!(moved > 1e-6, "θ_c {theta}: moved only {moved}");
                assert!(sol.dissipation() > 0.0);
            }
        }
    }
}

/// The band of the straight pair (λ = 0) is θ(0) ∓ τL²/(2g): exactly τL²/g wide.
#[test]
fn band_of_a_straight_pair_is_tau_l2_over_g_wide() {
    let (robot, g) = straight_pair();
    for (tau, theta) in [(3.0, 0.4), (10.0, -1.0), (0.5, 2.0)] {
        let band = solver(Friction::new(tau))
            .band(&robot, &pair_config(0.0, theta))
            .unwrap();
        let alpha = tau * L * L / (2.0 * g);
        assert!(
            (rel(&band.low) - (theta - alpha)).abs() < 1e-12,
            "{} vs {}",
            rel(&band.low),
            theta - alpha
        );
        assert!((rel(&band.high) - (theta + alpha)).abs() < 1e-12);
        assert!(((rel(&band.high) - rel(&band.low)) - tau * L * L / g).abs() < 1e-12);
    }
}

/// w(0) of w″ = (λ/L²) cos θ₀ w + 1, w(L) = w′(L) = 0.
fn w0(lambda: f64, about_pi: bool) -> f64 {
    let r = lambda.sqrt();
    if about_pi {
        L * L * (1.0 - r.cos()) / lambda
    } else {
        L * L * (r.cosh() - 1.0) / lambda
    }
}

/// Small τ, λ > 0: the loop of the paper's pair about θ = 0 and about θ = π is 2(τ/g)·w(0)
/// wide, w(0) = L²(cosh√λ − 1)/λ about 0 and L²(1 − cos√λ)/λ about π (the linearised problem).
/// About 0 the loop is within 1e-4 (measured 5e-6, the grid's error); about π, closer to the
/// bifurcation, the linearisation's error shows, and it falls about fourfold when A and τ halve.
#[test]
fn small_friction_loop_width_is_the_linearised_one() {
    let robot = paper_pair(12.0);
    let g = 0.5 / 1.3;
    let lambda = robot.bifurcation_parameter(L).unwrap();
    for about_pi in [false, true] {
        let theta0 = if about_pi { std::f64::consts::PI } else { 0.0 };
        let mut errors = Vec::new();
        for (tau, a) in [(0.4, 0.08), (0.2, 0.04)] {
            let mut fs = solver(Friction::new(tau));
            let spec = HysteresisSpec {
                tube: 1,
                amplitude: a,
                cycles: 1,
                step: a / 40.0,
            };
            let lp = hysteresis(&mut fs, &robot, &paper_configuration(L, theta0), &spec).unwrap();
            let want = 2.0 * tau / g * w0(lambda, about_pi);
            errors.push((lp.width - want).abs() / want);
            // The tip waits after the reversal for about the width (the linear problem's
            // saturated branches are parallel), to within a step.
            assert!(
                (lp.dead_band - want).abs() <= spec.step,
                "{} vs {want}",
                lp.dead_band
            );
        }
        if about_pi {
            assert!(
                errors[1] < 2e-3 && errors[0] / errors[1] > 3.0,
                "{errors:?}"
            );
        } else {
            assert!(errors.iter().all(|&e| e < 1e-4), "{errors:?}");
        }
    }
}

/// Over a closed cycle the input work equals the dissipation (the elastic energy returns), to
/// the time-stepping error of the trapezoidal input work; every step's dissipation is
/// non-negative. After a reversal the input torque has a square-root singularity (the slip
/// front leaves the base as √travel), so the gap falls as S^1.5: by 2^1.5 ≈ 2.83 when the step
/// halves.
#[test]
fn closed_cycle_input_work_equals_dissipation() {
    let robot = paper_pair(12.0);
    let mut gaps = Vec::new();
    for step in [0.02, 0.01, 0.005] {
        let mut fs = solver(Friction::new(5.0));
        let spec = HysteresisSpec {
            tube: 1,
            amplitude: 0.3,
            cycles: 1,
            step,
        };
        let config = paper_configuration(L, 1.0);
        let lp = hysteresis(&mut fs, &robot, &config, &spec).unwrap();
        let (inputs, ends) = rotation_inputs(1.0, &spec);
        let sols = run_rotation(&mut fs, &robot, &config, 1, &inputs).unwrap();
        assert!(lp.points.iter().all(|p| p.dissipation >= 0.0));
        let de = sols.last().unwrap().elastic_energy() - sols[ends[0]].elastic_energy();
        let d = lp.dissipated_energy;
        assert!(de.abs() < 1e-9 * d, "energy not back: {de}");
        gaps.push((lp.input_work.unwrap() - d - de).abs() / d);
    }
    for w in gaps.windows(2) {
        let ratio = w[0] / w[1];
        assert!((2.5..3.2).contains(&ratio), "{gaps:?}");
    }
    assert!(gaps[2] < 2e-3, "{gaps:?}");
}

/// Reversing the input mirrors the loop: ψ → −ψ for every tube (base angles and the path
/// negated), so tip angles change sign, the tip is mirrored in x, dissipation is the same.
#[test]
fn reversed_input_mirrors_the_loop() {
    let robot = paper_pair(12.0);
    let spec = HysteresisSpec {
        tube: 1,
        amplitude: 0.3,
        cycles: 1,
        step: 0.02,
    };
    let config = Configuration::with_base_rotation(vec![L, L], vec![0.2, 1.3]);
    let mirror = Configuration::with_base_rotation(vec![L, L], vec![-0.2, -1.3]);
    let (inputs, _) = rotation_inputs(1.3, &spec);
    let reversed: Vec<f64> = inputs.iter().map(|r| -r).collect();
    let a = run_rotation(&mut solver(Friction::new(5.0)), &robot, &config, 1, &inputs).unwrap();
    let b = run_rotation(
        &mut solver(Friction::new(5.0)),
        &robot,
        &mirror,
        1,
        &reversed,
    )
    .unwrap();
    for (x, y) in a.iter().zip(&b) {
        for (p, q) in x.tip_angles().iter().zip(y.tip_angles()) {
            assert!((p.unwrap() + q.unwrap()).abs() < 1e-12);
        }
        let (p, q) = (x.tip_position(), y.tip_position());
        assert!(
            (p.x + q.x).abs() < 1e-13 && (p.y - q.y).abs() < 1e-13 && (p.z - q.z).abs() < 1e-13
        );
        assert!((x.dissipation() - y.dissipation()).abs() <= 1e-12 * x.dissipation().max(1e-300));
    }
}

/// With friction, the grid error of a partly stuck state (a reversal on the paper's pair) falls
/// at about second order under refinement: the relative tip angle and the tip position against a
/// four-times-finer grid.
#[test]
fn frictional_grid_error_falls_at_second_order() {
    let robot = paper_pair(12.0);
    let config = paper_configuration(L, 2.0);
    let inputs: Vec<f64> = (1..=10)
        .map(|k| 2.0 + 0.02 * k as f64)
        .chain((1..=5).map(|k| 2.2 - 0.02 * k as f64))
        .collect();
    let run = |h: f64| {
        let o = FrictionOptions {
            max_element_length: h,
            ..Default::default()
        };
        let mut fs = FrictionSolver::new(Friction::new(5.0), o).unwrap();
        let sols = run_rotation(&mut fs, &robot, &config, 1, &inputs).unwrap();
        let last = sols.last().unwrap();
        let st = last.friction_state().unwrap();
        assert!(
            st.contacts.iter().any(|c| c.slip == Slip::Stick)
                && st.contacts.iter().any(|c| c.slip != Slip::Stick)
        );
        (rel(last), last.tip_position())
    };
    let reference = run(0.0000625);
    let errors: Vec<(f64, f64)> = [0.001, 0.0005, 0.00025]
        .iter()
        .map(|&h| {
            let (y, p) = run(h);
            ((y - reference.0).abs(), (p - reference.1).norm())
        })
        .collect();
    for w in errors.windows(2) {
        let (oa, op) = ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2());
        assert!(oa > 1.5 && op > 1.5, "orders {oa}, {op}: {errors:?}");
    }
}

/// When both tubes are inserted together (no relative insertion) and the tip region sticks, the
/// tip's material point keeps its relative angle: the history is carried in material
/// coordinates. The straight pair, saturated by a rotation of A: θ(L) = A − τL²/(2g); after
/// inserting both by Δe, θ at the new tip is still that — exactly when the new nodes are the
/// old ones moved by Δe (0.5 mm elements, Δe a multiple of them), and to the history's
/// interpolation error h²θ″/8 = h²τ/(8g) otherwise (a region at its friction bound slips under
/// any extra load, here that of the interpolation).
#[test]
fn history_follows_the_material_points() {
    let (robot, g) = straight_pair();
    let (tau, a, h) = (10.0, 0.4, 0.0005);
    let options = FrictionOptions {
        max_element_length: h,
        ..Default::default()
    };
    let mut fs = FrictionSolver::new(Friction::new(tau), options).unwrap();
    let inputs: Vec<f64> = (1..=40).map(|k| a * k as f64 / 40.0).collect();
    let sols = run_rotation(&mut fs, &robot, &pair_config(0.0, 0.0), 1, &inputs).unwrap();
    let saturated = sols.last().unwrap();
    let tip = a - tau * L * L / (2.0 * g);
    assert!((rel(saturated) - tip).abs() < 1e-12);
    let before = pair_config(0.0, a);
    for (de, within) in [
        (0.0005, 1e-12),
        (0.002, 1e-12),
        (0.0003, h * h * tau / (8.0 * g)),
    ] {
        let after = Configuration::with_base_rotation(vec![L + de, L + de], vec![0.0, a]);
        let moved = fs.solve_step(&robot, &after, saturated, &before).unwrap();
        assert!(
            (rel(&moved) - tip).abs() <= within,
            "Δe {de}: {} vs {tip}",
            rel(&moved)
        );
        // The base held θ(0) = A against the material that came out: it slipped there.
        assert!(moved.dissipation() > 0.0);
    }
}

/// Relative insertion shares the bound: one step that turns the outer of two straight tubes by
/// Δ while inserting it by Δz (ζ = Δz/r, r = 1 mm) gives g θ″ = τθ/√(θ² + ζ²) on the overlap,
/// θ(0) = Δ, θ′(e₂) = 0, solved here independently by shooting.
#[test]
fn relative_insertion_shares_the_bound() {
    let (k1, k2) = (0.5, 0.8);
    let g = k1 * k2 / (k1 + k2);
    let robot = Robot::new(vec![
        Tube::new(0.3, 0.0, 1.0, k1),
        Tube::new(0.3, 0.0, 2.0, k2),
    ])
    .unwrap();
    let (tau, delta, dz) = (2.0, 0.2, 0.0005);
    let zeta = dz / 1e-3;
    let before = Configuration::with_base_rotation(vec![0.12, 0.1], vec![0.0, 0.0]);
    let after = Configuration::with_base_rotation(vec![0.12, 0.1 + dz], vec![0.0, delta]);
    let mut fs = solver(Friction::new(tau));
    let start = fs.solve(&robot, &before).unwrap();
    let sol = fs.solve_step(&robot, &after, &start, &before).unwrap();
    let e2 = 0.1 + dz;
    let theta_tip = sol.psi(1, e2).unwrap() - sol.psi(0, e2).unwrap();
    // Shooting on θ′(0) for θ′(e₂) = 0 (bisection; RK4 with 20000 steps).
    let shoot = |slope: f64| {
        let f = |t: f64, dt: f64| (dt, tau * t / (g * t.hypot(zeta)));
        let (mut t, mut dt) = (delta, slope);
        let h = e2 / 20000.0;
        for _ in 0..20000 {
            let (a1, b1) = f(t, dt);
            let (a2, b2) = f(t + 0.5 * h * a1, dt + 0.5 * h * b1);
            let (a3, b3) = f(t + 0.5 * h * a2, dt + 0.5 * h * b2);
            let (a4, b4) = f(t + h * a3, dt + h * b3);
            t += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            dt += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        (t, dt)
    };
    let (mut lo, mut hi) = (-100.0, 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shoot(mid).1 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let want = shoot(0.5 * (lo + hi)).0;
    assert!((theta_tip - want).abs() < 1e-6, "{theta_tip} vs {want}");
    // Without the insertion the same turn would hold the tip more weakly: friction τ everywhere.
    assert!(sol.dissipation() > 0.0);
}

/// Every state a history reaches lies within the band (λ = 0 and the paper's pair): within the
/// band on the grid its steps are solved on, to the solver's tolerance, and within the band
/// (solved by shooting, the grid's limit) to the grid's error, measured as the distance of
/// the two bands' sides.
#[test]
fn histories_stay_within_the_band() {
    let (straight, _) = straight_pair();
    for robot in [straight, paper_pair(12.0)] {
        let mut fs = solver(Friction::new(3.0));
        let mut config = pair_config(0.0, 1.0);
        let mut sol = fs.solve(&robot, &config).unwrap();
        let mut seed = 11u64;
        for _ in 0..25 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let next = pair_config(0.3 * (u - 0.5), 1.0 + 0.8 * (u - 0.3));
            sol = fs.solve_step(&robot, &next, &sol, &config).unwrap();
            config = next;
            let grid = fs.band_on_grid(&robot, &config).unwrap();
            let y = rel(&sol);
            assert!(
                rel(&grid.low) - 1e-12 <= y && y <= rel(&grid.high) + 1e-12,
                "{} ≤ {y} ≤ {}",
                rel(&grid.low),
                rel(&grid.high)
            );
            let band = fs.band(&robot, &config).unwrap();
            let (low, high) = (rel(&band.low), rel(&band.high));
            let error = (low - rel(&grid.low))
                .abs()
                .max((high - rel(&grid.high)).abs());
            assert!(
                error < 1e-4 * (high - low),
                "grid error {error} in a band {}",
                high - low
            );
            assert!(low - error - 1e-12 <= y && y <= high + error + 1e-12);
        }
    }
}

/// Bad input: negative or non-finite τ or μ_c, bad options, and a loop on a tube that does not
/// exist, or with a non-positive amplitude, step or cycle count, each named.
#[test]
fn bad_input_is_refused_with_the_key() {
    for (f, key) in [
        (Friction::new(-1.0), "friction.torque_per_length"),
        (Friction::new(f64::NAN), "friction.torque_per_length"),
        (
            Friction::new(1.0).with_moment_jump_coefficient(-0.1),
            "friction.moment_jump_coefficient",
        ),
        (
            Friction::new(1.0).with_moment_jump_coefficient(f64::INFINITY),
            "friction.moment_jump_coefficient",
        ),
    ] {
        let e = FrictionSolver::new(f, FrictionOptions::default()).unwrap_err();
        assert!(
            matches!(e, SolveError::Model(ModelError::Friction { .. })),
            "{e:?}"
        );
        assert!(e.to_string().starts_with(key), "{e}");
    }
    let bad = FrictionOptions {
        degree: 0,
        ..Default::default()
    };
    assert!(matches!(
        FrictionSolver::new(Friction::new(1.0), bad),
        Err(SolveError::Options {
            option: "degree",
            ..
        })
    ));
    let (robot, _) = straight_pair();
    let config = pair_config(0.0, 0.0);
    let mut fs = solver(Friction::new(1.0));
    let ok = HysteresisSpec::new(1, 0.1);
    for (spec, key) in [
        (HysteresisSpec { tube: 2, ..ok }, "tube"),
        (
            HysteresisSpec {
                amplitude: 0.0,
                ..ok
            },
            "amplitude",
        ),
        (
            HysteresisSpec {
                amplitude: -0.1,
                ..ok
            },
            "amplitude",
        ),
        (
            HysteresisSpec {
                amplitude: f64::NAN,
                ..ok
            },
            "amplitude",
        ),
        (HysteresisSpec { step: 0.0, ..ok }, "step"),
        (HysteresisSpec { step: -1.0, ..ok }, "step"),
        (HysteresisSpec { cycles: 0, ..ok }, "cycles"),
    ] {
        match hysteresis(&mut fs, &robot, &config, &spec) {
            Err(HysteresisError::Input { key: k, problem }) => {
                assert_eq!(k, key, "{problem}");
            }
            other => panic!("{spec:?}: {other:?}"),
        }
    }
    let retracted = Configuration::with_base_rotation(vec![L, 0.0], vec![0.0, 0.0]);
    assert!(matches!(
        hysteresis(&mut fs, &robot, &retracted, &ok),
        Err(HysteresisError::Input { key: "tube", .. })
    ));
}

/// The three-tube robot (actuator input: transmissions, precurvature steps, staggered ends)
/// with distributed and point friction: a rotation cycle of the middle tube converges at every
/// step, and every contact obeys Coulomb's law in its step: |f| ≤ b, a stuck pair has not
/// slipped, a slipping one carries its bound against its slip; dissipation is never negative.
#[test]
fn three_tubes_obey_coulombs_law() {
    let (robot, config) = nitinol_three();
    let friction = Friction::new(2e-3).with_moment_jump_coefficient(0.05);
    let mut fs = solver(friction);
    let spec = HysteresisSpec {
        tube: 1,
        amplitude: 0.6,
        cycles: 1,
        step: 0.05,
    };
    let r0 = config.rotation.values()[1];
    let (inputs, _) = rotation_inputs(r0, &spec);
    let sols = run_rotation(&mut fs, &robot, &config, 1, &inputs).unwrap();
    let (mut stuck, mut slipping, mut points) = (0, 0, 0);
    for sol in &sols[1..] {
        assert!(sol.dissipation() >= 0.0);
        for c in sol.friction_state().unwrap().contacts {
            assert!(c.torque.abs() <= c.bound * (1.0 + 1e-9) + 1e-300, "{c:?}");
            match c.slip {
                Slip::Stick => {
                    stuck += 1;
                    assert!(c.relative_slip.abs() < 1e-12, "{c:?}");
                }
                s => {
                    slipping += 1;
                    assert!(
                        (c.torque - s.sign() * c.bound).abs() <= 1e-12 * c.bound,
                        "{c:?}"
                    );
                    // (A slip of zero, to rounding, is both: stuck at the bound.)
                    assert!(c.relative_slip * s.sign() >= -1e-14, "{c:?}");
                }
            }
            if c.point_torque != 0.0 {
                points += 1;
            }
        }
    }
    assert!(
        stuck > 0 && slipping > 0 && points > 0,
        "{stuck} {slipping} {points}"
    );
}

/// The step right after a reversal (the paper's pair at 160°, τ = 2 N·m/m, turned by 0.2 rad
/// in steps of 0.01 and back by one): a slip front leaves the base. The step obeys Coulomb's
/// law at every contact, slips backward from the base up to one front and sticks beyond it,
/// and the active-set method finds that front in a few iterations (the bounded release of runs;
/// 16 active-set iterations and an interior-point estimate before).
#[test]
fn step_after_a_reversal_finds_its_front() {
    let angle = 160f64.to_radians();
    let robot = paper_pair(12.0);
    let config = |r: f64| {
        let mut c = paper_configuration(L, angle);
        if let cannula::Rotation::Base(v) = &mut c.rotation {
            v[1] = r;
        }
        c
    };
    let mut fs = solver(Friction::new(2.0));
    let mut c = config(angle);
    let mut s = fs.solve(&robot, &c).unwrap();
    for k in 1..=20 {
        let next = config(angle + 0.01 * k as f64);
        s = fs.solve_step(&robot, &next, &s, &c).unwrap();
        c = next;
    }
    let back = fs
        .solve_step(&robot, &config(angle + 0.19), &s, &c)
        .unwrap();
    let contacts = back.friction_state().unwrap().contacts;
    let slips: Vec<Slip> = contacts.iter().skip(1).map(|c| c.slip).collect();
    let front = slips.iter().take_while(|&&x| x == Slip::Backward).count();
    assert!(front > 10 && front < slips.len() - 10, "front at {front}");
    assert!(
        slips[front..].iter().all(|&x| x == Slip::Stick),
        "{slips:?}"
    );
    for c in contacts.iter().skip(1) {
        assert!(c.torque.abs() <= c.bound * (1.0 + 1e-9), "{c:?}");
        match c.slip {
            Slip::Stick => assert!(c.relative_slip.abs() < 1e-12, "{c:?}"),
            x => {
                assert!((c.torque - x.sign() * c.bound).abs() <= 1e-12 * c.bound);
                assert!(c.relative_slip * x.sign() >= -1e-14, "{c:?}");
            }
        }
    }
    assert!(
        back.stats().integrations <= 10,
        "{} active-set iterations",
        back.stats().integrations
    );
}
