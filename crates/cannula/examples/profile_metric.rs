//! Runs a 200 × 1000 deployment once and evaluates its FTL error E (eq. 14) many times, for
//! profiling the metric apart from the solves (valgrind's callgrind counts instructions,
//! which do not depend on the machine's load; take the difference of two COUNTs):
//! `cargo run --release --example profile_metric -- [COUNT] [CASE] [brute]`, CASE one of
//! `together` (the paper pair extended together at 160°, `benches/optimize.rs`; `together:A`
//! at A degrees instead), `helical`
//! (helices of equal torsion deployed as Fig. 3's exact plan, `examples/helical-pair.toml`),
//! `coplanar` (coplanar circular tubes, the same plan), `optimised` (the optimised deployment
//! of `benches/optimize.rs`, found first). COUNT = 0 only runs the deployment.
//! With `brute`, the brute force is timed once too and the dense evaluations are counted.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use cannula::ftl::{ftl_error, ftl_error_brute_force, run_deployment};
use cannula::test_problems::{paper_pair, Counted};
use cannula::{Configuration, Deployment, Robot, SolverOptions, Tube, Waypoint};

fn waypoint(t: f64, e: [f64; 2], r: [f64; 2]) -> Waypoint {
    Waypoint {
        t,
        configuration: Configuration::with_base_rotation(e.to_vec(), r.to_vec()),
    }
}

fn case(name: &str) -> (Robot, Deployment) {
    let (steps, samples) = (200, 1000);
    let pair = |k2: f64, tau: f64| {
        Robot::new(vec![
            Tube::new(0.3, 10.0, 1.0, 1.0 / 1.3).with_torsion(tau),
            Tube::new(0.3, k2, 1.0, 1.0 / 1.3).with_torsion(tau),
        ])
        .expect("tubes")
    };
    let fig3 = vec![
        waypoint(0.0, [0.0, 0.0], [0.0, 0.0]),
        waypoint(0.5, [0.06, 0.06], [0.0, 0.0]),
        waypoint(1.0, [0.12, 0.06], [0.0, 0.0]),
    ];
    let (name, angle) = name.split_once(':').unwrap_or((name, "160"));
    match name {
        "together" => {
            let a = angle.parse::<f64>().expect("angle (degrees)").to_radians();
            let waypoints = vec![
                waypoint(0.0, [0.0, 0.0], [0.0, a]),
                waypoint(1.0, [0.1, 0.1], [0.0, a]),
            ];
            let d = Deployment {
                steps,
                samples,
                waypoints,
            };
            (paper_pair(12.0), d)
        }
        "helical" | "coplanar" => {
            let robot = if name == "helical" {
                pair(8.0, 5.0)
            } else {
                pair(8.0, 0.0)
            };
            let d = Deployment {
                steps,
                samples,
                waypoints: fig3,
            };
            (robot, d)
        }
        "optimised" => {
            // The optimised deployment of `benches/optimize.rs` (fast setting).
            use cannula::study::optimize::optimize;
            let a = 160f64.to_radians();
            let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, a]);
            let fast = cannula::test_problems::fast_optimize_settings();
            let robot = paper_pair(12.0);
            let r = optimize(
                &robot,
                &target,
                &fast,
                &cannula::Model::Torsion,
                &SolverOptions::default(),
            )
            .expect("optimize");
            let mut d = r.deployment.clone();
            (d.steps, d.samples) = (steps, samples);
            (robot, d)
        }
        other => {
            eprintln!("unknown case {other}");
            std::process::exit(2);
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20);
    let name = args.next().unwrap_or_else(|| "together".into());
    let brute = args.next().is_some_and(|a| a == "brute");
    let (robot, d) = case(&name);
    let start = Instant::now();
    let run = run_deployment(
        &robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .expect("deployment");
    let solve = start.elapsed();
    let st = steps_of(&run);
    println!(
        "rk steps: first {} last {} max {}",
        st[0],
        st[st.len() - 1],
        st.iter().max().unwrap()
    );
    let start = Instant::now();
    let mut e = 0.0;
    for _ in 0..n {
        e = ftl_error(&run.solutions, &run.times, d.samples).value;
    }
    let per = start.elapsed().as_secs_f64() / n.max(1) as f64;
    println!(
        "{name}: deployment {:.2} ms; metric {:.3} ms per evaluation; E = {e:.6e} m",
        solve.as_secs_f64() * 1e3,
        per * 1e3
    );
    if brute {
        let dense = AtomicUsize::new(0);
        let counted: Vec<Counted<cannula::ModelShape>> = run
            .solutions
            .iter()
            .map(|s| Counted {
                inner: s,
                dense: &dense,
            })
            .collect();
        let fast = ftl_error(&counted, &run.times, d.samples);
        let fast_dense = dense.swap(0, Ordering::Relaxed);
        let start = Instant::now();
        let slow = ftl_error_brute_force(&counted, &run.times, d.samples);
        let slow_time = start.elapsed();
        println!(
            "fast E = {:.6e} ({fast_dense} dense evaluations, {} of {} pairs), brute force E = \
             {:.6e} ({} dense evaluations, {:.1} ms)",
            fast.value,
            fast.pairs_evaluated,
            fast.pairs_total,
            slow.value,
            dense.load(Ordering::Relaxed),
            slow_time.as_secs_f64() * 1e3
        );
    }
}
/// Runge–Kutta steps (septic Hermite pieces) of each solution of the run.
fn steps_of(run: &cannula::ftl::DeploymentRun) -> Vec<usize> {
    run.solutions.iter().map(|s| s.stats().steps).collect()
}
