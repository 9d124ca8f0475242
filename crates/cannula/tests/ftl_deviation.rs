//! The per-point deviation d_k(s) of `cannula::ftl::deviation_along` (eq. 14 along s): closed
//! forms for a circular tube turned at its base, zero for a tube that follows the leader, and
//! its agreement with the FTL error's profile and worst pair.

use cannula::ftl::ftl_error;
use cannula::ftl::{analyze, deviation_along, deviation_at, run_deployment};
use cannula::geometry::{sample_arc_length, DenseCurve};
use cannula::{Configuration, Deployment, Robot, SolverOptions, Tube, Waypoint};
use nalgebra::Vector3;

/// A circular arc of curvature κ and length L leaving the origin along z, bent towards the
/// direction of angle θ − π/2 in the xy-plane: the one-tube sign check of docs/json-output.md,
/// p(s) = (r sin θ, −r cos θ, sin(κs)/κ) with r = (1 − cos κs)/κ.
struct Arc {
    kappa: f64,
    theta: f64,
    len: f64,
}

impl DenseCurve for Arc {
    fn length(&self) -> f64 {
        self.len
    }
    fn position(&self, s: f64) -> Vector3<f64> {
        let r = radial(self.kappa, s);
        Vector3::new(
            r * self.theta.sin(),
            -r * self.theta.cos(),
            (self.kappa * s).sin() / self.kappa,
        )
    }
}

fn radial(kappa: f64, s: f64) -> f64 {
    (1.0 - (kappa * s).cos()) / kappa
}

/// The closed form of d_k(s) for arcs of equal length and curvature turned to `thetas`:
/// two arcs at angles θ_i and θ_k are 2 r(s) sin(|θ_k − θ_i|/2) apart at s.
fn turned_closed_form(kappa: f64, thetas: &[f64], k: usize, s: f64) -> f64 {
    thetas[..k]
        .iter()
        .map(|&t| 2.0 * radial(kappa, s) * ((thetas[k] - t).abs() / 2.0).sin())
        .fold(0.0, f64::max)
}

fn one_tube(kappa: f64) -> Robot {
    Robot::new(vec![Tube::new(0.3, kappa, 1.0, 1.0 / 1.3)]).unwrap()
}

fn deployment(from: (f64, f64), to: (f64, f64), steps: usize, samples: usize) -> Deployment {
    let wp = |t: f64, (e, r): (f64, f64)| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(vec![e], vec![r]),
    };
    Deployment {
        steps,
        samples,
        waypoints: vec![wp(0.0, from), wp(1.0, to)],
    }
}

#[test]
fn turned_arcs_match_the_closed_form() {
    // Not monotone, so the farthest earlier shape is not always the first.
    let thetas = [0.3, 1.1, 0.2, -0.9, 2.5, 2.4];
    let shapes: Vec<Arc> = thetas
        .iter()
        .map(|&theta| Arc {
            kappa: 12.0,
            theta,
            len: 0.1,
        })
        .collect();
    let points = 41;
    let d = deviation_along(&shapes, points);
    assert_eq!(d.len(), shapes.len());
    assert_eq!(
        d[0],
        vec![0.0; points],
        "the first shape has nothing before it"
    );
    for (k, dk) in d.iter().enumerate() {
        assert_eq!(dk.len(), points);
        for (m, &v) in dk.iter().enumerate() {
            let s = sample_arc_length(0.1, m, points);
            let want = turned_closed_form(12.0, &thetas, k, s);
            assert!((v - want).abs() <= 1e-16, "k = {k}, s = {s}: {v} vs {want}");
        }
    }
    // Equal lengths and points = samples: the arc lengths of every pair coincide, so the
    // profile of eq. 14 is the largest deviation along each shape, bit for bit.
    let times: Vec<f64> = (1..=shapes.len()).map(|k| k as f64).collect();
    let e = ftl_error(&shapes, &times, points);
    for (k, dk) in d.iter().enumerate() {
        assert_eq!(
            e.profile[k],
            dk.iter().copied().fold(0.0, f64::max),
            "k = {k}"
        );
    }
}

#[test]
fn a_tube_turned_at_its_base_matches_the_closed_form() {
    // One circular tube at 10 cm turned from 0 to 1.2 rad: every shape is the first one
    // turned about z, so d_k(s) = 2 r(s) sin((θ_k − θ_1)/2).
    let (steps, points) = (12, 25);
    let dep = deployment((0.1, 0.0), (0.1, 1.2), steps, 50);
    let run = run_deployment(
        &one_tube(12.0),
        &dep,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    let thetas: Vec<f64> = run.times.iter().map(|t| 1.2 * t).collect();
    let d = deviation_along(&run.solutions, points);
    let mut largest = 0.0f64;
    for (k, dk) in d.iter().enumerate() {
        for (m, &v) in dk.iter().enumerate() {
            let s = sample_arc_length(0.1, m, points);
            let want = turned_closed_form(12.0, &thetas, k, s);
            assert!((v - want).abs() <= 1e-9, "k = {k}, s = {s}: {v} vs {want}");
            largest = largest.max(v);
        }
    }
    // Not trivially small: the last shape's tip is turned 1.1 rad from the first's.
    assert!(largest > 0.01, "{largest}");
}

#[test]
fn a_tube_that_follows_the_leader_does_not_deviate() {
    // One circular tube extended at a fixed angle lays itself on its own arc.
    let (steps, points) = (20, 31);
    let dep = deployment((0.0, 0.4), (0.1, 0.4), steps, 50);
    let run = run_deployment(
        &one_tube(12.0),
        &dep,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    let d = deviation_along(&run.solutions, points);
    for (k, dk) in d.iter().enumerate() {
        let earlier = if k == 0 {
            0.0
        } else {
            run.solutions[k - 1].length()
        };
        for (m, &v) in dk.iter().enumerate() {
            let s = sample_arc_length(run.solutions[k].length(), m, points);
            assert!(v <= 1e-9, "k = {k}, s = {s}: {v}");
            if s > earlier {
                assert_eq!(v, 0.0, "k = {k}, s = {s}: nothing earlier reaches s");
            }
        }
    }
}

#[test]
fn the_worst_pair_is_at_least_the_error() {
    // The paper's pair at 160°, inserted together: d at the worst pair's later shape and arc
    // length is the largest over the earlier shapes, so at least E, which one of them reaches.
    let tube = Tube::new(0.3, 12.0, 1.0, 1.0 / 1.3);
    let robot = Robot::new(vec![tube.clone(), tube]).unwrap();
    let rot = vec![0.0, 160f64.to_radians()];
    let wp = |t: f64, e: f64| Waypoint {
        t,
        configuration: Configuration::with_base_rotation(vec![e, e], rot.clone()),
    };
    let dep = Deployment {
        steps: 30,
        samples: 100,
        waypoints: vec![wp(0.0, 0.0), wp(1.0, 0.1)],
    };
    let report = analyze(
        &robot,
        &dep,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap();
    let w = report.error.worst.unwrap();
    let shapes = &report.run.solutions;
    let at = deviation_at(shapes, w.k2, &[w.s])[0];
    assert!(report.error.value > 1e-3, "{}", report.error.value);
    assert!(at >= report.error.value * (1.0 - 1e-14), "{at} < E");
    let direct = (shapes[w.k2].position(w.s) - shapes[w.k1].position(w.s)).norm();
    assert!((direct - report.error.value).abs() <= 1e-15, "{direct}");
}

#[test]
fn zero_lengths_and_arc_lengths_out_of_range_give_zero() {
    let arc = |theta: f64, len: f64| Arc {
        kappa: 10.0,
        theta,
        len,
    };
    let shapes = [
        arc(0.0, 0.05),
        arc(1.0, 0.0),
        arc(2.0, 0.02),
        arc(3.0, 0.05),
    ];
    let d = deviation_along(&shapes, 11);
    assert_eq!(d[1], vec![0.0; 11], "a shape of zero length");
    // Shape 2 is compared with shape 0 only (shape 1 has zero length).
    let s = sample_arc_length(0.02, 7, 11);
    let close = |a: f64, b: f64| assert!((a - b).abs() <= 1e-16, "{a} vs {b}");
    close(d[2][7], turned_closed_form(10.0, &[0.0, 2.0], 1, s));
    // Past 2 cm only shape 0 reaches shape 3's points; below, shape 2 (1 rad away) and shape 0.
    let v = deviation_at(&shapes, 3, &[0.01, 0.03, -0.01, 0.06]);
    close(v[0], turned_closed_form(10.0, &[0.0, 2.0, 3.0], 2, 0.01));
    close(v[1], turned_closed_form(10.0, &[0.0, 3.0], 1, 0.03));
    assert_eq!(&v[2..], &[0.0, 0.0], "outside [0, L]");
}
