//! Stability benchmarks: `cargo bench -p cannula --bench stability`.
//!
//! The Jacobi test's cost inside a solve is read against the same solves in
//! `benches/solve.rs` before the test existed (docs/performance.md); here: the analyses built
//! on it, `branches` (two tubes, 1000 points) and `snap_free` (three tubes), and the solve that
//! has to search for a stable equilibrium (the λ ≈ 27.8 pair) against a plain one.

use cannula::analysis::stability::{branches, snap_free};
use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair};
use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let options = SolverOptions::default();
    let (robot, config) = (
        paper_pair(12.0),
        paper_configuration(0.1, 160f64.to_radians()),
    );
    let mut solver = Solver::new(options.clone()).unwrap();
    c.bench_function("paper pair: solve (with the Jacobi test)", |b| {
        b.iter(|| black_box(solver.solve(black_box(&robot), black_box(&config)).unwrap()))
    });
    let t = Tube::new(0.3853, 12.0, 1.0, 1.0 / 1.3);
    let pair = Robot::new(vec![t.clone(), t]).unwrap();
    let hard = Configuration::with_base_rotation(vec![0.3853, 0.3853], vec![0.0, 3.0]);
    c.bench_function(
        "λ = 27.8 pair at 3.0 rad: solve with the stable search",
        |b| b.iter(|| black_box(solver.solve(black_box(&pair), black_box(&hard)).unwrap())),
    );
    c.bench_function("paper pair: branches, 1000 points", |b| {
        b.iter(|| {
            black_box(
                branches(&robot, &config, 1, 1000, &cannula::Model::Torsion, &options).unwrap(),
            )
        })
    });
    let (robot3, config3) = nitinol_three();
    c.bench_function("nitinol three-tube: snap_free", |b| {
        b.iter(|| {
            black_box(snap_free(&robot3, &config3, &cannula::Model::Torsion, &options).unwrap())
        })
    });
    let free = snap_free(&robot3, &config3, &cannula::Model::Torsion, &options).unwrap();
    println!(
        "nitinol three-tube: snap_free = {}, worst {:?}",
        free.snap_free, free.worst
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(300));
    targets = bench
}
criterion_main!(benches);
