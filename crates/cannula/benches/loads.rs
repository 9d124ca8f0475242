//! Loaded-model benchmarks (issue 12's speed targets):
//! `cargo bench -p cannula --bench loads -- --sample-size 10`.
//!
//! - the paper pair at 10 cm, 160°, with a tip force (target ≤ 60 µs);
//! - the three-tube nitinol robot under gravity (target ≤ 150 µs);
//! - each with the tip compliance and actuation Jacobian added (target: ≤ 50% more);
//! - the torsion model on the same configurations, for the cost of the loads.

use cannula::mechanics::loaded::sensitivity::sensitivity;
use cannula::mechanics::loaded::LoadedSolver;
use cannula::test_problems::{
    heavy_nitinol_three, nitinol_three, pair_tip_load, paper_configuration, paper_pair,
};
use cannula::{Solver, SolverOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let options = SolverOptions::default();
    let mut torsion = Solver::new(options.clone()).unwrap();

    // A tissue-like tip load on the paper pair: 0.2 N sideways, 0.1 N against the tip.
    let (pair, pair_config) = (
        paper_pair(12.0),
        paper_configuration(0.1, 160f64.to_radians()),
    );
    let mut solver = LoadedSolver::new(options.clone(), pair_tip_load()).unwrap();
    c.bench_function("loaded: paper pair, tip force: solve", |b| {
        b.iter(|| {
            black_box(
                solver
                    .solve(black_box(&pair), black_box(&pair_config))
                    .unwrap(),
            )
        })
    });
    c.bench_function(
        "loaded: paper pair, tip force: solve + compliance + Jacobian",
        |b| {
            b.iter(|| {
                let sol = solver
                    .solve(black_box(&pair), black_box(&pair_config))
                    .unwrap();
                black_box(sensitivity(&sol).unwrap())
            })
        },
    );
    c.bench_function("torsion: paper pair: solve", |b| {
        b.iter(|| {
            black_box(
                torsion
                    .solve(black_box(&pair), black_box(&pair_config))
                    .unwrap(),
            )
        })
    });

    // Nitinol (ρ = 6450 kg/m³) under its own weight, gravity across the base axis.
    let (robot, config) = nitinol_three();
    let (heavy, _, gravity) = heavy_nitinol_three();
    let mut solver = LoadedSolver::new(options, gravity).unwrap();
    c.bench_function("loaded: nitinol three-tube, gravity: solve", |b| {
        b.iter(|| black_box(solver.solve(black_box(&heavy), black_box(&config)).unwrap()))
    });
    c.bench_function(
        "loaded: nitinol three-tube, gravity: solve + compliance + Jacobian",
        |b| {
            b.iter(|| {
                let sol = solver.solve(black_box(&heavy), black_box(&config)).unwrap();
                black_box(sensitivity(&sol).unwrap())
            })
        },
    );
    c.bench_function("torsion: nitinol three-tube: solve", |b| {
        b.iter(|| {
            black_box(
                torsion
                    .solve(black_box(&robot), black_box(&config))
                    .unwrap(),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
