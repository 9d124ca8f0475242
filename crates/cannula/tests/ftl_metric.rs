//! The FTL error of eq. 14: the fast branch and bound (`ftl_error`) against the definition
//! (`ftl_error_brute_force`), closed forms, and real two-tube deployments.

use std::sync::atomic::{AtomicUsize, Ordering};

use cannula::ftl::metric::refinement_tolerance;
use cannula::ftl::{ftl_error, ftl_error_brute_force, ftl_error_within, run_deployment, FtlMetric};
use cannula::geometry::{sample_arc_length, DenseCurve, PolynomialPiece};
use cannula::test_problems::Counted;
use cannula::{Configuration, Deployment, Robot, Solution, Solver, SolverOptions, Tube, Waypoint};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

/// A helix (circular arc for τ = 0, straight line for κ = τ = 0) parametrised by arc length:
/// starts at the origin with tangent Q·e₃ and principal normal Q·e₁.
#[derive(Debug, Clone)]
struct Helix {
    kappa: f64,
    tau: f64,
    q: Rotation3<f64>,
    len: f64,
}

impl Helix {
    fn new(kappa: f64, tau: f64, roll: f64, pitch: f64, yaw: f64, len: f64) -> Self {
        Helix {
            kappa,
            tau,
            q: Rotation3::from_euler_angles(roll, pitch, yaw),
            len,
        }
    }
}

impl DenseCurve for Helix {
    fn length(&self) -> f64 {
        self.len
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        let (t0, n0, b0) = (Vector3::z(), Vector3::x(), Vector3::y());
        let w = (self.kappa * self.kappa + self.tau * self.tau).sqrt();
        let local = if w == 0.0 {
            t0 * s
        } else {
            // Rotation of the Frenet frame about the Darboux vector D = τT₀ + κB₀ at rate ω.
            let d = (t0 * self.tau + b0 * self.kappa) / w;
            let t_perp = t0 - d * (self.tau / w);
            d * (self.tau / w * s)
                + t_perp * ((w * s).sin() / w)
                + n0 * (self.kappa / w * (1.0 - (w * s).cos()) / w)
        };
        self.q * local
    }
}

fn times(n: usize) -> Vec<f64> {
    (1..=n).map(|k| k as f64 / n as f64).collect()
}

/// D(k1, k2) at arc length s, by the definition.
fn distance_at<C: DenseCurve>(shapes: &[C], k1: usize, k2: usize, s: f64) -> f64 {
    (shapes[k1].position(s) - shapes[k2].position(s)).norm()
}

/// `fast` is below `exact` by at most the refinement tolerance max(1e-12 m, 1e-9·E) of
/// `ftl_error` (it stops refining a pair whose bound is within that of the best value found;
/// every value it returns is an exact candidate, so never above), plus `round_off`.
fn within_tolerance(fast: f64, exact: f64, round_off: f64) -> bool {
    fast <= exact + round_off && exact - fast <= refinement_tolerance(exact) + round_off
}

/// Fast and brute force agree: E and every d(t_k) to the refinement tolerance of
/// `ftl_error` (bit for bit before it had one; the curves sample through `position`), the
/// same number of pairs, and the fast path's worst pair really reaches E.
fn check_same<C: DenseCurve>(shapes: &[C], samples: usize) -> (FtlMetric, FtlMetric) {
    let t = times(shapes.len());
    let fast = ftl_error(shapes, &t, samples);
    let brute = ftl_error_brute_force(shapes, &t, samples);
    assert!(
        within_tolerance(fast.value, brute.value, 0.0),
        "E: {} vs {}",
        fast.value,
        brute.value
    );
    assert_eq!(fast.profile.len(), brute.profile.len());
    for (f, b) in fast.profile.iter().zip(&brute.profile) {
        assert!(within_tolerance(*f, *b, 0.0), "profile: {f} vs {b}");
    }
    assert_eq!(fast.pairs_total, brute.pairs_total);
    assert_eq!(brute.pairs_evaluated, brute.pairs_total);
    assert!(fast.pairs_evaluated <= fast.pairs_total);
    assert_eq!(fast.worst.is_some(), brute.worst.is_some());
    if let Some(w) = fast.worst {
        assert!(w.k1 < w.k2);
        assert_eq!((w.t1, w.t2), (t[w.k1], t[w.k2]));
        assert_eq!(
            distance_at(shapes, w.k1, w.k2, w.s),
            fast.value,
            "worst pair reaches E"
        );
        let shorter = shapes[w.k1].length().min(shapes[w.k2].length());
        // Exactly one of the shorter one's sample arc lengths (L·m/(M − 1), which can round
        // an ulp past L at m = M − 1).
        assert!((0.0..=shorter * (1.0 + f64::EPSILON)).contains(&w.s));
        assert!((0..samples).any(|m| sample_arc_length(shorter, m, samples) == w.s));
        assert_eq!(fast.profile[w.k2], fast.value);
    }
    (fast, brute)
}

/// Lengths drawn from a small set, so that equal and zero lengths occur.
fn length_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        2 => prop::sample::select(vec![0.02, 0.05, 0.1]),
        6 => 0.001f64..0.12,
    ]
}

/// Independent random shapes.
fn random_shapes() -> impl Strategy<Value = Vec<Helix>> {
    prop::collection::vec(
        (
            0.0f64..30.0,
            -10.0f64..10.0,
            -0.5f64..0.5,
            -0.3f64..0.3,
            -3.2f64..3.2,
            length_strategy(),
        )
            .prop_map(|(k, t, r, p, y, l)| Helix::new(k, t, r, p, y, l)),
        1..16,
    )
}

/// Deployment-like families: parameters drift smoothly along the steps, lengths mostly grow
/// (with holds, retractions and zero lengths).
fn smooth_deployment() -> impl Strategy<Value = Vec<Helix>> {
    (
        2usize..26,
        (0.0f64..20.0, -8.0f64..8.0),
        (-5.0f64..5.0, -5.0f64..5.0, -0.5f64..0.5),
        prop::collection::vec(
            prop_oneof![4 => Just(1.0), 1 => Just(0.0), 1 => Just(-0.5)],
            26,
        ),
        0.02f64..0.15,
    )
        .prop_map(|(n, (k0, t0), (dk, dt, dy), growth, total)| {
            let mut len = 0.0f64;
            (0..n)
                .map(|k| {
                    let f = k as f64 / n as f64;
                    len = (len + growth[k] * total / n as f64).max(0.0);
                    Helix::new(
                        (k0 + dk * f).max(0.0),
                        t0 + dt * f,
                        0.0,
                        0.1 * f,
                        dy * f,
                        len,
                    )
                })
                .collect()
        })
}

/// A continuous piecewise polynomial curve (pieces of degree 7 in t = (s − s0)/(s1 − s0),
/// kinks at the breakpoints) that exposes its pieces, so that `ftl_error` bounds it with the
/// exact (polynomial) bounds; sampled through `position`, so fast and brute force agree bit
/// for bit.
#[derive(Debug, Clone)]
struct Piecewise {
    len: f64,
    pieces: Vec<PolynomialPiece>,
}

impl DenseCurve for Piecewise {
    fn length(&self) -> f64 {
        self.len
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        let i = self
            .pieces
            .partition_point(|p| p.s1 < s)
            .min(self.pieces.len() - 1);
        let p = &self.pieces[i];
        let t = (s - p.s0) / (p.s1 - p.s0);
        p.coef
            .iter()
            .rev()
            .fold(Vector3::zeros(), |acc, c| acc * t + c)
    }

    fn polynomial_pieces(&self, out: &mut Vec<PolynomialPiece>) -> bool {
        out.clear();
        out.extend_from_slice(&self.pieces);
        true
    }
}

/// Coefficients of continuous pieces on `breaks` from raw values: piece i starts where
/// piece i − 1 ends.
fn continuous(breaks: &[f64], raw: &[f64]) -> Vec<[Vector3<f64>; 8]> {
    let mut out: Vec<[Vector3<f64>; 8]> = Vec::new();
    for i in 0..breaks.len() - 1 {
        let mut c: [Vector3<f64>; 8] =
            std::array::from_fn(|k| Vector3::from_column_slice(&raw[24 * i + 3 * k..][..3]));
        if let Some(prev) = out.last() {
            c[0] = prev.iter().fold(Vector3::zeros(), |a, x| a + x);
        } else {
            c[0] = Vector3::zeros();
        }
        out.push(c);
    }
    out
}

/// Families of piecewise polynomial shapes p_k = base + ε·f_k·perturbation on common
/// breakpoints over [0, 0.12]: with ε = 0 they follow the leader exactly, with small ε
/// nearly (E from ~1e-12 m up).
fn piecewise_family() -> impl Strategy<Value = Vec<Piecewise>> {
    (
        prop::collection::vec(0.0f64..1.0, 0..5),
        prop::collection::vec(-0.03f64..0.03, 24 * 6),
        prop::collection::vec(-1.0f64..1.0, 24 * 6),
        prop::sample::select(vec![0.0, 1e-12, 1e-9, 1e-7, 1e-4]),
        prop::collection::vec((0.0f64..1.0, length_strategy()), 1..14),
    )
        .prop_map(|(cuts, base, pert, eps, shapes)| {
            let mut breaks: Vec<f64> = std::iter::once(0.0)
                .chain(cuts.iter().map(|f| 0.12 * f))
                .chain(std::iter::once(0.12))
                .collect();
            breaks.sort_by(f64::total_cmp);
            breaks.dedup();
            let (base, pert) = (continuous(&breaks, &base), continuous(&breaks, &pert));
            shapes
                .iter()
                .map(|&(f, len)| Piecewise {
                    len,
                    pieces: (0..breaks.len() - 1)
                        .map(|i| PolynomialPiece {
                            s0: breaks[i],
                            s1: breaks[i + 1],
                            coef: std::array::from_fn(|k| base[i][k] + pert[i][k] * (eps * f)),
                        })
                        .collect(),
                })
                .collect()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The exact bounds on polynomial pieces, on (nearly) exact and other families.
    #[test]
    fn fast_equals_brute_force_on_piecewise_polynomials(shapes in piecewise_family(), samples in 2usize..60) {
        check_same(&shapes, samples);
    }

    #[test]
    fn fast_equals_brute_force_on_random_shapes(shapes in random_shapes(), samples in 2usize..70) {
        check_same(&shapes, samples);
    }

    #[test]
    fn fast_equals_brute_force_on_smooth_deployments(shapes in smooth_deployment(), samples in 2usize..90) {
        check_same(&shapes, samples);
    }

    /// A coarser tolerance (the optimiser's search): every value within max(1e-12 m,
    /// relative·brute) below the brute force's, never above.
    #[test]
    fn coarser_tolerance_stays_within_it(shapes in smooth_deployment(), samples in 2usize..90, exponent in 2i32..9) {
        let relative = 10f64.powi(-exponent);
        let t = times(shapes.len());
        let coarse = ftl_error_within(&shapes, &t, samples, relative);
        let brute = ftl_error_brute_force(&shapes, &t, samples);
        let within = |f: f64, b: f64| f <= b && b - f <= 1e-12f64.max(relative * b);
        prop_assert!(within(coarse.value, brute.value), "{} vs {}", coarse.value, brute.value);
        for (f, b) in coarse.profile.iter().zip(&brute.profile) {
            prop_assert!(within(*f, *b), "{} vs {}", f, b);
        }
    }

    #[test]
    fn identical_shapes_give_zero(shape in random_shapes(), copies in 1usize..6, samples in 2usize..50) {
        let shapes: Vec<Helix> = (0..copies).map(|_| shape[0].clone()).collect();
        let (fast, _) = check_same(&shapes, samples);
        prop_assert_eq!(fast.value, 0.0);
    }
}

#[test]
fn single_and_zero_length_shapes() {
    let one = [Helix::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.1)];
    let (fast, _) = check_same(&one, 50);
    assert_eq!(
        (
            fast.value,
            fast.worst,
            fast.pairs_total,
            fast.profile.clone()
        ),
        (0.0, None, 0, vec![0.0])
    );

    let zeros: Vec<Helix> = (0..4)
        .map(|k| Helix::new(k as f64, 0.0, 0.0, 0.0, 0.0, 0.0))
        .collect();
    let (fast, _) = check_same(&zeros, 50);
    assert_eq!((fast.value, fast.worst, fast.pairs_total), (0.0, None, 0));

    // Zero-length shapes are skipped, not compared (they would give 0 anyway).
    let mixed = [
        Helix::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Helix::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.05),
        Helix::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Helix::new(12.0, 0.0, 0.0, 0.0, 0.0, 0.08),
    ];
    let (fast, _) = check_same(&mixed, 64);
    assert_eq!(fast.pairs_total, 1);
    let w = fast.worst.unwrap();
    assert_eq!((w.k1, w.k2), (1, 3));
    assert_eq!(fast.profile[0], 0.0);
    assert_eq!(fast.profile[2], 0.0);
    assert!(fast.value > 0.0);

    // Identical shapes: E = 0 exactly, reported at some pair.
    let same: Vec<Helix> = (0..5)
        .map(|_| Helix::new(12.0, 3.0, 0.1, 0.2, 0.3, 0.1))
        .collect();
    let (fast, _) = check_same(&same, 300);
    assert_eq!(fast.value, 0.0);
    assert!(fast.worst.is_some());
}

#[test]
fn references_and_trait_objects() {
    let shapes: Vec<Helix> = (1..=12)
        .map(|k| Helix::new(8.0 + k as f64, 1.0, 0.0, 0.0, 0.0, 0.01 * k as f64))
        .collect();
    let t = times(shapes.len());
    let by_value = ftl_error(&shapes, &t, 200);
    let refs: Vec<&Helix> = shapes.iter().collect();
    assert_eq!(ftl_error(&refs, &t, 200), by_value);
    let dyns: Vec<&dyn DenseCurve> = shapes.iter().map(|s| s as &dyn DenseCurve).collect();
    assert_eq!(ftl_error(&dyns, &t, 200), by_value);
    // Times are reported, not used.
    let t2: Vec<f64> = t.iter().map(|x| 10.0 * x).collect();
    let w = ftl_error(&shapes, &t2, 200).worst.unwrap();
    assert_eq!((w.t1, w.t2), (t2[w.k1], t2[w.k2]));
}

#[test]
fn prefixes_of_one_curve_follow_the_leader() {
    // Exact FTL: every shape is a prefix of the same helix.
    for (kappa, tau) in [(12.0, 0.0), (20.0, 15.0), (0.0, 0.0)] {
        let shapes: Vec<Helix> = (1..=40)
            .map(|k| Helix::new(kappa, tau, 0.3, -0.2, 1.0, 0.1 * k as f64 / 40.0))
            .collect();
        let (fast, _) = check_same(&shapes, 250);
        assert!(fast.value <= 1e-12, "E = {}", fast.value);
    }
}

#[test]
fn rotated_arcs_match_the_closed_form() {
    // One arc, in planes turned by φ_k about the base tangent: |p_a − p_b|(s) =
    // 2|sin(Δφ/2)|(1 − cos κs)/κ, increasing in s (κs < π), so largest at the shorter tip.
    let kappa = 12.0;
    let n = 50;
    let phi = |k: usize| 0.4 * (k as f64 / n as f64).powi(2);
    let len = |k: usize| 0.1 * (k + 1) as f64 / n as f64;
    let shapes: Vec<Helix> = (0..n)
        .map(|k| Helix::new(kappa, 0.0, 0.0, 0.0, phi(k), len(k)))
        .collect();
    let (fast, _) = check_same(&shapes, 400);
    let (mut want, mut at) = (0.0f64, (0, 0));
    for a in 0..n {
        for b in a + 1..n {
            let v = 2.0 * ((phi(b) - phi(a)) / 2.0).sin().abs() * (1.0 - (kappa * len(a)).cos())
                / kappa;
            if v > want {
                (want, at) = (v, (a, b));
            }
        }
    }
    assert!(
        (fast.value - want).abs() <= 1e-15,
        "{} vs {want}",
        fast.value
    );
    let w = fast.worst.unwrap();
    assert_eq!((w.k1, w.k2), at);
    assert!((w.s - len(at.0)).abs() <= 1e-15);
}

#[test]
fn coplanar_arcs_of_different_curvature_match_the_closed_form() {
    // Two arcs tangent at the origin in one plane: the points at arc length s are at chords
    // c_i = 2 sin(κ_i s/2)/κ_i from the origin, at angles κ_i s/2 from the common tangent, so
    // |p_1 − p_2|² = c_1² + c_2² − 2 c_1 c_2 cos((κ_1 − κ_2)s/2) (law of cosines).
    let curvature = |k: usize| 5.0 + 0.5 * k as f64;
    let len = |k: usize| 0.03 + 0.004 * k as f64;
    let n = 30;
    let samples = 257;
    let shapes: Vec<Helix> = (0..n)
        .map(|k| Helix::new(curvature(k), 0.0, 0.0, 0.0, 0.0, len(k)))
        .collect();
    let (fast, _) = check_same(&shapes, samples);
    let chord = |kappa: f64, s: f64| 2.0 * (kappa * s / 2.0).sin() / kappa;
    let mut want = 0.0f64;
    for a in 0..n {
        for b in a + 1..n {
            let (ka, kb) = (curvature(a), curvature(b));
            let shorter = len(a).min(len(b));
            for m in 0..samples {
                let s = sample_arc_length(shorter, m, samples);
                let (ca, cb) = (chord(ka, s), chord(kb, s));
                let d2 = ca * ca + cb * cb - 2.0 * ca * cb * ((ka - kb) * s / 2.0).cos();
                want = want.max(d2.max(0.0).sqrt());
            }
        }
    }
    assert!(want > 1e-3);
    assert!(
        (fast.value - want).abs() <= 1e-12 * want.max(1.0) + 1e-14,
        "{} vs {want}",
        fast.value
    );
}

/// The two-tube deployment of the paper's Sec. VII: equal tubes (κ = 12 /m), both extended
/// together to 10 cm, relative base rotation `angle`.
fn deployment(steps: usize, angle: f64) -> Vec<Solution> {
    let robot = cannula::test_problems::paper_pair(12.0);
    let mut solver = Solver::new(SolverOptions::default()).unwrap();
    let mut shapes: Vec<Solution> = Vec::with_capacity(steps);
    for k in 1..=steps {
        let e = 0.1 * k as f64 / steps as f64;
        let config = Configuration::with_base_rotation(vec![e, e], vec![0.0, angle]);
        let sol = match shapes.last() {
            Some(previous) => solver.solve_warm(&robot, &config, previous),
            None => solver.solve(&robot, &config),
        };
        shapes.push(sol.unwrap());
    }
    shapes
}

/// Fast against brute force on solver output: `Solution`'s sampler rounds its arc lengths
/// differently from `position`'s callers (by an ulp), so agreement is to round-off (1e-15 m)
/// on top of the refinement tolerance.
fn check_close(shapes: &[Solution], samples: usize) -> FtlMetric {
    let t = times(shapes.len());
    let fast = ftl_error(shapes, &t, samples);
    let brute = ftl_error_brute_force(shapes, &t, samples);
    assert!(
        within_tolerance(fast.value, brute.value, 1e-15),
        "{} vs {}",
        fast.value,
        brute.value
    );
    for (f, b) in fast.profile.iter().zip(&brute.profile) {
        assert!(within_tolerance(*f, *b, 1e-15), "{f} vs {b}");
    }
    assert_eq!(fast.pairs_total, brute.pairs_total);
    fast
}

#[test]
fn two_tube_deployment_at_160_degrees() {
    let shapes = deployment(20, 160f64.to_radians());
    let fast = check_close(&shapes, 100);
    let brute = ftl_error_brute_force(&shapes, &times(20), 100);
    assert!(fast.value > 1e-4, "E = {}", fast.value);
    let (w, wb) = (fast.worst.unwrap(), brute.worst.unwrap());
    assert_eq!((w.k1, w.k2, w.s), (wb.k1, wb.k2, wb.s));
    // The profile grows along the deployment, and E is its maximum.
    assert!(fast.profile.windows(2).all(|p| p[1] >= p[0]));
    assert_eq!(
        fast.profile.iter().fold(0.0f64, |m, &x| m.max(x)),
        fast.value
    );
}

#[test]
fn two_tube_deployment_in_plane_follows_the_leader() {
    // ψ₂ − ψ₁ = 0: one arc of κ = 12; π: the curvatures cancel, a straight line. Both exact FTL.
    for angle in [0.0, std::f64::consts::PI] {
        let shapes = deployment(20, angle);
        let fast = check_close(&shapes, 100);
        assert!(fast.value <= 1e-9, "angle {angle}: E = {}", fast.value);
    }
}

#[test]
fn fast_path_needs_few_dense_evaluations() {
    let shapes = deployment(60, 160f64.to_radians());
    let samples = 400;
    let dense = AtomicUsize::new(0);
    let counted = Counted::all(&shapes, &dense);
    let t = times(60);
    let fast = ftl_error(&counted, &t, samples);
    let fast_dense = dense.swap(0, Ordering::Relaxed);
    let brute = ftl_error_brute_force(&counted, &t, samples);
    let brute_dense = dense.load(Ordering::Relaxed);
    assert_eq!(brute_dense, 60 * 59 / 2 * samples);
    assert!(within_tolerance(fast.value, brute.value, 1e-15));
    // Only the first few, nearly straight steps (d ~ 1e-10 m, within the bounds' slack) need
    // many; every later step a handful.
    assert!(
        fast_dense * 20 < brute_dense,
        "{fast_dense} of {brute_dense} dense evaluations"
    );
    assert!(
        fast.pairs_evaluated * 4 < fast.pairs_total,
        "{} of {} pairs",
        fast.pairs_evaluated,
        fast.pairs_total
    );
}

/// A deployment of `robot` through (t, extensions) waypoints, rotations held at 0.
fn planned(
    robot: &Robot,
    steps: usize,
    samples: usize,
    points: &[(f64, [f64; 2])],
) -> Vec<Solution> {
    let d = Deployment {
        steps,
        samples,
        waypoints: points
            .iter()
            .map(|&(t, e)| Waypoint {
                t,
                configuration: Configuration::with_base_rotation(e.to_vec(), vec![0.0, 0.0]),
            })
            .collect(),
    };
    run_deployment(
        robot,
        &d,
        &cannula::Model::Torsion,
        &SolverOptions::default(),
    )
    .unwrap()
    .solutions
    .iter()
    .map(|s| s.as_torsion().unwrap().clone())
    .collect()
}

/// Fast against brute force on `shapes`, counting dense evaluations: (fast, brute force,
/// fast's dense evaluations, brute force's).
fn counted_pair(shapes: &[Solution], samples: usize) -> (FtlMetric, FtlMetric, usize, usize) {
    let dense = AtomicUsize::new(0);
    let counted = Counted::all(shapes, &dense);
    let t = times(shapes.len());
    let fast = ftl_error(&counted, &t, samples);
    let fast_dense = dense.swap(0, Ordering::Relaxed);
    let brute = ftl_error_brute_force(&counted, &t, samples);
    let brute_dense = dense.load(Ordering::Relaxed);
    assert!(
        within_tolerance(fast.value, brute.value, 1e-15),
        "{} vs {}",
        fast.value,
        brute.value
    );
    for (f, b) in fast.profile.iter().zip(&brute.profile) {
        assert!(within_tolerance(*f, *b, 1e-15), "{f} vs {b}");
    }
    (fast, brute, fast_dense, brute_dense)
}

/// The fast path used fewer than 1/`dense_ratio` of brute force's dense evaluations
/// (`dense` = (fast's, brute force's)) and evaluated fewer than 1/`pair_ratio` of the pairs.
fn assert_pruned(
    label: &str,
    fast: &FtlMetric,
    dense: (usize, usize),
    dense_ratio: usize,
    pair_ratio: usize,
) {
    let (fast_dense, brute_dense) = dense;
    assert!(
        fast_dense * dense_ratio < brute_dense,
        "{label}: {fast_dense} of {brute_dense} dense evaluations"
    );
    assert!(
        fast.pairs_evaluated * pair_ratio < fast.pairs_total,
        "{label}: {} of {} pairs",
        fast.pairs_evaluated,
        fast.pairs_total
    );
}

#[test]
fn exact_deployments_need_few_dense_evaluations() {
    // Fig. 3's plan (both tubes to 6 cm, then the inner to 12 cm) for helices of equal
    // torsion (examples/helical-pair.toml) and coplanar circular tubes: E is round-off.
    let (steps, samples) = (60, 300);
    for tau in [5.0, 0.0] {
        let tube = |k: f64| Tube::new(0.3, k, 1.0, 1.0 / 1.3).with_torsion(tau);
        let robot = Robot::new(vec![tube(10.0), tube(8.0)]).unwrap();
        let plan = [(0.0, [0.0, 0.0]), (0.5, [0.06, 0.06]), (1.0, [0.12, 0.06])];
        let shapes = planned(&robot, steps, samples, &plan);
        let (fast, brute, fast_dense, brute_dense) = counted_pair(&shapes, samples);
        assert!(brute.value < 1e-12, "τ {tau}: E = {}", brute.value);
        assert_eq!(brute_dense, steps * (steps - 1) / 2 * samples);
        // Before the exact bounds every candidate was evaluated (E below the lens radii).
        assert_pruned(
            &format!("τ {tau}"),
            &fast,
            (fast_dense, brute_dense),
            1000,
            20,
        );
    }
}

#[test]
fn nearly_exact_deployments_need_few_dense_evaluations() {
    // The paper's pair extended together at small relative angles: E from ~1e-9 to ~1e-6 m,
    // around the sample bounds' interpolation slack (~1e-7 m).
    let (steps, samples) = (60, 300);
    for degrees in [0.1, 0.3, 1.0, 3.0] {
        let shapes = deployment(steps, f64::to_radians(degrees));
        let (fast, brute, fast_dense, brute_dense) = counted_pair(&shapes, samples);
        assert!(
            (1e-10..1e-5).contains(&brute.value),
            "{degrees}°: E = {}",
            brute.value
        );
        assert_pruned(
            &format!("{degrees}°"),
            &fast,
            (fast_dense, brute_dense),
            100,
            4,
        );
    }
}

#[test]
fn solution_pieces_are_its_positions() {
    // The septic Hermite pieces `Solution` exposes cover [0, L] without gap and evaluate to
    // `position` (to rounding) everywhere on them.
    for shape in deployment(5, 160f64.to_radians()) {
        let mut pieces = Vec::new();
        assert!(shape.polynomial_pieces(&mut pieces));
        assert_eq!(pieces[0].s0, 0.0);
        assert!(pieces.last().unwrap().s1 >= shape.length());
        assert!(pieces
            .windows(2)
            .all(|w| w[0].s1 == w[1].s0 && w[0].s0 < w[0].s1));
        for p in &pieces {
            for i in 0..=50 {
                let t = i as f64 / 50.0;
                let s = p.s0 + t * (p.s1 - p.s0);
                let poly = p.coef.iter().rev().fold(Vector3::zeros(), |a, c| a * t + c);
                let d = (poly - shape.position(s)).norm();
                assert!(d < 1e-16, "s = {s}: {d}");
            }
        }
    }
}
