//! Tubes as they are made (docs/tubes.md), against the constant form with the same break
//! points: `cargo bench -p cannula --bench tubes`.
//!
//! Before criterion's runs it prints the ratios issue 22 asks for, measured interleaved
//! (201 rounds alternating the two robots of a pair, 25 solves each; the median of the
//! rounds' ratios), so that the machine's drift cancels:
//! - a segmented pair whose out-of-plane pieces go through the general equations, and a keyed
//!   pair, each against the constant-form pair with the same breaks (target ≤ 1.5×);
//! - a profile of K pieces against K segments (target ≤ 1×).

use std::time::Instant;

use cannula::model::{Precurvature, Profile, Segment};
use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

/// Two tubes straight over 0.2 m, then curved: the constant form (breaks at the transitions
/// and the ends).
fn constant_pair() -> Robot {
    Robot::new(vec![
        Tube::new(0.3, 12.0, 1.0, 0.77).with_curved_length(0.1),
        Tube::new(0.25, 8.0, 1.4, 1.1).with_curved_length(0.1),
    ])
    .unwrap()
}

/// The same breaks, the curved pieces out of plane (general segments).
fn segmented_pair() -> Robot {
    let seg = |length: f64, u: [f64; 3]| Segment {
        length,
        precurvature: Vector3::from(u),
    };
    let a = Precurvature::Segments(vec![seg(0.2, [0.0; 3]), seg(0.1, [10.0, 6.6, 0.0])]);
    let b = Precurvature::Segments(vec![seg(0.15, [0.0; 3]), seg(0.1, [6.0, -5.3, 0.0])]);
    Robot::new(vec![
        Tube::new(0.3, 0.0, 1.0, 0.77).with_precurvature(a),
        Tube::new(0.25, 0.0, 1.4, 1.1).with_precurvature(b),
    ])
    .unwrap()
}

/// The constant pair keyed at 1 rad.
fn keyed_pair() -> Robot {
    let t = constant_pair().tubes().to_vec();
    Robot::new(vec![t[0].clone().with_key(1.0), t[1].clone()]).unwrap()
}

/// A tube straight over 0.2 m, then K − 1 linear pieces (a profile of K + 1 samples), or the
/// same number of constant segments, inside a circular tube.
fn ramp(samples: usize, profile: bool) -> Robot {
    let u = |i: usize| Vector3::new(6.0 + 8.0 * i as f64 / samples as f64, 2.0, 0.0);
    let sigma = |i: usize| 0.2 + 0.1 * i as f64 / (samples - 1) as f64;
    let p = if profile {
        // Straight to σ = 0.2, then K − 1 linear pieces: K + 1 samples, K pieces in all.
        let mut arc_length = vec![0.0];
        let mut precurvature = vec![Vector3::zeros()];
        for i in 0..samples {
            arc_length.push(sigma(i));
            precurvature.push(if i == 0 { Vector3::zeros() } else { u(i) });
        }
        Precurvature::Profile(Profile {
            arc_length,
            precurvature,
        })
    } else {
        let mut segments = vec![Segment {
            length: 0.2,
            precurvature: Vector3::zeros(),
        }];
        for i in 1..samples {
            segments.push(Segment {
                length: sigma(i) - sigma(i - 1),
                precurvature: u(i),
            });
        }
        Precurvature::Segments(segments)
    };
    Robot::new(vec![
        Tube::new(0.3, 0.0, 1.0, 0.77).with_precurvature(p),
        Tube::new(0.3, 5.0, 1.4, 1.1),
    ])
    .unwrap()
}

fn config(keyed: bool) -> Configuration {
    let r = if keyed {
        vec![1.0, 0.0]
    } else {
        vec![0.0, 2.8]
    };
    Configuration::with_base_rotation(vec![0.15, 0.1], r)
}

/// Median over interleaved rounds of time(b) / time(a).
fn ratio(a: (&Robot, &Configuration), b: (&Robot, &Configuration)) -> f64 {
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let mut time = |r: &Robot, c: &Configuration| {
        let t = Instant::now();
        for _ in 0..25 {
            black_box(solver.solve(r, c).unwrap());
        }
        t.elapsed().as_secs_f64()
    };
    let mut ratios: Vec<f64> = (0..201)
        .map(|_| {
            let ta = time(a.0, a.1);
            time(b.0, b.1) / ta
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios[ratios.len() / 2]
}

fn bench(c: &mut Criterion) {
    let (constant, segmented, keyed) = (constant_pair(), segmented_pair(), keyed_pair());
    let (plain, key) = (config(false), config(true));
    let (profile, segments) = (ramp(8, true), ramp(8, false));
    let ramp_config = Configuration::with_base_rotation(vec![0.3, 0.2], vec![0.0, 2.0]);
    println!(
        "segmented / constant pair (same breaks, general equations): {:.3}× (target ≤ 1.5×)",
        ratio((&constant, &plain), (&segmented, &plain))
    );
    println!(
        "keyed / constant pair (same breaks): {:.3}× (target ≤ 1.5×)",
        ratio((&constant, &key), (&keyed, &key))
    );
    println!(
        "profile of 9 samples (8 pieces) / 8 segments: {:.3}× (target ≤ 1×)",
        ratio((&segments, &ramp_config), (&profile, &ramp_config))
    );
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    for (name, robot, cfg) in [
        ("constant pair", &constant, &plain),
        ("segmented pair", &segmented, &plain),
        ("keyed pair", &keyed, &key),
        ("profile, 9 samples", &profile, &ramp_config),
        ("segments, 8", &segments, &ramp_config),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| black_box(solver.solve(black_box(robot), black_box(cfg)).unwrap()))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
