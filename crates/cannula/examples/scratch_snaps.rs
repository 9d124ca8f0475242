// scratch (not committed): per-step twist changes of a deployment at several step counts
use cannula::ftl::run::run_deployment;
use cannula::io::load;
use cannula::{Equilibrium, SolverOptions};
use std::path::Path;

fn twist(sol: &impl Equilibrium) -> Vec<Option<f64>> {
    sol.tip_angles().iter().enumerate().map(|(i, t)| Some(t.as_ref()? - sol.psi(i, 0.0)?)).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let f = load(Path::new(&args[1])).unwrap();
    let mut d = f.deployment.clone().unwrap();
    let verbose = args.len() > 3;
    for steps in args[2].split(',').map(|s| s.parse::<usize>().unwrap()) {
        d.steps = steps;
        let t0 = std::time::Instant::now();
        let run = run_deployment(&f.robot, &d, &f.model, &SolverOptions::default()).unwrap();
        let dt = t0.elapsed().as_secs_f64();
        println!("steps={steps}: {} snaps at {:?}, refined {:?} ({dt:.3}s)", run.snaps.len(), run.snaps.iter().map(|s| (s.step, s.between[0], s.located_jump, s.resolved)).collect::<Vec<_>>(), run.refined_steps);
        if verbose {
            let mut prev: Option<Vec<Option<f64>>> = None;
            for (k, sol) in run.solutions.iter().enumerate() {
                let tw = twist(sol);
                let ch = prev.as_ref().map(|p| tw.iter().zip(p).filter_map(|(a, b)| Some(a.as_ref()? - b.as_ref()?)).map(|v| format!("{v:+.3}")).collect::<Vec<_>>().join(" ")).unwrap_or_default();
                let st = sol.stability();
                println!("  k={:4} t={:.4} det={:+.3e} measure={:.4} stable={} d_twist=[{}]", k + 1, run.times[k], sol.stats().jacobian_determinant.unwrap_or(f64::NAN), st.as_ref().map_or(f64::NAN, |s| s.measure), st.map_or(true, |s| s.stable), ch);
                prev = Some(tw);
            }
        }
    }
}
