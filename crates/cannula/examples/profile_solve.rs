//! Solves a robot many times, for profiling:
//! `cargo run --release --example profile_solve -- [COUNT] [pair|three]`.
use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let case = args.next().unwrap_or_else(|| "pair".into());
    let (robot, config) = if case == "three" {
        let e = 50e9;
        let g = cannula::tube::shear_modulus(e, 0.33);
        let tubes = vec![
            Tube::from_material(0.40, 15.0, e, g, 0.92e-3, 0.64e-3).with_curved_length(0.10),
            Tube::from_material(0.30, 10.0, e, g, 1.40e-3, 1.06e-3).with_curved_length(0.08),
            Tube::from_material(0.20, 6.0, e, g, 2.00e-3, 1.60e-3).with_curved_length(0.06),
        ];
        let config = Configuration::with_actuator_rotation(
            vec![0.15, 0.10, 0.05],
            vec![0.0, 60f64.to_radians(), 120f64.to_radians()],
        );
        (Robot::new(tubes).unwrap(), config)
    } else {
        let t = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
        let config =
            Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
        (Robot::new(vec![t.clone(), t]).unwrap(), config)
    };
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let mut out = Vec::new();
    let start = std::time::Instant::now();
    let mut stats = None;
    for _ in 0..n {
        let sol = solver.solve(&robot, &config).unwrap();
        sol.sample_positions_into(1000, &mut out);
        stats = Some(sol.stats().clone());
    }
    let per = start.elapsed().as_secs_f64() / n as f64;
    println!(
        "{case}: {:.2} µs per solve + 1000 samples; {:?}",
        per * 1e6,
        stats.unwrap()
    );
}
