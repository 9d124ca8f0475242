//! Solves a robot many times, for profiling:
//! `cargo run --release --example profile_solve -- [COUNT] [pair|three]`.
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair};
use cannula::{Solver, SolverOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let case = args.next().unwrap_or_else(|| "pair".into());
    let (robot, config) = if case == "three" {
        nitinol_three()
    } else {
        (
            paper_pair(12.0),
            paper_configuration(0.1, 160f64.to_radians()),
        )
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
