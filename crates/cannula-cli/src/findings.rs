//! The paper's claims and the library's findings about them ([`Study::findings`]) in words,
//! for `report.md` and the terminal summary of `cannula reproduce`.
//!
//! [`Study::findings`]: cannula::study::paper::Study::findings

use cannula::study::paper::{
    Claim, CurveValue, Evidence, LengthCurve, Peak, SCurveSummary, Verdict, NEAR_180_DEG,
    QUARTER_PI_SQUARED, ZERO_ERROR,
};

use crate::output::{degrees, length_mm, MmStyle};

/// Lengths in the evidence: mm with 3 decimals, below 1 µm in m with an exponent.
const EVIDENCE_MM: MmStyle = MmStyle {
    decimals: 3,
    unit: " mm",
    small: 1e-6,
    small_decimals: 2,
};

fn mm(x: f64) -> String {
    length_mm(x, EVIDENCE_MM)
}

/// The claim as the paper makes it, with where.
pub fn claim_text(claim: Claim) -> &'static str {
    match claim {
        Claim::Fig3Exact => {
            "All of these configurations can be reached in a perfect follow-the-leader manner \
             (Fig. 3 caption)"
        }
        Claim::ZeroAtMultiplesOfPi => {
            "E equals zero when the angular difference is nπ (Fig. 4 caption)"
        }
        Claim::RisesUntilNear180 => {
            "As the rotation between the tubes increases, E increases until the angle becomes \
             close to 180°, where it sharply decreases to zero (Sec. VII)"
        }
        Claim::GrowsWithCurvature => {
            "E increases with increasing curvature of the tube pair (Fig. 4 caption)"
        }
        Claim::LambdaOfPaper => {
            "For κ = 12 1/m the bifurcation parameter is λ = 1.87 < π²/4 (Sec. VII)"
        }
        Claim::NoBifurcation => {
            "In all of the situations tested no bifurcation is present (Sec. VII)"
        }
        Claim::BifurcationAtQuarterPiSquared => {
            "For two constant-curvature tubes, bifurcations are avoided when λ < π²/4 (Sec. V.C, \
             eq. 13)"
        }
        Claim::GrowsWithLength => {
            "The error grows monotonically with insertion length, and is zero at zero length \
             (Sec. VII, Fig. 5)"
        }
        Claim::FewMillimetres => {
            "Two circularly curved tubes with curvatures gradual enough to avoid bifurcations \
             approximate follow-the-leader behaviour with deviations on the order of a few mm \
             over a 10 cm insertion (Sec. VII)"
        }
    }
}

/// The claim without where it is made: the text before its first " (".
pub fn short_claim(claim: Claim) -> &'static str {
    let text = claim_text(claim);
    text.split(" (").next().unwrap_or(text)
}

/// A word for the verdict.
pub fn verdict_word(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Holds => "holds",
        Verdict::Partly => "partly contradicted",
        Verdict::Contradicted => "contradicted",
    }
}

/// A mark for the verdict in Markdown.
pub fn verdict_mark(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Holds => "✅",
        Verdict::Partly => "⚠️",
        Verdict::Contradicted => "❌",
    }
}

/// What the data show, with numbers and the thresholds used.
pub fn evidence_text(evidence: &Evidence) -> String {
    match evidence {
        Evidence::Fig3Exact {
            cases,
            exact,
            largest_error,
        } => format!(
            "E along the Sec. V.E sequence is at most {largest_error:.2e} m over the {cases} \
             cases (≤ {ZERO_ERROR:e} m counts as zero); the exact-FTL conditions are met in \
             {exact} of them"
        ),
        Evidence::ZeroAtMultiplesOfPi {
            largest_at_0,
            largest_at_180,
            ..
        } => format!(
            "largest E at 0°: {largest_at_0:.2e} m, at 180°: {largest_at_180:.2e} m \
             (≤ {ZERO_ERROR:e} m counts as zero)"
        ),
        Evidence::RisesUntilNear180 { peaks } => rises_text(peaks),
        Evidence::GrowsWithCurvature {
            angles,
            failing,
            example_angle,
            example,
        } => curvature_text(*angles, failing, *example_angle, example),
        Evidence::LambdaOfPaper { lambda } => {
            format!("λ = {lambda:.4} (eq. 13 over 10 cm), π²/4 = {QUARTER_PI_SQUARED:.4}")
        }
        Evidence::NoBifurcation {
            curves,
            below,
            largest_lambda,
            snaps,
            deployments,
        } => format!(
            "λ < π²/4 for {below} of {curves} curvatures (largest {largest_lambda:.3}); {snaps} \
             snaps found in the {deployments} deployments"
        ),
        Evidence::BifurcationAtQuarterPiSquared { curves } => scurves_text(curves),
        Evidence::GrowsWithLength { angle_deg, curves } => length_text(*angle_deg, curves),
        Evidence::FewMillimetres {
            largest,
            angle_deg,
            least_curved,
        } => format!(
            "the largest E over 10 cm is {} (κ = {}, {}){}; 1–10 mm counts as a few mm",
            mm(largest.ftl_error),
            largest.curvature,
            degrees(*angle_deg),
            least_curved
                .map(|v| format!(", and at most {} for κ = {}", mm(v.ftl_error), v.curvature))
                .unwrap_or_default()
        ),
    }
}

fn rises_text(peaks: &[Peak]) -> String {
    let notes: Vec<String> = peaks
        .iter()
        .map(|p| {
            format!(
                "κ = {}: E rises {}to its maximum {} at {}{}",
                p.curvature,
                if p.rising { "" } else { "(not monotonically) " },
                mm(p.ftl_error),
                degrees(p.angle_deg),
                if p.close_to_180() {
                    String::new()
                } else {
                    format!(", then falls over {}–180°", degrees(p.angle_deg))
                }
            )
        })
        .collect();
    format!(
        "{} (a maximum at {} or more counts as close to 180°)",
        notes.join("; "),
        degrees(NEAR_180_DEG)
    )
}

fn curvature_text(angles: usize, failing: &[f64], at: f64, example: &[CurveValue]) -> String {
    if failing.is_empty() {
        let example: Vec<String> = example
            .iter()
            .map(|v| format!("{} (κ = {})", mm(v.ftl_error), v.curvature))
            .collect();
        format!(
            "at all {angles} angles strictly between 0° and 180°, E grows with κ; e.g. at {}: {}",
            degrees(at),
            example.join(", ")
        )
    } else {
        let failing: Vec<String> = failing.iter().map(|&a| degrees(a)).collect();
        format!(
            "E grows with κ at {} of {angles} angles; not at {}",
            angles - failing.len(),
            failing.join(", ")
        )
    }
}

fn length_text(angle_deg: f64, curves: &[LengthCurve]) -> String {
    let notes: Vec<String> = curves
        .iter()
        .map(|c| {
            format!(
                "κ = {}: {}{}{}",
                c.curvature,
                if c.zero_at_zero {
                    "0 at length 0, "
                } else {
                    "not 0 at length 0, "
                },
                if c.non_decreasing {
                    "non-decreasing"
                } else {
                    "decreasing somewhere"
                },
                c.last
                    .map(|(x, e)| format!(" up to {} at {} cm", mm(e), x * 100.0))
                    .unwrap_or_default()
            )
        })
        .collect();
    format!("at {}: {}", degrees(angle_deg), notes.join("; "))
}

/// The S-curves' numbers: per curve λ, the overlap, the folds and the unstable points.
fn scurves_text(curves: &[SCurveSummary]) -> String {
    let parts: Vec<String> = curves
        .iter()
        .map(|c| {
            let shape = if c.folds == 0 {
                "monotone, no fold".to_owned()
            } else {
                format!(
                    "{} folds, a snap moves the tip up to {}",
                    c.folds,
                    mm(c.largest_tip_jump)
                )
            };
            format!(
                "λ = {:.3} ({:.0} cm overlap, {:.2} × π²/4): {} of {} equilibria unstable, {shape}",
                c.lambda,
                c.overlap * 100.0,
                c.lambda / QUARTER_PI_SQUARED,
                c.unstable,
                c.points,
            )
        })
        .collect();
    format!(
        "the outer tube's base angle run over a full turn (`cannula branches`): {}",
        parts.join("; ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contradicting_evidence_is_worded() {
        let peaks = [
            Peak {
                curvature: 4.0,
                rising: false,
                angle_deg: 115.0,
                ftl_error: 5.8e-5,
            },
            Peak {
                curvature: 12.0,
                rising: true,
                angle_deg: 160.0,
                ftl_error: 2.5177e-3,
            },
        ];
        assert_eq!(
            evidence_text(&Evidence::RisesUntilNear180 {
                peaks: peaks.to_vec()
            }),
            "κ = 4: E rises (not monotonically) to its maximum 0.058 mm at 115°, then falls over \
             115°–180°; κ = 12: E rises to its maximum 2.518 mm at 160° (a maximum at 150° or \
             more counts as close to 180°)"
        );
        let e = Evidence::GrowsWithCurvature {
            angles: 3,
            failing: vec![90.0, 179.5],
            example_angle: 160.0,
            example: vec![],
        };
        assert_eq!(
            evidence_text(&e),
            "E grows with κ at 1 of 3 angles; not at 90°, 179.5°"
        );
        let e = Evidence::GrowsWithLength {
            angle_deg: 160.0,
            curves: vec![LengthCurve {
                curvature: 8.0,
                zero_at_zero: false,
                non_decreasing: false,
                last: None,
            }],
        };
        assert_eq!(
            evidence_text(&e),
            "at 160°: κ = 8: not 0 at length 0, decreasing somewhere"
        );
        let e = Evidence::Fig3Exact {
            cases: 4,
            exact: 3,
            largest_error: 3.2e-9,
        };
        assert_eq!(
            evidence_text(&e),
            "E along the Sec. V.E sequence is at most 3.20e-9 m over the 4 cases (≤ 1e-9 m \
             counts as zero); the exact-FTL conditions are met in 3 of them"
        );
    }

    #[test]
    fn claims_and_verdicts_in_words() {
        assert_eq!(
            short_claim(Claim::GrowsWithLength),
            "The error grows monotonically with insertion length, and is zero at zero length"
        );
        assert!(claim_text(Claim::GrowsWithLength).ends_with("(Sec. VII, Fig. 5)"));
        assert_eq!(verdict_word(Verdict::Partly), "partly contradicted");
        assert_eq!(verdict_mark(Verdict::Contradicted), "❌");
    }
}
