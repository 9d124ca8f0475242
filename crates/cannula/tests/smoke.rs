use cannula::*;
#[test]
fn smoke() {
    let th = 0.7f64;
    let (k, l) = (12.0f64, 0.1f64);
    let robot = Robot::new(vec![Tube::new(0.3, k, 1.0, 0.77)]).unwrap();
    let c = Configuration::with_base_rotation(vec![l], vec![th]);
    let s = solve(&robot, &c, &SolverOptions::default()).unwrap();
    let tip = s.tip_position();
    let want = [(1.0 - (k * l).cos()) / k * th.sin(), -(1.0 - (k * l).cos()) / k * th.cos(), (k * l).sin() / k];
    println!("{tip:?} {want:?} {:?}", s.stats());
    for i in 0..3 { assert!((tip[i] - want[i]).abs() < 1e-12); }
    let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![tube.clone(), tube]).unwrap();
    let c = Configuration::with_base_rotation(vec![0.1, 0.1], vec![0.0, 160f64.to_radians()]);
    let s = solve(&robot, &c, &SolverOptions::default()).unwrap();
    println!("{:?} {:?} {:?}", s.tip_position(), s.stats(), s.base_twist());
    println!("psi2-psi1 at 0 {:?} at L {:?}", s.psi(1,0.0).unwrap()-s.psi(0,0.0).unwrap(), s.psi(1,0.1).unwrap()-s.psi(0,0.1).unwrap());
}
