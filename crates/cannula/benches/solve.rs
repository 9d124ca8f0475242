//! Solve benchmarks: `cargo bench -p cannula --bench solve`.

use cannula::test_problems::{nitinol_three, paper_configuration, paper_pair};
use cannula::{Solver, SolverOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn bench(c: &mut Criterion) {
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let (robot, config) = (
        paper_pair(12.0),
        paper_configuration(0.1, 160f64.to_radians()),
    );
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(1000);
    c.bench_function("paper pair: solve + 1000 samples", |b| {
        b.iter(|| {
            let sol = solver.solve(black_box(&robot), black_box(&config)).unwrap();
            sol.sample_positions_into(1000, &mut out);
            black_box(&out);
        })
    });
    c.bench_function("paper pair: solve only", |b| {
        b.iter(|| black_box(solver.solve(black_box(&robot), black_box(&config)).unwrap()))
    });
    let sol = solver.solve(&robot, &config).unwrap();
    c.bench_function("paper pair: 1000 samples only", |b| {
        b.iter(|| {
            sol.sample_positions_into(1000, &mut out);
            black_box(&out);
        })
    });
    let (robot3, config3) = nitinol_three();
    c.bench_function("nitinol three-tube: solve + 1000 samples", |b| {
        b.iter(|| {
            let sol = solver
                .solve(black_box(&robot3), black_box(&config3))
                .unwrap();
            sol.sample_positions_into(1000, &mut out);
            black_box(&out);
        })
    });
    let s3 = solver.solve(&robot3, &config3).unwrap();
    println!("paper pair stats: {:?}", sol.stats());
    println!("nitinol stats: {:?}", s3.stats());
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
