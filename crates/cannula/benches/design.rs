//! `cannula design` on a 20-tube catalog (four sizes of five tubes: arcs, equal-torsion
//! helices, a straight tube) against one target behind an obstacle: the closed-form search
//! over every nesting tube set (up to two tubes, the default), and the whole design with the
//! best one checked by the mechanics (200 steps × 1000 samples); the same two for the
//! example task `examples/design-task.toml` (12 tubes, two obstacles).

use cannula::io::load_task;
use cannula::study::design::{design, search, DesignTask, Obstacle};
use cannula::{SolverOptions, Tube};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn catalog() -> Vec<Tube> {
    let sizes = [
        (0.40, 0.20, 0.9e-3, 0.6e-3),
        (0.34, 0.17, 1.4e-3, 1.05e-3),
        (0.28, 0.14, 2.0e-3, 1.6e-3),
        (0.22, 0.11, 2.7e-3, 2.2e-3),
    ];
    let shapes = [(1.0, 0.0), (0.7, 0.0), (0.45, 0.0), (0.6, 8.0), (0.0, 0.0)];
    let mut out = Vec::new();
    for (j, &(length, curved, od, id)) in sizes.iter().enumerate() {
        let base = 20.0 / (1.0 + j as f64);
        for (k, &(f, tau)) in shapes.iter().enumerate() {
            out.push(
                Tube::from_material(length, base * f, 50e9, 50e9 / 2.66, od, id)
                    .with_curved_length(curved)
                    .with_torsion(tau)
                    .with_name(format!("t{j}{k}")),
            );
        }
    }
    out
}

fn task() -> DesignTask {
    let mut t = DesignTask::new(catalog(), Vector3::new(0.03, -0.02, 0.11));
    t.target.tolerance = 0.5e-3;
    t.obstacles.push(Obstacle {
        center: Vector3::new(0.013, -0.009, 0.06),
        radius: 0.012,
    });
    t.design.clearance = 1e-3;
    t
}

fn bench(c: &mut Criterion) {
    let t = task();
    let found = search(&t);
    println!(
        "20-tube catalog: {} tube sets, {} candidates, best {:?} (feasible: {})",
        found.sets,
        found.candidates.len(),
        found.candidates[0].names,
        found.candidates[0].miss.is_none()
    );
    let mut g = c.benchmark_group("design");
    g.sample_size(10);
    g.bench_function("search, 20 tubes, up to 2", |b| b.iter(|| search(&t)));
    g.bench_function("design (search + check of the best), 20 tubes", |b| {
        b.iter(|| design(&t, 1, &SolverOptions::default()).unwrap())
    });
    let example =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/design-task.toml");
    let e = load_task(&example).expect("the example task");
    g.bench_function("search, examples/design-task.toml", |b| {
        b.iter(|| search(&e))
    });
    g.bench_function(
        "design (search + check of the best), examples/design-task.toml",
        |b| b.iter(|| design(&e, 1, &SolverOptions::default()).unwrap()),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
