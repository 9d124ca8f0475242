//! The FTL error E of eq. 14 for 200 shapes × 1000 samples of the paper's two-tube deployment
//! (equal tubes, κ = 12 /m, extended together to 10 cm, relative base rotation 160°): the fast
//! branch and bound on one thread and on all cores, and the brute force once for the ratio;
//! and of an exact FTL deployment (helices of equal torsion, κ = 10 and 8 /m, τ = 5 /m,
//! deployed as Fig. 3's plan, `examples/helical-pair.toml`), fast against brute force.
//!
//! `cargo bench -p cannula --bench ftl_metric` (under a minute).

use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use cannula::ftl::{ftl_error, ftl_error_brute_force, run_deployment};
use cannula::test_problems::Counted;
use cannula::{Configuration, Deployment, Robot, Solution, Solver, SolverOptions, Tube, Waypoint};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};

const STEPS: usize = 200;
const SAMPLES: usize = 1000;

fn deployment(steps: usize, angle: f64) -> Vec<Solution> {
    let robot = cannula::test_problems::paper_pair(12.0);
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

/// The exact FTL deployment of `examples/helical-pair.toml`: helices of equal torsion, both
/// tubes advanced together to 6 cm, then the inner alone to 12 cm, angles held.
fn exact_deployment(steps: usize) -> (Vec<Solution>, Vec<f64>) {
    let tube = |k: f64| Tube::new(0.3, k, 1.0, 1.0 / 1.3).with_torsion(5.0);
    let robot = Robot::new(vec![tube(10.0), tube(8.0)]).expect("tubes");
    let w = |t: f64, e: [f64; 2]| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(e.to_vec(), vec![0.0, 0.0]),
    };
    let d = Deployment {
        steps,
        samples: SAMPLES,
        waypoints: vec![
            w(0.0, [0.0, 0.0]),
            w(0.5, [0.06, 0.06]),
            w(1.0, [0.12, 0.06]),
        ],
    };
    let run = run_deployment(
        &robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .expect("deployment");
    let solutions = run
        .solutions
        .into_iter()
        .map(|s| match s {
            cannula::ModelShape::Torsion(s) => s,
            _ => unreachable!("the torsion model gives torsion shapes"),
        })
        .collect();
    (solutions, run.times)
}

/// Dense evaluations of the fast path and the brute force, and their results.
fn counts(shapes: &[Solution], times: &[f64], one: &rayon::ThreadPool, name: &str) {
    let dense = AtomicUsize::new(0);
    let counted = Counted::all(shapes, &dense);
    let fast = one.install(|| ftl_error(&counted, times, SAMPLES));
    let fast_dense = dense.swap(0, Ordering::Relaxed);
    let start = Instant::now();
    let brute = ftl_error_brute_force(&counted, times, SAMPLES);
    let brute_time = start.elapsed();
    let brute_dense = dense.load(Ordering::Relaxed);
    println!(
        "{name}: E = {:.6e} m (brute force {:.6e}, |Δ| = {:.1e}); dense evaluations: fast \
         {fast_dense}, brute force {brute_dense} ({:.1e}); pairs examined sample by sample {} \
         of {}; brute force (counted, 1 thread) {brute_time:.2?}",
        fast.value,
        brute.value,
        (fast.value - brute.value).abs(),
        fast_dense as f64 / brute_dense as f64,
        fast.pairs_evaluated,
        fast.pairs_total
    );
}

fn bench(c: &mut Criterion) {
    let shapes = deployment(STEPS, 160f64.to_radians());
    let times: Vec<f64> = (1..=STEPS).map(|k| k as f64 / STEPS as f64).collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");

    // Work counts, once.
    counts(&shapes, &times, &one, "two tubes at 160°");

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

    let (exact, exact_times) = exact_deployment(STEPS);
    counts(
        &exact,
        &exact_times,
        &one,
        "exact FTL (helices of equal torsion)",
    );
    let mut group = c.benchmark_group("ftl_metric_exact_200x1000");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function(
        format!("fast_{}_threads", rayon::current_num_threads()),
        |b| b.iter(|| ftl_error(black_box(&exact), &exact_times, SAMPLES)),
    );
    group.bench_function("brute_force_1_thread", |b| {
        b.iter(|| ftl_error_brute_force(black_box(&exact), &exact_times, SAMPLES))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
