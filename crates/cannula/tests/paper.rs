//! The quick version of the paper's study (Fig. 3–5) has the shape the paper describes:
//! E ≈ 0 at 0° and 180° and for the Fig. 3 cases, E growing with curvature and with insertion
//! length, λ = 1.872 for κ = 12 1/m.

use std::sync::OnceLock;

use cannula::study::paper::{self, Settings, Study, Verdict, ZERO_ERROR};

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

#[test]
fn findings_read_the_data() {
    let f = study().findings();
    assert!(f.len() >= 6);
    let verdict = |start: &str| {
        f.iter()
            .find(|x| x.claim.starts_with(start))
            .unwrap_or_else(|| panic!("no finding {start}"))
            .verdict
    };
    assert_eq!(verdict("All of these configurations"), Verdict::Holds);
    assert_eq!(verdict("E equals zero"), Verdict::Holds);
    assert_eq!(
        verdict("E increases with increasing curvature"),
        Verdict::Holds
    );
    assert_eq!(verdict("The error grows monotonically"), Verdict::Holds);
    assert_eq!(verdict("For κ = 12"), Verdict::Holds);
    // κ = 4 peaks at 90° in the quick angles, far from 180°: the data contradict the claim
    // that E grows until close to 180° for every curvature.
    assert_eq!(
        verdict("As the rotation between the tubes increases"),
        Verdict::Partly
    );
    for x in &f {
        assert!(!x.evidence.is_empty());
    }
}

#[test]
fn timing_is_recorded() {
    let t = study().timing;
    // 3 curvatures × (4 angles + 5 lengths), the 10-cm length shared with 160°.
    assert_eq!(t.deployments, 3 * (4 + 5 - 1));
    assert!(t.wall_seconds > 0.0 && t.metric_seconds > 0.0 && t.solve_seconds > 0.0);
}
