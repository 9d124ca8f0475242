use cannula::mechanics::friction::{FrictionOptions, FrictionSolver};
use cannula::model::Friction;
use cannula::test_problems::{paper_configuration, paper_pair};

fn main() {
    let robot = paper_pair(12.0);
    let base = paper_configuration(0.1, 160f64.to_radians());
    let mut fs = FrictionSolver::new(Friction::new(2.0), FrictionOptions::default()).unwrap();
    let mode = std::env::args().nth(1).unwrap_or_default();
    let t = std::time::Instant::now();
    if mode == "band" {
        for _ in 0..200 {
            let b = fs.band(&robot, &base).unwrap();
            if t.elapsed().as_secs() > 100 {
                println!("{:?}", b.low.stats());
            }
        }
        let b = fs.band(&robot, &base).unwrap();
        println!("{:?}\n{:?}", b.low.stats(), b.high.stats());
    } else {
        let a = 160f64.to_radians();
        let cfg = |r: f64| cannula::Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, r]);
        let mut c = cfg(a);
        let mut s = fs.solve(&robot, &c).unwrap();
        for k in 1..=20 {
            let n = cfg(a + 0.01 * k as f64);
            s = fs.solve_step(&robot, &n, &s, &c).unwrap();
            c = n;
        }
        let down = cfg(if mode == "up" { a + 0.21 } else { a + 0.19 });
        let t = std::time::Instant::now();
        for _ in 0..100 {
            let x = fs.solve_step(&robot, &down, &s, &c).unwrap();
            if t.elapsed().as_secs() > 100 {
                println!("{:?}", x.stats());
            }
        }
        println!(
            "{:?}",
            fs.solve_step(&robot, &down, &s, &c).unwrap().stats()
        );
    }
    println!("{:?}", t.elapsed());
}
