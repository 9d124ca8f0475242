// scratch (not committed): random two-tube robots whose cold solve is unstable; is a stable one there?
use cannula::analysis::stability::equilibrium_at_tip_angles;
use cannula::{Configuration, Robot, SolverOptions, Tube};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 { a + (b - a) * self.next() }
}

fn wrap(a: f64) -> f64 { let t = std::f64::consts::TAU; let mut x = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI; if x <= -std::f64::consts::PI { x += t; } x }

fn random_robot(rng: &mut Rng) -> (Robot, Configuration) {
    let mut tubes = Vec::new();
    let mut ext = Vec::new();
    let mut rot = Vec::new();
    for _ in 0..2 {
        let len = rng.range(0.1, 0.5);
        let ei = 10f64.powf(rng.range(-3.0, 0.0));
        let k = rng.range(0.0, 25.0);
        let frac = if rng.next() < 0.5 { 1.0 } else { rng.range(0.1, 1.0) };
        tubes.push(Tube::new(len, k, ei, ei / rng.range(1.2, 1.5)).with_curved_length(frac * len));
        ext.push(rng.range(0.3, 1.0) * len);
        rot.push(rng.range(-10.0, 10.0));
    }
    let robot = Robot::new(tubes).unwrap();
    let config = if rng.next() < 0.5 { Configuration::with_base_rotation(ext, rot) } else { Configuration::with_actuator_rotation(ext, rot) };
    (robot, config)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count: usize = args[1].parse().unwrap();
    let seed: u64 = args[2].parse().unwrap();
    let o = SolverOptions::default();
    let mut unstable = 0;
    for case in 0..count {
        let mut rng = Rng((seed * 1_000_003 + case as u64).wrapping_mul(0x9E3779B97F4A7C15) | 1);
        let (robot, config) = random_robot(&mut rng);
        let sol = match cannula::solve(&robot, &config, &o) { Ok(s) => s, Err(e) => { println!("case {case}: ERR {e}"); continue; } };
        if sol.stability().stable { continue; }
        unstable += 1;
        // dense scan of the relative tip angle: roots of the input residual of tube 2
        let target = config.rotation.values().to_vec();
        let m = 4000;
        let mut prev: Option<(f64, f64)> = None;
        let mut stable_roots = Vec::new();
        let mut roots = 0;
        let tip0 = 0.0;
        let resid = |th: f64| -> Option<(f64, bool, f64)> {
            let s = equilibrium_at_tip_angles(&robot, &config, &[tip0, th], &o).ok()?;
            let inp = s.input_rotations();
            let r = wrap((inp[1]? - inp[0]?) - (target[1] - target[0]));
            Some((r, s.stability().stable, s.elastic_energy()))
        };
        for i in 0..=m {
            let th = std::f64::consts::TAU * i as f64 / m as f64 - std::f64::consts::PI;
            let Some((r, _, _)) = resid(th) else { prev = None; continue };
            if let Some((pth, pr)) = prev {
                if pr * r <= 0.0 && (pr - r).abs() < 1.0 {
                    let (mut a, mut b, mut ra) = (pth, th, pr);
                    for _ in 0..60 { let c = 0.5 * (a + b); let rc = resid(c).unwrap().0; if ra * rc <= 0.0 { b = c; } else { a = c; ra = rc; } }
                    let (_, st, en) = resid(0.5 * (a + b)).unwrap();
                    roots += 1;
                    if st { stable_roots.push((0.5 * (a + b), en)); }
                }
            }
            prev = Some((th, r));
        }
        println!("case {case}: UNSTABLE (measure {:.3}, energy {:.4e}, restarts {}), roots {roots}, stable roots {:?} ; {:?} {:?}", sol.stability().measure, sol.elastic_energy(), sol.stats().restarts, stable_roots, config.extension, config.rotation);
    }
    println!("unstable {unstable} of {count}");
}
