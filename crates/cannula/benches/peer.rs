//! Why cannula has its own integrator: the same shooting method for the paper's pair (κ = 12,
//! 10 cm, 160°) built on a well-kept general-purpose crate — ode_solvers' adaptive DOP853, the
//! same Dormand–Prince scheme, at tolerances 1e-12 — with a finite-difference Newton
//! Jacobian, run in the same process. The peer solves only the torsion; cannula's solve also
//! integrates the backbone. `cargo bench -p cannula --bench peer`.

use cannula::test_problems::{paper_configuration, paper_pair};
use cannula::{Solver, SolverOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ode_solvers::{dop_shared::OutputType, Dop853, System, Vector4};

const KAPPA: f64 = 12.0;
const LENGTH: f64 = 0.1;
/// The peer's relative and absolute tolerance.
const TOL: f64 = 1e-12;

/// Eq. 7 for two equal tubes in σ = L − s (from the tip): y = (ψ₁, ψ₂, m₁, m₂).
struct Torsion {
    c: f64,
}

impl System<f64, Vector4<f64>> for Torsion {
    fn system(&self, _x: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        let s = (y[0] - y[1]).sin();
        dy[0] = -y[2];
        dy[1] = -y[3];
        dy[2] = -self.c * s;
        dy[3] = self.c * s;
    }
}

/// Base state for tip angles (0, x), and the right-hand-side evaluations it took.
fn shoot(x: f64) -> (Vector4<f64>, u32) {
    // c = E₁I₁κ₁·E₂I₂κ₂ / (GJ·EI), EI = 1 each, GJ = 1/1.3.
    let c = KAPPA * KAPPA / ((1.0 / 1.3) * 2.0);
    let y0 = Vector4::new(0.0, x, 0.0, 0.0);
    // Sparse output: the crate's dense output is not accurate enough at the end point.
    let mut stepper = Dop853::from_param(
        Torsion { c },
        0.0,
        LENGTH,
        LENGTH,
        y0,
        TOL,
        TOL,
        0.9,
        0.0,
        0.333,
        6.0,
        LENGTH,
        0.0,
        100_000,
        1000,
        OutputType::Sparse,
    );
    let stats = stepper.integrate().expect("integrates");
    (*stepper.y_out().last().unwrap(), stats.num_eval)
}

/// Newton with central differences on r(x) = ψ₂(0) − ψ₁(0) − Δ; returns the base twist m₁(0),
/// the Newton iterations and the right-hand-side evaluations.
fn peer_solve(delta: f64) -> (f64, usize, u32) {
    let mut evals = 0;
    let mut r = |x: f64| {
        let (y, n) = shoot(x);
        evals += n;
        (y[1] - y[0] - delta, y)
    };
    let mut x = delta;
    for it in 0..50 {
        let (res, y) = r(x);
        if res.abs() <= 1e-11 {
            return (y[2], it, evals);
        }
        let h = 1e-6;
        let d = (r(x + h).0 - r(x - h).0) / (2.0 * h);
        x -= res / d;
    }
    panic!("peer did not converge");
}

fn bench(c: &mut Criterion) {
    let delta = 160f64.to_radians();
    let (robot, config) = (paper_pair(KAPPA), paper_configuration(LENGTH, delta));
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let ours = solver.solve(&robot, &config).unwrap();
    let (peer_twist, peer_iterations, peer_evals) = peer_solve(delta);
    let our_twist = ours.base_twist()[0].unwrap();
    let st = ours.stats();
    println!(
        "base twist u₁z(0): cannula {our_twist:.12} ({} integrations, {} steps each on the fine grid), \
         peer {peer_twist:.12} ({peer_iterations} Newton iterations, {peer_evals} right-hand-side evaluations); \
         difference {:.1e}",
        st.integrations,
        st.steps,
        (our_twist - peer_twist).abs()
    );
    let mut g = c.benchmark_group("paper pair, 160°");
    g.bench_function("cannula: solve (torsion + backbone)", |b| {
        b.iter(|| black_box(solver.solve(black_box(&robot), black_box(&config)).unwrap()))
    });
    g.bench_function(
        "peer: ode_solvers DOP853 shooting, FD Newton (torsion only)",
        |b| b.iter(|| black_box(peer_solve(black_box(delta)))),
    );
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
