//! A lower bound on the best-case E of the paper's pair (κ = 12 1/m, 160°, 10 cm) for
//! deployments that keep the tubes together: for each length L, the least distance D (eq. 14,
//! one pair) between a shape of length L and the prefix of the target shape, over the
//! relative base angle α₀ (golden section on [α − 0.6, α + 0.2] rad), with the mean base angle
//! at the target's. Any deployment through such a shape has E ≥ D(L) (E is a maximum over
//! pairs, the final shape is fixed, and for identical tubes together every shape is planar
//! in the plane of its mean angle, so turning that plane only adds distance); the largest
//! D(L) bounds every together deployment. Optionally with the inner (d > 0) or the outer
//! (d < 0) tube ahead by |d|:
//!
//! ```text
//! cargo run --release -p cannula --example optimize_floor [-- D1,D2,… [L1,L2,…]]
//! ```

use cannula::ftl::ftl_error;
use cannula::test_problems::paper_pair;
use cannula::{Configuration, Solution, Solver, SolverOptions};

fn list(i: usize, default: Vec<f64>) -> Vec<f64> {
    std::env::args()
        .nth(i)
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or(default)
}

fn main() {
    let robot = paper_pair(12.0);
    let target = 160f64.to_radians();
    let mean = target / 2.0;
    let mut solver = Solver::new(SolverOptions::default()).expect("default options");
    let last = solver
        .solve(
            &robot,
            &Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, target]),
        )
        .expect("the target solves");
    let offsets = list(1, vec![0.0]);
    let lengths = list(2, (1..=19).map(|l| 0.005 * l as f64).collect());
    for &d in &offsets {
        let mut floor = (0.0f64, 0.0);
        for &len in &lengths {
            let ext = if d >= 0.0 {
                vec![len, len - d]
            } else {
                vec![len + d, len]
            };
            let mut distance = |alpha: f64| -> f64 {
                let c = Configuration::with_base_rotation(
                    ext.clone(),
                    vec![mean - alpha / 2.0, mean + alpha / 2.0],
                );
                match solver.solve(&robot, &c) {
                    Ok(s) => {
                        let pair: [&Solution; 2] = [&s, &last];
                        ftl_error(&pair, &[0.0, 1.0], 1000).value
                    }
                    Err(_) => f64::INFINITY,
                }
            };
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut lo, mut hi) = (target - 0.6, target + 0.2);
            let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
            let (mut fa, mut fb) = (distance(a), distance(b));
            for _ in 0..40 {
                if fa < fb {
                    (hi, b, fb) = (b, a, fa);
                    a = hi - g * (hi - lo);
                    fa = distance(a);
                } else {
                    (lo, a, fa) = (a, b, fb);
                    b = lo + g * (hi - lo);
                    fb = distance(b);
                }
            }
            let (best, at) = if fa < fb { (fa, a) } else { (fb, b) };
            if best > floor.0 {
                floor = (best, len);
            }
            println!(
                "d = {:+.1} mm, L = {:5.1} mm: least D = {:.4e} m at α₀ = {:.2}°",
                d * 1e3,
                len * 1e3,
                best,
                at.to_degrees()
            );
        }
        println!(
            "d = {:+.1} mm: E ≥ {:.4e} m (at L = {:.1} mm)",
            d * 1e3,
            floor.0,
            floor.1 * 1e3
        );
    }
}
