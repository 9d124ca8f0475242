//! Solves the paper's two-tube pair many times (for profiling): `cargo run --release --example profile_solve`.
use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};

fn main() {
    let t = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![t.clone(), t]).unwrap();
    let config = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let mut out = Vec::new();
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20_000);
    let start = std::time::Instant::now();
    for _ in 0..n {
        let sol = solver.solve(&robot, &config).unwrap();
        sol.sample_positions_into(1000, &mut out);
    }
    let per = start.elapsed().as_secs_f64() / n as f64;
    println!(
        "{:.2} µs per solve + 1000 samples; tip {:?}",
        per * 1e6,
        out.last().unwrap()
    );
}
