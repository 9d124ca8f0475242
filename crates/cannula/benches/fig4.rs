//! One point and one curve of the paper's Fig. 4 (E against the angle between two tubes):
//! `cargo bench -p cannula --bench fig4`.

use cannula::ftl::analyze;
use cannula::test_problems::paper_pair;
use cannula::{Configuration, SolverOptions};
use cannula::{Deployment, Waypoint};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rayon::prelude::*;

/// Both tubes inserted together from 0 to 10 cm at fixed rotations [0, angle].
fn deployment(angle_deg: f64) -> Deployment {
    let a = angle_deg.to_radians();
    let w = |t: f64, e: f64| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(vec![e, e], vec![0.0, a]),
    };
    Deployment {
        steps: 200,
        samples: 1000,
        waypoints: vec![w(0.0, 0.0), w(1.0, 0.1)],
    }
}

fn angles() -> Vec<f64> {
    let mut a: Vec<f64> = (0..=36).map(|i| 5.0 * i as f64).collect();
    a.extend([172.0, 174.0, 176.0, 177.0, 178.0, 179.0, 179.5]);
    a
}

fn bench(c: &mut Criterion) {
    let options = SolverOptions::default();
    let r = paper_pair(12.0);
    let d = deployment(160.0);
    let one = analyze(&r, &d, &cannula::Model::Torsion, &options).unwrap();
    println!(
        "Fig. 4 point κ = 12, 160°: E = {:.6e} m, λ = {:?}",
        one.error.value, one.exact.bifurcation_parameter
    );
    let mut g = c.benchmark_group("fig4");
    g.sample_size(10);
    g.bench_function("one point (κ = 12, 160°, 200 × 1000), all cores", |b| {
        b.iter(|| {
            black_box(
                analyze(&r, &d, &cannula::Model::Torsion, &options)
                    .unwrap()
                    .error
                    .value,
            )
        })
    });
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("one point, E on one thread", |b| {
        b.iter(|| {
            single.install(|| {
                black_box(
                    analyze(&r, &d, &cannula::Model::Torsion, &options)
                        .unwrap()
                        .error
                        .value,
                )
            })
        })
    });
    let all = angles();
    g.bench_function("one curve (κ = 12, 44 angles), all cores", |b| {
        b.iter(|| {
            let e: Vec<f64> = all
                .par_iter()
                .map(|&a| {
                    analyze(&r, &deployment(a), &cannula::Model::Torsion, &options)
                        .unwrap()
                        .error
                        .value
                })
                .collect();
            black_box(e)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
