use cannula::study::optimize::{optimize_with, OptimizeSettings};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let knots: usize = args.get(1).map_or(3, |s| s.parse().unwrap());
    let budget: usize = args.get(2).map_or(3000, |s| s.parse().unwrap());
    let cs: usize = args.get(3).map_or(50, |s| s.parse().unwrap());
    let cm: usize = args.get(4).map_or(250, |s| s.parse().unwrap());
    let seed: u64 = args.get(5).map_or(0, |s| s.parse().unwrap());
    let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let r = Robot::new(vec![tube.clone(), tube]).unwrap();
    let target = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let s = OptimizeSettings { knots, budget, coarse_steps: cs, coarse_samples: cm, seed, ..Default::default() };
    let t0 = Instant::now();
    let last = std::sync::Mutex::new(0usize);
    let o = optimize_with(&r, &target, None, &s, &SolverOptions::default(), &|p| {
        let mut l = last.lock().unwrap();
        if p.evaluations >= *l + 500 { *l = p.evaluations; eprintln!("{:?} {} {:.4e} {:?}", p.phase, p.evaluations, p.best, t0.elapsed()); }
    }).unwrap();
    println!("K={knots} budget={budget} E={:.4e} coarse {:.4e} together {:?} plan {:?} evals {} infeasible {} origin {:?} time {:?}",
        o.ftl_error, o.coarse_error, o.baseline.together, o.baseline.plan, o.evaluations, o.infeasible, o.origin, t0.elapsed());
    for w in &o.deployment.waypoints { println!("  t={:.3} e={:?} r={:?}", w.t, w.configuration.extension, w.configuration.rotation.values()); }
}
