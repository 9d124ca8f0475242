use cannula::mechanics::friction::{FrictionOptions, FrictionSolver};
use cannula::model::Friction;
use cannula::{Configuration, Robot, Tube};

fn main() {
    let l = 0.1;
    let (k1, k2) = (0.5, 0.8);
    let g = k1 * k2 / (k1 + k2);
    let robot = Robot::new(vec![Tube::new(0.3, 10.0, 1.0, k1), Tube::new(0.3, 0.0, 2.0, k2)]).unwrap();
    let tau = 10.0;
    let alpha = tau * l * l / (2.0 * g);
    println!("alpha_f {alpha}");
    let mut fs = FrictionSolver::new(Friction::new(tau), FrictionOptions::default()).unwrap();
    let cfg = |r: f64| Configuration::with_base_rotation(vec![l, l], vec![0.0, r]);
    let a = 0.4;
    let mut inputs = vec![];
    let s = 0.01;
    let n1 = (a / s) as usize;
    for k in 1..=n1 { inputs.push(a * k as f64 / n1 as f64); }
    let n2 = (2.0 * a / s) as usize;
    for k in 1..=n2 { inputs.push(a - 2.0 * a * k as f64 / n2 as f64); }
    for k in 1..=n2 { inputs.push(-a + 2.0 * a * k as f64 / n2 as f64); }
    let mut prev_c = cfg(0.0);
    let mut prev = fs.solve(&robot, &prev_c).unwrap();
    let mut total_d = 0.0;
    let t0 = std::time::Instant::now();
    for (i, &r) in inputs.iter().enumerate() {
        let c = cfg(r);
        let sol = fs.solve_step(&robot, &c, &prev, &prev_c).unwrap();
        let tips = sol.tip_angles();
        let th = tips[1].unwrap() - tips[0].unwrap();
        if i >= n1 { total_d += sol.dissipation(); }
        if i % 5 == 0 || (i > n1 && i < n1 + 40) {
            println!("{i} r {r:.3} theta_L {th:.6} (r - th) {:.6} D {:.3e} it {} act {}", r - th, sol.dissipation(), sol.stats().iterations, sol.stats().integrations);
        }
        if i == 42 || i == 41 {
            let st = sol.friction_state().unwrap();
            for c in &st.contacts { print!("{}{:.2} ", match c.slip { cannula::mechanics::friction::Slip::Stick => "S", cannula::mechanics::friction::Slip::Forward => "F", _ => "B" }, c.torque / c.bound.max(1e-300)); }
            println!();
            for c in &st.contacts { print!("{:.1e} ", c.relative_slip); }
            println!();
        }
        prev = sol;
        prev_c = c;
    }
    println!("time {:?}", t0.elapsed());
    println!("cycle D {total_d} expected {}", 4.0 * tau * l * (a - 2.0 * alpha / 3.0));
}
