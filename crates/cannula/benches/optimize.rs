//! `study::optimize` on the paper's pair (κ = 12 1/m, 160°, 10 cm) with the fast setting of
//! the tests (K = 1, 80 evaluations, 20 × 100 coarse, 40 × 200 final), and one E evaluation
//! at the default coarse and full resolutions of the all-together deployment, the unit the
//! optimiser spends, and the metric of an optimised deployment at `cannula ftl`'s tolerance
//! and the search's: `cargo bench -p cannula --bench optimize -- --sample-size 10`.
//! The full default run is timed by `cannula optimize examples/paper-pair.toml` (it prints
//! its wall time), figures in docs/optimize.md.

use cannula::ftl::{ftl_error, ftl_error_within, run_deployment};
use cannula::study::optimize::optimize;
use cannula::test_problems::{fast_optimize_settings, paper_pair};
use cannula::{Configuration, Deployment, SolverOptions, Waypoint};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn together(steps: usize, samples: usize) -> Deployment {
    let w = |t: f64, e: f64| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(
            vec![e, e],
            vec![0.0, 160f64.to_radians()],
        ),
    };
    Deployment {
        steps,
        samples,
        waypoints: vec![w(0.0, 0.0), w(1.0, 0.1)],
    }
}

fn bench(c: &mut Criterion) {
    let options = SolverOptions::default();
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let mut g = c.benchmark_group("optimize");
    g.sample_size(10);
    for (steps, samples) in [(50, 250), (200, 1000)] {
        let d = together(steps, samples);
        g.bench_function(format!("one E evaluation, {steps} × {samples}"), |b| {
            b.iter(|| {
                let run = run_deployment(&robot, &d, &cannula::Model::Torsion, &options).unwrap();
                black_box(ftl_error(&run.solutions, &run.times, samples).value)
            })
        });
    }
    let fast = fast_optimize_settings();
    let r = optimize(&robot, &target, &fast, &cannula::Model::Torsion, &options).unwrap();
    println!(
        "fast setting: E = {:.4e} m (together {:.4e} m), {} evaluations",
        r.ftl_error,
        r.baseline.together.unwrap_or(f64::NAN),
        r.evaluations
    );
    // The search's evaluation (E to a relative 1e-4) against `cannula ftl`'s (1e-9) at
    // 200 × 1000 on an optimised deployment, where many pairs nearly tie.
    let mut best = r.deployment.clone();
    (best.steps, best.samples) = (200, 1000);
    let run = run_deployment(&robot, &best, &cannula::Model::Torsion, &options).unwrap();
    for (name, relative) in [("cannula ftl's 1e-9", 1e-9), ("the search's 1e-4", 1e-4)] {
        g.bench_function(
            format!("metric of an optimised 200 × 1000 deployment, tolerance {name}"),
            |b| {
                b.iter(|| {
                    black_box(ftl_error_within(&run.solutions, &run.times, 1000, relative).value)
                })
            },
        );
    }
    g.bench_function("optimize, fast setting (K = 1, 80 evaluations)", |b| {
        b.iter(|| {
            black_box(
                optimize(&robot, &target, &fast, &cannula::Model::Torsion, &options)
                    .unwrap()
                    .ftl_error,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
