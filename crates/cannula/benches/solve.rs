//! Solve benchmarks: `cargo bench -p cannula --bench solve`.

use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn paper_pair() -> (Robot, Configuration) {
    let t = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![t.clone(), t]).unwrap();
    let config = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    (robot, config)
}

/// Three nitinol tubes (E = 50 GPa, ν = 0.33) with straight transmissions, actuator input.
fn nitinol_three() -> (Robot, Configuration) {
    let e = 50e9;
    let g = cannula::tube::shear_modulus(e, 0.33);
    let tubes = vec![
        Tube::from_material(0.40, 15.0, e, g, 0.92e-3, 0.64e-3).with_curved_length(0.10),
        Tube::from_material(0.30, 10.0, e, g, 1.40e-3, 1.06e-3).with_curved_length(0.08),
        Tube::from_material(0.20, 6.0, e, g, 2.00e-3, 1.60e-3).with_curved_length(0.06),
    ];
    let robot = Robot::new(tubes).unwrap();
    // As examples/nitinol-three-tube.toml: actuators at 0°, 60° and 120°.
    let config = Configuration::with_actuator_rotation(
        vec![0.15, 0.10, 0.05],
        vec![0.0, 60f64.to_radians(), 120f64.to_radians()],
    );
    (robot, config)
}

fn bench(c: &mut Criterion) {
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let (robot, config) = paper_pair();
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
