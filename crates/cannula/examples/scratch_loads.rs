// scratch (not committed): scan tip force sizes
use cannula::mechanics::loaded::LoadedSolver;
use cannula::model::Loads;
use cannula::{Configuration, Robot, SolverOptions, Tube};
use nalgebra::Vector3;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map(String::as_str).unwrap_or("force");
    let dir: Vec<f64> = args.get(2).map(|s| s.split(',').map(|v| v.parse().unwrap()).collect()).unwrap_or(vec![0.0, 1.0, 0.0]);
    let dir = Vector3::new(dir[0], dir[1], dir[2]);
    let (l, ei) = (0.1, 1.0);
    let robot = Robot::new(vec![
        Tube::new(0.3, 12.0, ei, ei / 1.3),
        Tube::new(0.3, 12.0, ei, ei / 1.3),
    ])
    .unwrap();
    let config = Configuration::with_base_rotation(vec![l, l], vec![0.0, 2.792526803190927]);
    for k in -2..=12 {
        let a = 10f64.powf(k as f64 * 0.5);
        let mut loads = Loads::default();
        match kind {
            "force" => loads.tip_force = dir * a * 2.0 * ei / (l * l),
            "moment" => loads.tip_moment = dir * a * 2.0 * ei / l,
            _ => loads.distributed_force = dir * a * 2.0 * ei / (l * l * l),
        }
        let mut s = LoadedSolver::new(SolverOptions::default(), loads).unwrap();
        let t = Instant::now();
        let r = s.solve(&robot, &config);
        let dt = t.elapsed().as_secs_f64();
        match r {
            Ok(sol) => {
                let st = sol.stats();
                println!("a={a:9.3e} ok  {dt:8.3}s it={} int={} steps={} stages={} tip={:?}", st.iterations, st.integrations, st.steps, st.load_steps, cannula::Equilibrium::tip_position(&sol).as_slice());
            }
            Err(e) => println!("a={a:9.3e} ERR {dt:8.3}s {e}"),
        }
        if dt > 60.0 { break; }
    }
}
