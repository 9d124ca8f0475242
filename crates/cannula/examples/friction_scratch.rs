use cannula::mechanics::friction::{FrictionOptions, FrictionSolver};
use cannula::model::Friction;
use cannula::{Configuration, Robot, Solver, SolverOptions, Tube};

fn main() {
    let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![tube.clone(), tube]).unwrap();
    let config = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 2.792526803190927]);
    let t = Solver::new(SolverOptions::default()).unwrap().solve(&robot, &config).unwrap();
    for (len, deg) in [(0.004, 4), (0.002, 4), (0.004, 6), (0.01, 8)] {
        let opts = FrictionOptions { grid_without_friction: true, max_element_length: len, degree: deg, ..Default::default() };
        let mut fs = FrictionSolver::new(Friction::default(), opts).unwrap();
        let t0 = std::time::Instant::now();
        let f = fs.solve(&robot, &config).unwrap();
        let dt = t0.elapsed();
        let dp = (f.tip_position() - t.tip_position()).norm();
        let da = (f.tip_angles()[1].unwrap() - t.tip_angles()[1].unwrap()).abs();
        let de = (f.elastic_energy() - t.elastic_energy()).abs();
        println!("len {len} deg {deg}: tip pos err {dp:.3e}, tip angle err {da:.3e}, energy err {de:.3e}, {:?}, stats {:?}", dt, f.stats());
    }
}
