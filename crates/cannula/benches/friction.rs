//! Frictional-model benchmarks (issue 26's speed targets):
//! `cargo bench -p cannula --bench friction -- --sample-size 10`.
//!
//! - a frictional step of the paper's pair (10 cm, 160°, τ = 2 N·m/m): right after a reversal
//!   (the slip front leaves the base: the active-set method's hardest case) and on a slipping
//!   branch; target ≤ 20× a frictionless solve;
//! - the frictionless solve of the same configuration (the torsion model), for the ratio;
//! - a rotation cycle of amplitude 0.8 rad in steps of 0.01 rad (r0 → r0 + 0.8 → r0 − 0.8 →
//!   r0 + 0.8: 400 steps); target < 0.5 s;
//! - the band (two saturated equilibria, from one frictionless solve); target ≈ two
//!   frictionless solves.
//!
//! Before criterion's runs it prints the ratios measured interleaved (201 rounds, medians of
//! the rounds' ratios, so a machine whose speed drifts moves both sides alike).

use cannula::mechanics::friction::{
    hysteresis, FrictionOptions, FrictionSolution, FrictionSolver, HysteresisSpec,
};
use cannula::model::Friction;
use cannula::test_problems::{paper_configuration, paper_pair};
use cannula::{Configuration, Robot, Solver, SolverOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Instant;

const ANGLE: f64 = 160.0 * std::f64::consts::PI / 180.0;

/// Median time per call (µs) of `a` and of `b` in alternate rounds, and the median of the
/// rounds' ratios b/a.
fn interleaved(
    mut a: impl FnMut(),
    mut b: impl FnMut(),
    rounds: usize,
    calls: usize,
) -> (f64, f64, f64) {
    let time = |f: &mut dyn FnMut()| {
        let start = Instant::now();
        for _ in 0..calls {
            f();
        }
        start.elapsed().as_secs_f64() * 1e6 / calls as f64
    };
    let (mut ta, mut tb, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        let (x, y) = (time(&mut a), time(&mut b));
        ta.push(x);
        tb.push(y);
        r.push(y / x);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(&mut ta), median(&mut tb), median(&mut r))
}

/// The paper's pair turned to `r` (tube 2's base angle).
fn config(r: f64) -> Configuration {
    let mut c = paper_configuration(0.1, ANGLE);
    if let cannula::Rotation::Base(v) = &mut c.rotation {
        v[1] = r;
    }
    c
}

/// A state on the rising branch at 160° + 0.2 (every pair slipping), reached from the
/// frictionless state in steps of 0.01.
fn rising(fs: &mut FrictionSolver, robot: &Robot) -> (FrictionSolution, Configuration) {
    let mut c = config(ANGLE);
    let mut s = fs.solve(robot, &c).unwrap();
    for k in 1..=20 {
        let next = config(ANGLE + 0.01 * k as f64);
        s = fs.solve_step(robot, &next, &s, &c).unwrap();
        c = next;
    }
    (s, c)
}

fn bench(c: &mut Criterion) {
    let robot = paper_pair(12.0);
    let base = config(ANGLE);
    let mut torsion = Solver::new(SolverOptions::default()).unwrap();
    let mut fs = FrictionSolver::new(Friction::new(2.0), FrictionOptions::default()).unwrap();
    let (top, top_config) = rising(&mut fs, &robot);
    let (down, up) = (config(ANGLE + 0.19), config(ANGLE + 0.21));
    let rounds = 101;
    let (tf, tr, ratio) = interleaved(
        || {
            black_box(torsion.solve(&robot, &base).unwrap());
        },
        || {
            black_box(fs.solve_step(&robot, &down, &top, &top_config).unwrap());
        },
        rounds,
        20,
    );
    println!("frictionless solve {tf:.1} µs; frictional step after a reversal {tr:.1} µs: {ratio:.1}× (target ≤ 20×)");
    let (tf, ts, ratio) = interleaved(
        || {
            black_box(torsion.solve(&robot, &base).unwrap());
        },
        || {
            black_box(fs.solve_step(&robot, &up, &top, &top_config).unwrap());
        },
        rounds,
        20,
    );
    println!("frictionless solve {tf:.1} µs; frictional step on a slipping branch {ts:.1} µs: {ratio:.1}× (target ≤ 20×)");
    let (tf, tb, ratio) = interleaved(
        || {
            black_box(torsion.solve(&robot, &base).unwrap());
        },
        || {
            black_box(fs.band(&robot, &base).unwrap());
        },
        rounds,
        20,
    );
    println!("frictionless solve {tf:.1} µs; band {tb:.1} µs: {ratio:.1} frictionless solves (target ≈ 2)");
    let spec = HysteresisSpec {
        tube: 1,
        amplitude: 0.8,
        cycles: 1,
        step: 0.01,
    };
    let start = Instant::now();
    let lp = hysteresis(&mut fs, &robot, &base, &spec).unwrap();
    println!(
        "rotation cycle of amplitude 0.8 rad in 0.01 rad steps ({} points): {:.3} s (target < 0.5 s)",
        lp.points.len(),
        start.elapsed().as_secs_f64()
    );

    let mut g = c.benchmark_group("friction");
    g.bench_function("frictionless solve (torsion model)", |b| {
        b.iter(|| torsion.solve(&robot, &base).unwrap())
    });
    g.bench_function("frictional step after a reversal", |b| {
        b.iter(|| fs.solve_step(&robot, &down, &top, &top_config).unwrap())
    });
    g.bench_function("frictional step on a slipping branch", |b| {
        b.iter(|| fs.solve_step(&robot, &up, &top, &top_config).unwrap())
    });
    g.bench_function("band", |b| b.iter(|| fs.band(&robot, &base).unwrap()));
    g.sample_size(10);
    g.bench_function("rotation cycle 0.8 rad, 0.01 rad steps", |b| {
        b.iter(|| hysteresis(&mut fs, &robot, &base, &spec).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
