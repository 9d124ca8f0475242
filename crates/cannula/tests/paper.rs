//! The quick version of the paper's study (Fig. 3–5) has the shape the paper describes:
//! E ≈ 0 at 0° and 180° and for the Fig. 3 cases, E growing with curvature and with insertion
//! length, λ = 1.872 for κ = 12 1/m.

use std::sync::OnceLock;

use cannula::study::paper::{
    self, Claim, Evidence, Finding, Settings, Study, Verdict, QUARTER_PI_SQUARED, ZERO_ERROR,
};

fn study() -> &'static Study {
    static STUDY: OnceLock<Study> = OnceLock::new();
    STUDY.get_or_init(|| paper::run(&Settings::quick(), &|_, _| {}).expect("the quick study runs"))
}

#[test]
fn zero_at_0_and_180_degrees() {
    let s = study();
    assert_eq!(s.fig4.len(), 3);
    for series in &s.fig4 {
        for a in [0.0, 180.0] {
            let e = series.at(a).unwrap();
            assert!(e <= ZERO_ERROR, "κ = {}: E({a}°) = {e:e}", series.curvature);
        }
        for a in [90.0, 160.0] {
            assert!(series.at(a).unwrap() > 1e-6, "κ = {}", series.curvature);
        }
    }
}

#[test]
fn larger_curvature_larger_error() {
    let s = study();
    for a in [90.0, 160.0] {
        let e: Vec<f64> = [4.0, 8.0, 12.0]
            .iter()
            .map(|&k| s.fig4_series(k).unwrap().at(a).unwrap())
            .collect();
        assert!(e[0] < e[1] && e[1] < e[2], "at {a}°: {e:?}");
    }
    // The paper's order of magnitude: a few mm at the high end.
    let e = s.fig4_series(12.0).unwrap().at(160.0).unwrap();
    assert!((1e-3..5e-3).contains(&e), "E(160°, κ = 12) = {e}");
}

#[test]
fn error_grows_with_length_from_zero() {
    let s = study();
    for series in &s.fig5 {
        let first = series.points.first().unwrap();
        assert_eq!(first.x, 0.0);
        assert_eq!(first.ftl_error, 0.0, "κ = {}", series.curvature);
        for w in series.points.windows(2) {
            assert!(
                w[1].ftl_error > w[0].ftl_error,
                "κ = {}: E({}) = {} then E({}) = {}",
                series.curvature,
                w[0].x,
                w[0].ftl_error,
                w[1].x,
                w[1].ftl_error
            );
        }
        // The deployment to 10 cm is the Fig. 4 point at 160°.
        let fig4 = s.fig4_series(series.curvature).unwrap();
        assert_eq!(
            series.points.last().unwrap().ftl_error,
            fig4.at(160.0).unwrap()
        );
    }
}

#[test]
fn fig3_cases_follow_the_leader() {
    let s = study();
    assert_eq!(s.fig3.len(), 4);
    for r in &s.fig3 {
        assert!(
            r.ftl_error <= ZERO_ERROR,
            "{}: E = {:e}",
            r.case.key,
            r.ftl_error
        );
        assert!(r.exact.possible, "{}: {}", r.case.key, r.exact.reason);
        // 12 cm long; the tip is the last sample.
        assert!((r.s.last().unwrap() - paper::FIG3_LENGTH).abs() < 1e-12);
        assert_eq!(r.overlap, paper::FIG3_OVERLAP);
    }
    // Opposed circular: the overlapped part is straight (the curvatures cancel).
    let opposed = s
        .fig3
        .iter()
        .find(|r| r.case.key == "circular-opposed")
        .unwrap();
    for (si, p) in opposed.s.iter().zip(&opposed.position) {
        if *si <= paper::FIG3_OVERLAP {
            assert!(p.x.hypot(p.y) < 1e-9, "s = {si}: {p:?}");
        }
    }
}

#[test]
fn lambda_of_the_paper() {
    let s = study();
    let l = s.fig4_series(12.0).unwrap().lambda;
    assert!((l - 1.872).abs() <= 5e-4, "λ = {l}");
    for series in &s.fig4 {
        let expect = cannula::Robot::new(vec![paper::tube(series.curvature); 2])
            .unwrap()
            .bifurcation_parameter(0.1)
            .unwrap();
        assert_eq!(series.lambda, expect);
    }
}

fn finding(claim: Claim) -> Finding {
    study()
        .findings()
        .into_iter()
        .find(|f| f.claim() == claim)
        .unwrap_or_else(|| panic!("no finding {claim:?}"))
}

#[test]
fn findings_read_the_data() {
    let s = study();
    assert_eq!(s.findings().len(), 9);
    for claim in [
        Claim::Fig3Exact,
        Claim::ZeroAtMultiplesOfPi,
        Claim::GrowsWithCurvature,
        Claim::GrowsWithLength,
        Claim::LambdaOfPaper,
        Claim::NoBifurcation,
        Claim::BifurcationAtQuarterPiSquared,
        Claim::FewMillimetres,
    ] {
        assert_eq!(finding(claim).verdict, Verdict::Holds, "{claim:?}");
    }
    // κ = 4 peaks at 90° in the quick angles, far from 180°: the data contradict the claim
    // that E grows until close to 180° for every curvature.
    let f = finding(Claim::RisesUntilNear180);
    assert_eq!(f.verdict, Verdict::Partly);
    let Evidence::RisesUntilNear180 { peaks } = f.evidence else {
        panic!("{f:?}")
    };
    assert_eq!(peaks.len(), 3);
    for p in &peaks {
        let series = s.fig4_series(p.curvature).unwrap();
        assert_eq!(p.ftl_error, series.peak().unwrap().ftl_error);
        assert_eq!(p.angle_deg, series.peak().unwrap().x);
        assert!(p.rising, "κ = {}", p.curvature);
    }
    assert_eq!(peaks[0].angle_deg, 90.0);
    assert!(!peaks[0].close_to_180() && peaks[2].close_to_180());
}

/// The S-curves' finding carries the numbers of the traced curves.
#[test]
fn scurve_finding_reads_the_curves() {
    let s = study();
    let Evidence::BifurcationAtQuarterPiSquared { curves } =
        finding(Claim::BifurcationAtQuarterPiSquared).evidence
    else {
        panic!()
    };
    assert_eq!(curves.len(), s.scurves.len());
    for (c, r) in curves.iter().zip(&s.scurves) {
        assert_eq!((c.lambda, c.folds), (r.lambda, r.branches.folds.len()));
        let unstable = r.branches.points.iter().filter(|p| !p.stable).count();
        assert_eq!((c.points, c.unstable), (r.branches.points.len(), unstable));
    }
    assert!(curves[0].lambda < QUARTER_PI_SQUARED && curves[0].folds == 0);
    assert!(curves[1].lambda > QUARTER_PI_SQUARED && curves[1].folds == 2);
    assert!(curves[1].largest_tip_jump > 0.0);
}

#[test]
fn findings_carry_the_numbers_of_the_series() {
    let s = study();
    let Evidence::Fig3Exact {
        cases,
        exact,
        largest_error,
    } = finding(Claim::Fig3Exact).evidence
    else {
        panic!()
    };
    assert_eq!((cases, exact), (4, 4));
    let worst = s.fig3.iter().map(|r| r.ftl_error).fold(0.0, f64::max);
    assert_eq!(largest_error, worst);

    let Evidence::GrowsWithCurvature {
        angles,
        failing,
        example_angle,
        example,
    } = finding(Claim::GrowsWithCurvature).evidence
    else {
        panic!()
    };
    // 90° and 160° lie strictly between 0° and 180°.
    assert_eq!((angles, failing.len(), example_angle), (2, 0, 160.0));
    let ks: Vec<f64> = example.iter().map(|v| v.curvature).collect();
    assert_eq!(ks, [4.0, 8.0, 12.0]);
    for v in &example {
        assert_eq!(
            Some(v.ftl_error),
            s.fig4_series(v.curvature).unwrap().at(160.0)
        );
    }

    let Evidence::FewMillimetres {
        largest,
        angle_deg,
        least_curved,
    } = finding(Claim::FewMillimetres).evidence
    else {
        panic!()
    };
    assert_eq!((largest.curvature, angle_deg), (12.0, 160.0));
    assert_eq!(
        Some(largest.ftl_error),
        s.fig4_series(12.0).unwrap().at(160.0)
    );
    let low = least_curved.unwrap();
    assert_eq!(low.curvature, 4.0);
    assert_eq!(
        low.ftl_error,
        s.fig4_series(4.0).unwrap().peak().unwrap().ftl_error
    );

    let Evidence::NoBifurcation {
        curves,
        below,
        snaps,
        deployments,
        ..
    } = finding(Claim::NoBifurcation).evidence
    else {
        panic!()
    };
    assert_eq!((curves, below, snaps, deployments), (3, 3, 0, 3 * (4 + 5)));

    let Evidence::GrowsWithLength { angle_deg, curves } = finding(Claim::GrowsWithLength).evidence
    else {
        panic!()
    };
    assert_eq!(angle_deg, 160.0);
    for c in &curves {
        assert!(c.zero_at_zero && c.non_decreasing, "{c:?}");
        let (l, e) = c.last.unwrap();
        assert_eq!(l, 0.1);
        assert_eq!(Some(e), s.fig4_series(c.curvature).unwrap().at(160.0));
    }
}

#[test]
fn work_is_counted() {
    let s = study();
    let w = s.work;
    // 3 curvatures × (4 angles + 5 lengths), the 10-cm length shared with 160°.
    assert_eq!(w.deployments, 3 * (4 + 5 - 1));
    // 40 steps per Fig. 4/5 deployment, 24 per Fig. 3 case.
    assert_eq!(w.solves, w.deployments * 40 + 4 * 24);
    assert!(w.threads >= 1);
    // The metric pairs of the distinct deployments: all Fig. 4 points, Fig. 5 but its last.
    let points = s
        .fig4
        .iter()
        .flat_map(|x| &x.points)
        .chain(s.fig5.iter().flat_map(|x| &x.points[..x.points.len() - 1]));
    let (evaluated, total) = points.fold((0, 0), |(e, t), p| {
        assert!(p.pairs_evaluated <= p.pairs_total);
        (e + p.pairs_evaluated, t + p.pairs_total)
    });
    assert_eq!((w.pairs_evaluated, w.pairs_total), (evaluated, total));
    assert!(0 < evaluated && evaluated < total);
}
