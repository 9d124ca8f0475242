use cannula::mechanics::friction::{hysteresis, FrictionOptions, FrictionSolver, HysteresisSpec};
use cannula::model::Friction;
use cannula::test_problems::{paper_configuration, paper_pair};

fn main() {
    let robot = paper_pair(12.0);
    let mut fs = FrictionSolver::new(Friction::new(0.4), FrictionOptions::default()).unwrap();
    let spec = HysteresisSpec { tube: 1, amplitude: 0.08, cycles: 1, step: 0.002 };
    let r = hysteresis(&mut fs, &robot, &paper_configuration(0.1, std::f64::consts::PI), &spec);
    println!("{:?}", r.map(|l| l.width));
}
