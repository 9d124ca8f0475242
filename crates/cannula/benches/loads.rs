//! Loaded-model benchmarks (issue 12's speed targets):
//! `cargo bench -p cannula --bench loads -- --sample-size 10`.
//!
//! - the paper pair at 10 cm, 160°, with a tip force (target ≤ 60 µs);
//! - the three-tube nitinol robot under gravity (target ≤ 150 µs);
//! - each with the tip compliance and actuation Jacobian added (target: ≤ 50% more);
//! - the torsion model on the same configurations, for the cost of the loads.
//!
//! Before criterion's runs it prints the matrices' share measured interleaved: 201 rounds
//! of 25 solves and of 25 solves with both matrices, alternately, and the median of the
//! rounds' ratios (a machine whose speed drifts during the run moves both alike); and, the
//! same way, what the Runge–Kutta steps' AVX2 code saves ([`cannula::allow_avx2`]).

use cannula::mechanics::loaded::LoadedSolver;
use cannula::model::Loads;
use cannula::test_problems::{
    heavy_nitinol_three, nitinol_three, pair_tip_load, paper_configuration, paper_pair,
};
use cannula::{Configuration, Robot, Solver, SolverOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Instant;

/// Rounds of [`interleaved`].
const ROUNDS: usize = 201;

/// Median time per call (µs) of `solve` and of `both`, timed in alternate rounds, and the
/// median of the rounds' ratios both/solve (each from two neighbouring measurements, so a
/// machine whose speed drifts moves both alike).
fn interleaved(mut solve: impl FnMut(), mut both: impl FnMut()) -> (f64, f64, f64) {
    const CALLS: usize = 25;
    let time = |f: &mut dyn FnMut()| {
        let start = Instant::now();
        for _ in 0..CALLS {
            f();
        }
        start.elapsed().as_secs_f64() * 1e6 / CALLS as f64
    };
    let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        let (ta, tb) = (time(&mut solve), time(&mut both));
        a.push(ta);
        b.push(tb);
        r.push(tb / ta);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(&mut a), median(&mut b), median(&mut r))
}

/// Prints the matrices' share for `robot` at `config` under `loads`, measured
/// [`interleaved`] with a solver for each side: with the Runge–Kutta steps' AVX2 code (the
/// default where the processor has it) and without ([`cannula::allow_avx2`]).
fn print_share(
    name: &str,
    options: &SolverOptions,
    loads: &Loads,
    robot: &Robot,
    config: &Configuration,
) {
    let new = || LoadedSolver::new(options.clone(), loads.clone()).unwrap();
    let (mut solver, mut other) = (new(), new());
    for avx2 in [true, false] {
        let before = cannula::allow_avx2(avx2);
        let (solve, both, ratio) = interleaved(
            || {
                black_box(solver.solve(black_box(robot), config).unwrap());
            },
            || {
                let sol = other.solve(black_box(robot), config).unwrap();
                black_box(other.sensitivity(&sol).unwrap());
            },
        );
        cannula::allow_avx2(before);
        println!(
            "{name} ({}): solve {solve:.1} µs, with compliance + Jacobian {both:.1} µs \
             (medians); the matrices add {:.0} % (median of {} interleaved rounds' ratios)",
            if avx2 {
                "AVX2 where available"
            } else {
                "without AVX2"
            },
            100.0 * (ratio - 1.0),
            ROUNDS
        );
    }
}

/// Prints what AVX2 saves on `run` ([`cannula::allow_avx2`]), measured [`interleaved`].
fn print_avx2(name: &str, run: impl FnMut()) {
    let run = std::cell::RefCell::new(run);
    let side = |allowed: bool| {
        let run = &run;
        move || {
            let before = cannula::allow_avx2(allowed);
            (run.borrow_mut())();
            cannula::allow_avx2(before);
        }
    };
    let (a, b, ratio) = interleaved(side(false), side(true));
    println!(
        "{name}: {a:.1} µs without AVX2, {b:.1} µs with it (medians): {:.0} % less \
         (median of {ROUNDS} interleaved rounds' ratios)",
        100.0 * (1.0 - ratio)
    );
}

fn bench(c: &mut Criterion) {
    let options = SolverOptions::default();
    let mut torsion = Solver::new(options.clone()).unwrap();

    // A tissue-like tip load on the paper pair: 0.2 N sideways, 0.1 N against the tip.
    let (pair, pair_config) = (
        paper_pair(12.0),
        paper_configuration(0.1, 160f64.to_radians()),
    );
    let tip_load = pair_tip_load();
    print_share(
        "paper pair, tip force",
        &options,
        &tip_load,
        &pair,
        &pair_config,
    );
    // For comparison (no target): a lateral line force as well, under which every rotation
    // column is integrated (no symmetry: docs/model.md, "Compliance and actuation Jacobian").
    let lateral = Loads {
        distributed_force: nalgebra::Vector3::new(0.5, 0.0, 0.0),
        ..tip_load.clone()
    };
    print_share(
        "paper pair, tip force and a lateral line force",
        &options,
        &lateral,
        &pair,
        &pair_config,
    );
    let mut solver = LoadedSolver::new(options.clone(), tip_load).unwrap();
    print_avx2(
        "paper pair, tip force, solve + compliance + Jacobian",
        || {
            let sol = solver.solve(black_box(&pair), &pair_config).unwrap();
            black_box(solver.sensitivity(&sol).unwrap());
        },
    );
    print_avx2("paper pair, torsion model", || {
        black_box(torsion.solve(black_box(&pair), &pair_config).unwrap());
    });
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
                black_box(solver.sensitivity(&sol).unwrap())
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
    print_share(
        "nitinol three-tube, gravity",
        &options,
        &gravity,
        &heavy,
        &config,
    );
    let mut solver = LoadedSolver::new(options, gravity).unwrap();
    print_avx2(
        "nitinol three-tube, gravity, solve + compliance + Jacobian",
        || {
            let sol = solver.solve(black_box(&heavy), &config).unwrap();
            black_box(solver.sensitivity(&sol).unwrap());
        },
    );
    c.bench_function("loaded: nitinol three-tube, gravity: solve", |b| {
        b.iter(|| black_box(solver.solve(black_box(&heavy), black_box(&config)).unwrap()))
    });
    c.bench_function(
        "loaded: nitinol three-tube, gravity: solve + compliance + Jacobian",
        |b| {
            b.iter(|| {
                let sol = solver.solve(black_box(&heavy), black_box(&config)).unwrap();
                black_box(solver.sensitivity(&sol).unwrap())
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
