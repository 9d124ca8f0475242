//! The best-case follow-the-leader deployment of the paper's pair (κ = 12 1/m, 160°, 10 cm)
//! with the library's function, the same as `cannula optimize examples/paper-pair.toml`:
//!
//! ```text
//! cargo run --release -p cannula --example optimize_paper_pair [-- KNOTS BUDGET SEED]
//! ```
//!
//! Prints the progress every 500 evaluations, E against the all-together baseline, and the
//! waypoints at the knots.

use cannula::study::optimize::{optimize_with, OptimizeSettings};
use cannula::test_problems::paper_pair;
use cannula::{Configuration, SolverOptions};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let defaults = OptimizeSettings::default();
    let settings = OptimizeSettings {
        knots: arg(1, defaults.knots),
        budget: arg(2, defaults.budget),
        seed: arg(3, defaults.seed),
        ..defaults
    };
    let robot = paper_pair(12.0);
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let clock = Instant::now();
    let shown = AtomicUsize::new(0);
    let result = optimize_with(
        &robot,
        &target,
        None,
        &settings,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
        &|p| {
            if p.evaluations >= shown.load(Ordering::Relaxed) + 500 {
                shown.store(p.evaluations, Ordering::Relaxed);
                eprintln!(
                    "{:?}: {} evaluations, best E {:.4e} m, {:.1} s",
                    p.phase,
                    p.evaluations,
                    p.best,
                    clock.elapsed().as_secs_f64()
                );
            }
        },
    );
    let r = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "K = {}, budget {}, seed {}: E = {:.4e} m ({:?}); all together {:?} m, plan {:?} m; \
         {} evaluations ({} infeasible), {:.1} s",
        settings.knots,
        settings.budget,
        settings.seed,
        r.ftl_error,
        r.origin,
        r.baseline.together,
        r.baseline.plan,
        r.evaluations,
        r.infeasible,
        clock.elapsed().as_secs_f64()
    );
    println!(
        "coarse E {:.4e} m; the knots ({} waypoints in all):",
        r.coarse_error,
        r.deployment.waypoints.len()
    );
    let knots = &r.knot_times;
    for w in r
        .deployment
        .waypoints
        .iter()
        .filter(|w| knots.is_empty() || knots.contains(&w.t))
    {
        let c = &w.configuration;
        println!(
            "  t = {:.3}: extension {:?} m, rotation {:?} rad",
            w.t,
            c.extension,
            c.rotation.values()
        );
    }
}
