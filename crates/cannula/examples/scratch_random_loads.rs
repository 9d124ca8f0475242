// scratch (not committed): random robots under random loads of a given bending number
use cannula::mechanics::loaded::LoadedSolver;
use cannula::model::{Loads, PointForce};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use nalgebra::Vector3;
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 { a + (b - a) * self.next() }
    fn unit(&mut self) -> Vector3<f64> {
        let v = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
        v / v.norm().max(1e-9)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count: usize = args.get(1).map_or(200, |s| s.parse().unwrap());
    let seed: u64 = args.get(2).map_or(1, |s| s.parse().unwrap());
    let (lo, hi): (f64, f64) = (args.get(3).map_or(-2.0, |s| s.parse().unwrap()), args.get(4).map_or(3.0, |s| s.parse().unwrap()));
    let mut rng = Rng(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    for case in 0..count {
        let n = 1 + (rng.next() * 3.0) as usize;
        let mut tubes = Vec::new();
        let mut ext = Vec::new();
        let mut rot = Vec::new();
        for i in 0..n {
            let len = rng.range(0.1, 0.5) * (1.0 - 0.2 * i as f64);
            let ei = 10f64.powf(rng.range(-4.0, 0.3));
            let k = rng.range(0.0, 25.0);
            let cl = rng.range(0.2, 1.0) * len;
            tubes.push(Tube::new(len, k, ei, ei / rng.range(1.25, 1.45)).with_curved_length(cl));
            ext.push(rng.range(0.0, 1.0) * len);
            rot.push(rng.range(-3.14, 3.14));
        }
        let robot = Robot::new(tubes).unwrap();
        let config = Configuration::with_base_rotation(ext.clone(), rot);
        let l = config.robot_length();
        let kind = (rng.next() * 5.0) as usize;
        let mut loads = Loads::default();
        match kind {
            0 => loads.tip_force = rng.unit(),
            1 => loads.tip_moment = rng.unit(),
            2 => loads.distributed_force = rng.unit(),
            3 => loads.point_forces.push(PointForce { s: rng.range(0.2, 1.0) * l, force: rng.unit() }),
            _ => { loads.tip_force = rng.unit(); loads.tip_moment = rng.unit() * 0.3 * l; loads.distributed_force = rng.unit() * 0.5 / l; }
        }
        let theta: f64 = loads.bending_numbers(&robot, &config.extension).iter().map(|v| v.1).sum();
        let target = 10f64.powf(rng.range(lo, hi));
        let f = target / theta;
        loads.tip_force *= f; loads.tip_moment *= f; loads.distributed_force *= f;
        for p in &mut loads.point_forces { p.force *= f; }
        let theta: f64 = loads.bending_numbers(&robot, &config.extension).iter().map(|v| v.1).sum();
        let mut s = LoadedSolver::new(SolverOptions::default(), loads).unwrap();
        let t = Instant::now();
        let r = s.solve(&robot, &config);
        let dt = t.elapsed().as_secs_f64();
        match r {
            Ok(sol) => {
                let st = sol.stats();
                let stable = sol.stability().stable;
                println!("case {case} n={n} kind={kind} theta={theta:.3e} OK t={dt:.4} it={} int={} steps={} stages={} stable={stable}", st.iterations, st.integrations, st.steps, st.load_steps);
            }
            Err(e) => println!("case {case} n={n} kind={kind} theta={theta:.3e} ERR t={dt:.4} {e}"),
        }
    }
}
