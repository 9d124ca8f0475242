//! From a measured tube to an input (docs/tube-from-shape.md): points sampled from the free shape of a
//! known precurvature, moved rigidly, with and without noise, are fitted back to a profile;
//! the profile's free shape must reproduce the points and its u* the known one.

use std::f64::consts::PI;

use cannula::model::{Precurvature, Profile, Segment};
use cannula::study::fit::{
    fit_profile, free_shape, precurvature_noise, shape_residual, FitError, FitOptions, FitWarning,
    ProfileFit, Smoothing,
};
use cannula::{Configuration, Robot, SolverOptions, Tube};
use nalgebra::{Rotation3, Vector3};

const LENGTH: f64 = 0.25;

/// The known profile: curvature growing towards the tip and bending out of one plane.
fn known(sigma: f64) -> Vector3<f64> {
    let x = sigma / LENGTH;
    Vector3::new(4.0 + 10.0 * x, 5.0 * (2.0 * PI * x).sin(), 0.0)
}

fn known_profile(f: impl Fn(f64) -> Vector3<f64>, samples: usize) -> Profile {
    let arc_length: Vec<f64> = (0..samples)
        .map(|k| cannula::geometry::sample_arc_length(LENGTH, k, samples))
        .collect();
    let precurvature = arc_length.iter().map(|&s| f(s)).collect();
    Profile {
        arc_length,
        precurvature,
    }
}

/// `n` points evenly spaced along the free shape of `precurvature`, moved by a rigid motion.
fn points_of(precurvature: Precurvature, n: usize) -> Vec<Vector3<f64>> {
    let tube = Tube::new(LENGTH, 0.0, 1.0, 0.8).with_precurvature(precurvature);
    let robot = Robot::new(vec![tube]).unwrap();
    let config = Configuration::with_base_rotation(vec![LENGTH], vec![0.3]);
    let sol = cannula::solve(&robot, &config, &SolverOptions::default()).unwrap();
    let r = Rotation3::from_euler_angles(0.7, -0.4, 2.1).into_inner();
    let c = Vector3::new(0.12, -0.05, 0.4);
    (0..n)
        .map(|i| r * sol.position(LENGTH * i as f64 / (n - 1) as f64) + c)
        .collect()
}

/// A seeded Gaussian sequence (xorshift64* and Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }

    fn add(&mut self, points: &mut [Vector3<f64>], sigma: f64) {
        for p in points {
            *p += Vector3::new(self.gaussian(), self.gaussian(), self.gaussian()) * sigma;
        }
    }
}

fn fit(points: &[Vector3<f64>], smoothing: Smoothing) -> ProfileFit {
    fit_profile(
        points,
        &FitOptions {
            length: LENGTH,
            smoothing,
        },
    )
    .unwrap()
}

/// The largest and RMS differences |[u_x, u_y]_fit − [u_x, u_y]_known| over the samples with
/// σ in [a, b], after the best constant turn of the fitted samples about z (the material x
/// axis is the fit's choice).
fn u_error(fit: &Profile, f: impl Fn(f64) -> Vector3<f64>, a: f64, b: f64) -> (f64, f64) {
    let pairs: Vec<(Vector3<f64>, Vector3<f64>)> = fit
        .arc_length
        .iter()
        .zip(&fit.precurvature)
        .filter(|(&s, _)| s >= a && s <= b)
        .map(|(&s, u)| (*u, f(s)))
        .collect();
    let (dot, cross) = pairs.iter().fold((0.0, 0.0), |(d, c), (u, k)| {
        (d + u.x * k.x + u.y * k.y, c + u.x * k.y - u.y * k.x)
    });
    let (s, c) = cross.atan2(dot).sin_cos();
    let errors: Vec<f64> = pairs
        .iter()
        .map(|(u, k)| {
            ((c * u.x - s * u.y - k.x).powi(2) + (s * u.x + c * u.y - k.y).powi(2)).sqrt()
        })
        .collect();
    let max = errors.iter().copied().fold(0.0, f64::max);
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    (max, rms)
}

#[test]
fn exact_points_give_back_the_profile_and_the_shape() {
    let n = 200;
    let points = points_of(Precurvature::Profile(known_profile(known, 801)), n);
    let f = fit(&points, Smoothing::Auto);
    assert!(f.automatic && f.warnings.is_empty());
    assert!(
        (f.measured_length - LENGTH).abs() < 1e-9,
        "Λ = {}",
        f.measured_length
    );
    assert!(f.residual.rms < 2e-7, "rms {:e}", f.residual.rms);
    assert!(f.residual.max < 1e-6, "max {:e}", f.residual.max);
    let (max, rms) = u_error(&f.profile, known, 0.1 * LENGTH, 0.9 * LENGTH);
    assert!(
        max < 1e-2 && rms < 3e-3,
        "u* off by {max:e} (rms {rms:e}) 1/m"
    );
    // u*_z = 0 throughout, and a valid profile of the tube's length.
    assert!(f.profile.precurvature.iter().all(|u| u.z == 0.0));
    assert!(Precurvature::Profile(f.profile.clone())
        .validate(LENGTH)
        .is_ok());
    // The alignment maps the points onto the free shape: the first point to its base.
    let shape = free_shape(&f.profile, LENGTH).unwrap();
    let first = f.residual.rotation * points[0] + f.residual.translation;
    assert!(first.norm() < 1e-6 && (first - shape.position(0.0)).norm() < 1e-6);
}

/// Points of the known profile with Gaussian noise `sigma` on every coordinate, and the
/// noise-free points.
fn noisy(n: usize, sigma: f64, seed: u64) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let truth = points_of(Precurvature::Profile(known_profile(known, 801)), n);
    let mut points = truth.clone();
    Noise(seed).add(&mut points, sigma);
    (points, truth)
}

#[test]
fn noise_shows_up_at_its_level_in_the_residual_and_is_estimated() {
    for (n, sigma, seed) in [(300, 5e-5, 0x5eed_0001), (100, 2e-4, 0x5eed_0003)] {
        let (points, _) = noisy(n, sigma, seed);
        let f = fit(&points, Smoothing::Auto);
        // The residuals are the noise across the curve (two of three coordinates), less
        // what the fit absorbs: E[RSS] = 2σ²(n − tr H).
        let expected = sigma * (2.0 * (1.0 - f.effective_parameters / n as f64)).sqrt();
        let ratio = f.residual.rms / expected;
        assert!(
            (0.85..1.15).contains(&ratio),
            "n {n}: rms = {ratio} × expected"
        );
        let estimate = f.noise / sigma;
        assert!((0.85..1.15).contains(&estimate), "n {n}: σ̂ = {estimate} σ");
        assert_eq!(f.passes, cannula::study::fit::MAX_PASSES);
    }
}

#[test]
fn the_fitted_shape_is_as_close_to_the_true_one_as_the_noise_allows() {
    // Eq. F8: the fitted curve's error across it has RMS σ √(5h/(9S)); the profile's free
    // shape keeps it (u*'s noise has no mean to build up along the tube).
    for (n, sigma, seed) in [(300, 5e-5, 0x5eed_0001), (1000, 2e-4, 0x5eed_0004)] {
        let (points, truth) = noisy(n, sigma, seed);
        let f = fit(&points, Smoothing::Auto);
        let predicted = sigma * (5.0 * LENGTH / n as f64 / (9.0 * f.smoothing)).sqrt();
        let r = shape_residual(&truth, &f.profile, LENGTH).unwrap();
        assert!(
            r.rms < 1.6 * predicted,
            "n {n}: {:e} vs eq. F8 {predicted:e}",
            r.rms
        );
        // The largest error is at an end, where the fit is held from one side only.
        assert!(r.max < 10.0 * predicted, "n {n}: max {:e}", r.max);
    }
}

#[test]
fn noise_in_u_star_is_as_eq_f7_predicts_and_smoothing_removes_it() {
    let (n, sigma) = (300, 5e-5);
    let (points, _) = noisy(n, sigma, 0x5eed_0001);
    let f = fit(&points, Smoothing::Auto);
    let s = f.smoothing;
    let predicted = precurvature_noise(sigma, LENGTH / n as f64, s);
    // The fit's own figure, from σ̂.
    let told = f.precurvature_noise.unwrap() / predicted;
    assert!((0.85..1.15).contains(&told), "told {told} × eq. F7");
    // The bias of the smoothing on the wave of u*_y, 5 (ωS)⁶ 1/m for ω = 2π/L.
    let bias = 5.0 * (2.0 * PI / LENGTH * s).powi(6);
    // Away from the ends (by more than 4 S here).
    let (a, b) = (0.1 * LENGTH, 0.9 * LENGTH);
    assert!(a > 4.0 * s);
    let (max, rms) = u_error(&f.profile, known, a, b);
    assert!(
        rms < 1.6 * predicted + bias,
        "S = {s:e}: u* rms error {rms:e}, eq. F7 {predicted:e} + bias {bias:e}"
    );
    // Largest of M samples of a two-component Gaussian error: below √(ln(1000 M)) × RMS
    // but with probability 1/1000.
    let m = f.profile.arc_length.len() as f64;
    assert!(
        max < bias + 1.6 * predicted * (1000.0 * m).ln().sqrt(),
        "u* max {max:e}"
    );
    // With less smoothing, more of the noise is differentiated twice: S/4 has 4^2.5 = 32
    // times the noise (eq. F7).
    let raw = fit(&points, Smoothing::Length(0.25 * s));
    let (_, raw_rms) = u_error(&raw.profile, known, a, b);
    assert!(
        raw_rms > 20.0 * rms,
        "unsmoothed rms {raw_rms:e} vs {rms:e}"
    );
    assert!(raw.residual.rms < f.residual.rms);
}

#[test]
fn a_given_smoothing_trades_fit_for_noise() {
    let mut points = points_of(Precurvature::Profile(known_profile(known, 801)), 300);
    Noise(0x5eed_0002).add(&mut points, 5e-5);
    let mut last_rms = 0.0;
    let mut last_count = usize::MAX;
    for s in [1e-3, 3e-3, 1e-2, 3e-2] {
        let f = fit(&points, Smoothing::Length(s));
        assert!(!f.automatic && f.smoothing == s);
        // A stronger smoothing fits the points less closely, with fewer samples.
        assert!(f.residual.rms >= last_rms, "S = {s}: {:e}", f.residual.rms);
        assert!(f.profile.arc_length.len() <= last_count);
        last_rms = f.residual.rms;
        last_count = f.profile.arc_length.len();
    }
}

#[test]
fn a_chain_of_arcs_is_fitted_away_from_its_breaks() {
    // Straight, an arc in one plane, then an arc in another: u* jumps at σ = 0.1 and 0.18.
    let segments = vec![
        Segment {
            length: 0.10,
            precurvature: Vector3::zeros(),
        },
        Segment {
            length: 0.08,
            precurvature: Vector3::new(15.0, 0.0, 0.0),
        },
        Segment {
            length: 0.07,
            precurvature: Vector3::new(0.0, 10.0, 0.0),
        },
    ];
    let exact = |s: f64| {
        if s < 0.10 {
            Vector3::zeros()
        } else if s < 0.18 {
            Vector3::new(15.0, 0.0, 0.0)
        } else {
            Vector3::new(0.0, 10.0, 0.0)
        }
    };
    let points = points_of(Precurvature::Segments(segments), 250);
    let f = fit(&points, Smoothing::Auto);
    assert!(f.residual.rms < 2e-5, "rms {:e}", f.residual.rms);
    // A jump of u* is spread over a few knot spacings; 1.5 cm from the breaks it is gone.
    for (a, b) in [(0.02, 0.085), (0.115, 0.165), (0.195, 0.235)] {
        let (max, _) = u_error(&f.profile, exact, a, b);
        assert!(max < 0.3, "σ in [{a}, {b}]: u* off by {max}");
    }
}

#[test]
fn the_profile_does_not_depend_on_the_points_frame() {
    let points = points_of(Precurvature::Profile(known_profile(known, 201)), 120);
    let r = Rotation3::from_euler_angles(-2.0, 1.0, 0.3).into_inner();
    let moved: Vec<Vector3<f64>> = points.iter().map(|p| r * p - Vector3::x()).collect();
    let (a, b) = (fit(&points, Smoothing::Auto), fit(&moved, Smoothing::Auto));
    assert_eq!(a.profile.arc_length, b.profile.arc_length);
    for (u, v) in a.profile.precurvature.iter().zip(&b.profile.precurvature) {
        assert!((u - v).norm() < 1e-6 * (1.0 + u.norm()), "{u:?} vs {v:?}");
    }
    // The material x axis is where the tube bends most: the largest sample has u*_y = 0.
    let big = a
        .profile
        .precurvature
        .iter()
        .max_by(|p, q| p.norm().total_cmp(&q.norm()))
        .unwrap();
    assert!(big.x > 0.0 && big.y.abs() < 1e-12 * big.x);
}

#[test]
fn a_straight_tube_and_a_circular_one() {
    let line: Vec<Vector3<f64>> = (0..20)
        .map(|i| Vector3::new(1.0, 2.0, 3.0) + Vector3::new(0.3, -0.4, 0.5) * i as f64 * 0.025)
        .collect();
    // The line is 0.25·|(0.3, −0.4, 0.5)|·(19/20)... taken at its own length.
    let length = (line[19] - line[0]).norm();
    let f = fit_profile(
        &line,
        &FitOptions {
            length,
            smoothing: Smoothing::Auto,
        },
    )
    .unwrap();
    assert!(f.profile.precurvature.iter().all(|u| u.norm() < 1e-6));
    assert!(f.residual.max < 1e-9);
    // A circular tube: u* = [κ, 0, 0] along it.
    let points = points_of(Precurvature::constant(LENGTH, 12.0, 0.0), 100);
    let f = fit(&points, Smoothing::Auto);
    for u in &f.profile.precurvature {
        assert!((u - Vector3::new(12.0, 0.0, 0.0)).norm() < 1e-3, "{u:?}");
    }
    assert!(f.residual.max < 1e-7);
}

#[test]
fn points_that_are_not_a_curve_are_refused_naming_the_point() {
    let good = points_of(Precurvature::constant(LENGTH, 8.0, 0.0), 30);
    let opts = FitOptions {
        length: LENGTH,
        smoothing: Smoothing::Auto,
    };
    let err = |p: &[Vector3<f64>], o: &FitOptions| fit_profile(p, o).unwrap_err();
    assert_eq!(err(&good[..3], &opts), FitError::TooFewPoints { count: 3 });
    let mut nan = good.clone();
    nan[6].y = f64::NAN;
    let e = err(&nan, &opts);
    assert_eq!(e.point(), Some(6));
    assert!(
        e.to_string()
            .starts_with("point 7: `y` must be a finite number"),
        "{e}"
    );
    let mut twice = good.clone();
    twice[10] = twice[9];
    let e = err(&twice, &opts);
    assert!(matches!(e, FitError::Repeated { point: 10, .. }), "{e}");
    assert!(e.to_string().contains("point 11 repeats point 10"), "{e}");
    let mut swapped = good.clone();
    swapped.swap(14, 15);
    let e = err(&swapped, &opts);
    assert!(matches!(e, FitError::TurnsBack { stride: 1, .. }), "{e}");
    assert!(e.point() == Some(14) || e.point() == Some(15), "{e}");
    let mut reversed = good.clone();
    reversed[8..20].reverse();
    let e = err(&reversed, &opts);
    assert!(matches!(e, FitError::TurnsBack { point: 7 | 8, .. }), "{e}");
    // … and so with noise heavier than the spacing, over a longer stride.
    let (mut heavy, _) = noisy(300, 2e-4, 0x5eed_0005);
    heavy[100..130].reverse();
    let e = err(&heavy, &opts);
    assert!(matches!(e, FitError::TurnsBack { stride: 2.., .. }), "{e}");
    // Points in millimetres for a tube in metres.
    let mm: Vec<Vector3<f64>> = good.iter().map(|p| p * 1e3).collect();
    let e = err(&mm, &opts);
    assert!(matches!(e, FitError::LengthMismatch { .. }), "{e}");
    assert!(e.to_string().contains("are the points in metres"), "{e}");
    for length in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let o = FitOptions { length, ..opts };
        assert!(matches!(err(&good, &o), FitError::Length { .. }));
    }
    for s in [-1e-3, f64::NAN] {
        let o = FitOptions {
            smoothing: Smoothing::Length(s),
            ..opts
        };
        assert!(matches!(err(&good, &o), FitError::Smoothing { .. }));
    }
    // 5 % short: fitted, with a warning.
    let f = fit_profile(
        &good,
        &FitOptions {
            length: LENGTH * 1.05,
            ..opts
        },
    )
    .unwrap();
    assert!(matches!(f.warnings[..], [FitWarning::Length { .. }]));
}

#[test]
fn heavy_noise_is_not_taken_for_points_out_of_order() {
    // Noise of a quarter of the spacing turns consecutive chords by more than 120° here and
    // there; the points are in order all the same, and they are fitted.
    let (points, _) = noisy(300, 2e-4, 0x5eed_0003);
    let spacing = LENGTH / 299.0;
    let turns = points
        .windows(3)
        .filter(|w| (w[1] - w[0]).angle(&(w[2] - w[1])) > 120f64.to_radians())
        .count();
    assert!(turns > 0 && 2e-4 > 0.2 * spacing);
    let f = fit(&points, Smoothing::Auto);
    assert!((0.85..1.15).contains(&(f.noise / 2e-4)));
}
