//! Solves a robot many times, for profiling (valgrind's callgrind counts instructions,
//! which do not depend on the machine's load):
//! `cargo run --release --example profile_solve -- [COUNT] [CASE]`, CASE one of
//! `pair` (the paper pair, torsion model), `three` (the nitinol three-tube robot),
//! `pair-tip` (the pair under the tip force of `benches/loads.rs`), `three-gravity` (the
//! nitinol robot under its weight), and `pair-tip-sens`, `three-gravity-sens` (the same
//! with the tip compliance and actuation Jacobian).
use cannula::mechanics::loaded::LoadedSolver;
use cannula::model::Loads;
use cannula::test_problems::{
    heavy_nitinol_three, nitinol_three, pair_tip_load, paper_configuration, paper_pair,
};
use cannula::{Configuration, Robot, Solver, SolverOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let case = args.next().unwrap_or_else(|| "pair".into());
    let (robot, config) = if case.starts_with("three") {
        nitinol_three()
    } else {
        (
            paper_pair(12.0),
            paper_configuration(0.1, 160f64.to_radians()),
        )
    };
    let start = std::time::Instant::now();
    let stats = match case.as_str() {
        "pair" | "three" => torsion(n, &robot, &config),
        "pair-tip" | "pair-tip-sens" => {
            loaded(n, &robot, &config, pair_tip_load(), case.ends_with("sens"))
        }
        "three-gravity" | "three-gravity-sens" => {
            let (heavy, _, loads) = heavy_nitinol_three();
            loaded(n, &heavy, &config, loads, case.ends_with("sens"))
        }
        other => {
            eprintln!("unknown case {other}");
            std::process::exit(2);
        }
    };
    let per = start.elapsed().as_secs_f64() / n as f64;
    println!("{case}: {:.2} µs per solve; {stats:?}", per * 1e6);
}

fn torsion(n: usize, robot: &Robot, config: &Configuration) -> cannula::Stats {
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let mut out = Vec::new();
    let mut stats = None;
    for _ in 0..n {
        let sol = solver.solve(robot, config).unwrap();
        sol.sample_positions_into(1000, &mut out);
        stats = Some(sol.stats().clone());
    }
    stats.unwrap()
}

fn loaded(
    n: usize,
    robot: &Robot,
    config: &Configuration,
    loads: Loads,
    sens: bool,
) -> cannula::Stats {
    let mut solver = LoadedSolver::new(SolverOptions::default(), loads).unwrap();
    let mut stats = None;
    for _ in 0..n {
        let sol = solver.solve(robot, config).unwrap();
        if sens {
            std::hint::black_box(solver.sensitivity(&sol).unwrap());
        }
        stats = Some(sol.stats().clone());
    }
    stats.unwrap()
}
