//! The FTL error E of eq. 14 for 200 shapes × 1000 samples of the paper's two-tube deployment
//! (equal tubes, κ = 12 /m, extended together to 10 cm, relative base rotation 160°): the fast
//! branch and bound on one thread and on all cores, and the brute force once for the ratio.
//!
//! `cargo bench -p cannula --bench ftl_metric` (under a minute).

use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use cannula::ftl::{ftl_error, ftl_error_brute_force};
use cannula::geometry::DenseCurve;
use cannula::{Configuration, Robot, Solution, Solver, SolverOptions, Tube};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use nalgebra::Vector3;

const STEPS: usize = 200;
const SAMPLES: usize = 1000;

fn deployment(steps: usize, angle: f64) -> Vec<Solution> {
    let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![tube.clone(), tube]).expect("robot");
    let mut solver = Solver::new(SolverOptions::default()).expect("options");
    let mut shapes: Vec<Solution> = Vec::with_capacity(steps);
    for k in 1..=steps {
        let e = 0.1 * k as f64 / steps as f64;
        let config = Configuration::with_base_rotation(vec![e, e], vec![0.0, angle]);
        let sol = match shapes.last() {
            Some(previous) => solver.solve_warm(&robot, &config, previous),
            None => solver.solve(&robot, &config),
        };
        shapes.push(sol.expect("solve"));
    }
    shapes
}

/// Counts dense evaluations (sampling goes through `Solution`'s own sampler).
struct Counted<'a> {
    inner: &'a Solution,
    dense: &'a AtomicUsize,
}

impl DenseCurve for Counted<'_> {
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn position(&self, s: f64) -> Vector3<f64> {
        self.dense.fetch_add(1, Ordering::Relaxed);
        self.inner.position(s)
    }
    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        self.inner.sample_positions_into(count, out)
    }
}

fn bench(c: &mut Criterion) {
    let shapes = deployment(STEPS, 160f64.to_radians());
    let times: Vec<f64> = (1..=STEPS).map(|k| k as f64 / STEPS as f64).collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");

    // Work counts, once.
    let dense = AtomicUsize::new(0);
    let counted: Vec<Counted> = shapes
        .iter()
        .map(|s| Counted {
            inner: s,
            dense: &dense,
        })
        .collect();
    let fast = one.install(|| ftl_error(&counted, &times, SAMPLES));
    let fast_dense = dense.swap(0, Ordering::Relaxed);
    let start = Instant::now();
    let brute = ftl_error_brute_force(&counted, &times, SAMPLES);
    let brute_time = start.elapsed();
    let brute_dense = dense.load(Ordering::Relaxed);
    let w = fast.worst.expect("a worst pair");
    println!(
        "E = {:.6e} m (brute force {:.6e}, |Δ| = {:.1e}) between steps {} and {} at s = {:.4} m",
        fast.value,
        brute.value,
        (fast.value - brute.value).abs(),
        w.k1 + 1,
        w.k2 + 1,
        w.s
    );
    println!(
        "dense evaluations: fast {fast_dense}, brute force {brute_dense} ({:.1e}); pairs examined \
         sample by sample {} of {}; brute force (counted, 1 thread) {brute_time:.2?}",
        fast_dense as f64 / brute_dense as f64,
        fast.pairs_evaluated,
        fast.pairs_total
    );

    let mut group = c.benchmark_group("ftl_metric_200x1000");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    group.bench_function("fast_1_thread", |b| {
        b.iter(|| one.install(|| ftl_error(black_box(&shapes), &times, SAMPLES)))
    });
    group.bench_function(
        format!("fast_{}_threads", rayon::current_num_threads()),
        |b| b.iter(|| ftl_error(black_box(&shapes), &times, SAMPLES)),
    );
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1));
    group.measurement_time(Duration::from_secs(3));
    group.bench_function("brute_force_1_thread", |b| {
        b.iter(|| ftl_error_brute_force(black_box(&shapes), &times, SAMPLES))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
