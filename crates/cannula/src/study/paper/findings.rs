//! The paper's claims about Fig. 3–5 (Sec. V–VII and the captions) checked against a
//! [`Study`]: each [`Finding`] is a claim, a [`Verdict`] and the numbers behind it
//! ([`Evidence`]). No sentence is written here: `cannula reproduce` renders the findings.

use std::f64::consts::PI;

use serde::Serialize;

use super::{Series, Study, FIG5_ANGLE_DEG, ZERO_ERROR};

/// λ the paper gives for κ = 12 1/m over the 10-cm overlap (Sec. VII).
pub const PAPER_LAMBDA: f64 = 1.87;
/// How far the computed λ may be from [`PAPER_LAMBDA`] and still agree (the paper's rounding).
pub const LAMBDA_TOLERANCE: f64 = 5e-3;
/// π²/4: two tubes bifurcate from λ = π²/4 on (eq. 13, Sec. V.C).
pub const QUARTER_PI_SQUARED: f64 = PI * PI / 4.0;
/// A maximum of E at this Δ (degrees) or more counts as "close to 180°".
pub const NEAR_180_DEG: f64 = 150.0;
/// "A few mm" (m): E from 1 mm up to, not including, 10 mm.
pub const FEW_MM: std::ops::Range<f64> = 1e-3..10e-3;

/// How a claim of the paper fares against the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The data agree.
    Holds,
    /// The data agree for some cases and contradict it for others.
    Partly,
    /// The data contradict it.
    Contradicted,
}

impl Verdict {
    /// [`Verdict::Holds`] when all `all` cases are `good`, [`Verdict::Contradicted`] when none
    /// is, [`Verdict::Partly`] otherwise.
    pub fn of(all: usize, good: usize) -> Verdict {
        if good == all {
            Verdict::Holds
        } else if good == 0 {
            Verdict::Contradicted
        } else {
            Verdict::Partly
        }
    }

    fn holds_if(ok: bool) -> Verdict {
        if ok {
            Verdict::Holds
        } else {
            Verdict::Contradicted
        }
    }
}

/// Which claim of the paper a finding checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    /// Fig. 3 caption: all of its configurations are reached in a perfect follow-the-leader
    /// manner.
    Fig3Exact,
    /// Fig. 4 caption: E = 0 when Δ = nπ.
    ZeroAtMultiplesOfPi,
    /// Sec. VII: E increases with Δ until Δ is close to 180°, where it sharply decreases to 0.
    RisesUntilNear180,
    /// Fig. 4 caption: E increases with the curvature of the pair.
    GrowsWithCurvature,
    /// Sec. VII: λ = 1.87 < π²/4 for κ = 12 1/m.
    LambdaOfPaper,
    /// Sec. VII: no bifurcation in any of the situations tested.
    NoBifurcation,
    /// Sec. V.C, eq. 13: two circular tubes avoid bifurcations when λ < π²/4 (and, beyond,
    /// have rotations with no stable equilibrium nearby: folds, where the robot snaps).
    BifurcationAtQuarterPiSquared,
    /// Sec. VII, Fig. 5: E grows monotonically with insertion length and is 0 at length 0.
    GrowsWithLength,
    /// Sec. VII: deviations of the order of a few mm over a 10-cm insertion.
    FewMillimetres,
}

/// E of one curve at one point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurveValue {
    /// κ of the curve (1/m).
    pub curvature: f64,
    /// E (m).
    pub ftl_error: f64,
}

/// One S-curve of the study in numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SCurveSummary {
    /// Both tubes' extension (m).
    pub overlap: f64,
    /// λ of eq. 13.
    pub lambda: f64,
    /// Points traced.
    pub points: usize,
    /// Of those, unstable (a conjugate point).
    pub unstable: usize,
    /// Folds over the period.
    pub folds: usize,
    /// The largest tip jump of a snap past a fold (m; 0 without).
    pub largest_tip_jump: f64,
}

/// The maximum of one Fig. 4 curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// κ of the curve (1/m).
    pub curvature: f64,
    /// Whether E never decreases from Δ = 0 up to the maximum.
    pub rising: bool,
    /// Δ of the maximum (degrees).
    pub angle_deg: f64,
    /// E at the maximum (m).
    pub ftl_error: f64,
}

impl Peak {
    /// Whether the maximum is close to 180° (at [`NEAR_180_DEG`] or more).
    pub fn close_to_180(&self) -> bool {
        self.angle_deg >= NEAR_180_DEG
    }
}

/// The shape of one Fig. 5 curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LengthCurve {
    /// κ of the curve (1/m).
    pub curvature: f64,
    /// Whether its first point is at length 0 with E = 0 exactly.
    pub zero_at_zero: bool,
    /// Whether E never decreases with the length.
    pub non_decreasing: bool,
    /// The last point: (insertion length (m), E (m)).
    pub last: Option<(f64, f64)>,
}

/// The numbers behind a finding, one variant per [`Claim`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "claim", rename_all = "snake_case")]
pub enum Evidence {
    /// For [`Claim::Fig3Exact`].
    Fig3Exact {
        /// Fig. 3 cases.
        cases: usize,
        /// Cases with E ≤ [`ZERO_ERROR`] whose exact-FTL conditions are met.
        exact: usize,
        /// The largest E of the cases (m).
        largest_error: f64,
    },
    /// For [`Claim::ZeroAtMultiplesOfPi`].
    ZeroAtMultiplesOfPi {
        /// Fig. 4 curves with points at 0° and 180°.
        curves: usize,
        /// Of those, curves with E ≤ [`ZERO_ERROR`] at both.
        zero_at_both: usize,
        /// The largest E at 0° (m).
        largest_at_0: f64,
        /// The largest E at 180° (m).
        largest_at_180: f64,
    },
    /// For [`Claim::RisesUntilNear180`]: the maximum of each Fig. 4 curve.
    RisesUntilNear180 {
        /// One per curve with points, in the study's order.
        peaks: Vec<Peak>,
    },
    /// For [`Claim::GrowsWithCurvature`].
    GrowsWithCurvature {
        /// Angles strictly between 0° and 180° tested.
        angles: usize,
        /// Those where E does not grow strictly with κ (degrees).
        failing: Vec<f64>,
        /// An angle shown as an example: 160° when computed, else 90° (degrees).
        example_angle: f64,
        /// E at `example_angle`, curves in increasing κ.
        example: Vec<CurveValue>,
    },
    /// For [`Claim::LambdaOfPaper`].
    LambdaOfPaper {
        /// λ of eq. 13 over 10 cm for κ = 12 1/m.
        lambda: f64,
    },
    /// For [`Claim::NoBifurcation`].
    NoBifurcation {
        /// Fig. 4 curves.
        curves: usize,
        /// Of those, curves with λ < π²/4.
        below: usize,
        /// The largest λ (0 without curves).
        largest_lambda: f64,
        /// Snaps found over every point of Fig. 4 and 5.
        snaps: usize,
        /// Points of Fig. 4 and 5 (a point both share counted in each).
        deployments: usize,
    },
    /// For [`Claim::BifurcationAtQuarterPiSquared`]: the S-curves of the study.
    BifurcationAtQuarterPiSquared {
        /// One per S-curve, in increasing λ.
        curves: Vec<SCurveSummary>,
    },
    /// For [`Claim::GrowsWithLength`].
    GrowsWithLength {
        /// Δ of Fig. 5 (degrees).
        angle_deg: f64,
        /// One per Fig. 5 curve, in the study's order.
        curves: Vec<LengthCurve>,
    },
    /// For [`Claim::FewMillimetres`].
    FewMillimetres {
        /// The largest E of Fig. 4 and its curve.
        largest: CurveValue,
        /// Δ where it is reached (degrees).
        angle_deg: f64,
        /// The maximum of the least curved Fig. 4 curve.
        least_curved: Option<CurveValue>,
    },
}

impl Evidence {
    /// The claim this evidence is about.
    pub fn claim(&self) -> Claim {
        match self {
            Evidence::Fig3Exact { .. } => Claim::Fig3Exact,
            Evidence::ZeroAtMultiplesOfPi { .. } => Claim::ZeroAtMultiplesOfPi,
            Evidence::RisesUntilNear180 { .. } => Claim::RisesUntilNear180,
            Evidence::GrowsWithCurvature { .. } => Claim::GrowsWithCurvature,
            Evidence::LambdaOfPaper { .. } => Claim::LambdaOfPaper,
            Evidence::NoBifurcation { .. } => Claim::NoBifurcation,
            Evidence::BifurcationAtQuarterPiSquared { .. } => Claim::BifurcationAtQuarterPiSquared,
            Evidence::GrowsWithLength { .. } => Claim::GrowsWithLength,
            Evidence::FewMillimetres { .. } => Claim::FewMillimetres,
        }
    }
}

/// A claim of the paper checked against the computed data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// How the claim fares.
    pub verdict: Verdict,
    /// The numbers that support or contradict it (naming the claim).
    pub evidence: Evidence,
}

impl Finding {
    /// The claim checked.
    pub fn claim(&self) -> Claim {
        self.evidence.claim()
    }
}

fn zero(x: f64) -> bool {
    x <= ZERO_ERROR
}

/// The Fig. 4 curves in increasing κ.
fn by_curvature(series: &[Series]) -> Vec<&Series> {
    let mut sorted: Vec<&Series> = series.iter().collect();
    sorted.sort_by(|a, b| a.curvature.total_cmp(&b.curvature));
    sorted
}

impl Study {
    /// The paper's claims about Fig. 3–5, each checked against the data of this study, in
    /// the order of [`Claim`]. [`Claim::LambdaOfPaper`] is checked only when κ = 12 1/m is
    /// computed, [`Claim::FewMillimetres`] only when Fig. 4 has points.
    pub fn findings(&self) -> Vec<Finding> {
        [
            Some(self.fig3_exact()),
            Some(self.zero_at_multiples_of_pi()),
            Some(self.rises_until_near_180()),
            Some(self.grows_with_curvature()),
            self.lambda_of_paper(),
            Some(self.no_bifurcation()),
            self.bifurcation_at_quarter_pi_squared(),
            Some(self.grows_with_length()),
            self.few_millimetres(),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    fn fig3_exact(&self) -> Finding {
        let exact = self
            .fig3
            .iter()
            .filter(|r| zero(r.ftl_error) && r.exact.possible)
            .count();
        let largest_error = self.fig3.iter().fold(0.0f64, |m, r| m.max(r.ftl_error));
        Finding {
            verdict: Verdict::of(self.fig3.len(), exact),
            evidence: Evidence::Fig3Exact {
                cases: self.fig3.len(),
                exact,
                largest_error,
            },
        }
    }

    fn zero_at_multiples_of_pi(&self) -> Finding {
        let ends: Vec<(f64, f64)> = self
            .fig4
            .iter()
            .filter_map(|s| Some((s.at(0.0)?, s.at(180.0)?)))
            .collect();
        let zero_at_both = ends.iter().filter(|e| zero(e.0) && zero(e.1)).count();
        Finding {
            verdict: Verdict::of(ends.len(), zero_at_both),
            evidence: Evidence::ZeroAtMultiplesOfPi {
                curves: ends.len(),
                zero_at_both,
                largest_at_0: ends.iter().fold(0.0f64, |m, e| m.max(e.0)),
                largest_at_180: ends.iter().fold(0.0f64, |m, e| m.max(e.1)),
            },
        }
    }

    fn rises_until_near_180(&self) -> Finding {
        let peaks: Vec<Peak> = self
            .fig4
            .iter()
            .filter_map(|s| {
                let peak = s.peak()?;
                let rising = s
                    .points
                    .windows(2)
                    .take_while(|w| w[1].x <= peak.x)
                    .all(|w| w[1].ftl_error >= w[0].ftl_error);
                Some(Peak {
                    curvature: s.curvature,
                    rising,
                    angle_deg: peak.x,
                    ftl_error: peak.ftl_error,
                })
            })
            .collect();
        let good = peaks
            .iter()
            .filter(|p| p.rising && p.close_to_180())
            .count();
        Finding {
            verdict: Verdict::of(self.fig4.len(), good),
            evidence: Evidence::RisesUntilNear180 { peaks },
        }
    }

    fn grows_with_curvature(&self) -> Finding {
        let sorted = by_curvature(&self.fig4);
        let inner = self
            .settings
            .angles_deg
            .iter()
            .copied()
            .filter(|&a| a > 0.0 && a < 180.0);
        let angles = inner.clone().count();
        let failing: Vec<f64> = inner
            .filter(|&a| {
                let e: Vec<f64> = sorted.iter().filter_map(|s| s.at(a)).collect();
                !e.windows(2).all(|w| w[1] > w[0])
            })
            .collect();
        let example_angle = if self.settings.angles_deg.contains(&FIG5_ANGLE_DEG) {
            FIG5_ANGLE_DEG
        } else {
            90.0
        };
        let example = sorted
            .iter()
            .filter_map(|s| {
                Some(CurveValue {
                    curvature: s.curvature,
                    ftl_error: s.at(example_angle)?,
                })
            })
            .collect();
        Finding {
            verdict: Verdict::of(angles, angles - failing.len()),
            evidence: Evidence::GrowsWithCurvature {
                angles,
                failing,
                example_angle,
                example,
            },
        }
    }

    fn lambda_of_paper(&self) -> Option<Finding> {
        let lambda = self.fig4_series(12.0)?.lambda;
        let ok = (lambda - PAPER_LAMBDA).abs() < LAMBDA_TOLERANCE && lambda < QUARTER_PI_SQUARED;
        Some(Finding {
            verdict: Verdict::holds_if(ok),
            evidence: Evidence::LambdaOfPaper { lambda },
        })
    }

    fn no_bifurcation(&self) -> Finding {
        let points = self.fig4.iter().chain(&self.fig5).flat_map(|s| &s.points);
        let deployments = points.clone().count();
        let snaps: usize = points.map(|p| p.snaps).sum();
        let below = self
            .fig4
            .iter()
            .filter(|s| s.lambda < QUARTER_PI_SQUARED)
            .count();
        Finding {
            verdict: Verdict::holds_if(snaps == 0 && below == self.fig4.len()),
            evidence: Evidence::NoBifurcation {
                curves: self.fig4.len(),
                below,
                largest_lambda: self.fig4.iter().fold(0.0f64, |m, s| m.max(s.lambda)),
                snaps,
                deployments,
            },
        }
    }

    /// Holds when every S-curve below π²/4 is monotone and stable throughout and every one
    /// above has folds; `None` without S-curves.
    fn bifurcation_at_quarter_pi_squared(&self) -> Option<Finding> {
        if self.scurves.is_empty() {
            return None;
        }
        let mut curves: Vec<SCurveSummary> = self
            .scurves
            .iter()
            .map(|c| SCurveSummary {
                overlap: c.overlap,
                lambda: c.lambda,
                points: c.branches.points.len(),
                unstable: c.branches.points.iter().filter(|p| !p.stable).count(),
                folds: c.branches.folds.len(),
                largest_tip_jump: c
                    .branches
                    .snaps
                    .iter()
                    .fold(0.0f64, |m, s| m.max(s.tip_jump)),
            })
            .collect();
        curves.sort_by(|a, b| a.lambda.total_cmp(&b.lambda));
        let agree = |c: &SCurveSummary| {
            if c.lambda < QUARTER_PI_SQUARED {
                c.folds == 0 && c.unstable == 0
            } else {
                c.folds > 0
            }
        };
        let good = curves.iter().filter(|c| agree(c)).count();
        Some(Finding {
            verdict: Verdict::of(curves.len(), good),
            evidence: Evidence::BifurcationAtQuarterPiSquared { curves },
        })
    }

    fn grows_with_length(&self) -> Finding {
        let curves: Vec<LengthCurve> = self
            .fig5
            .iter()
            .map(|s| LengthCurve {
                curvature: s.curvature,
                zero_at_zero: s
                    .points
                    .first()
                    .is_some_and(|p| p.x == 0.0 && p.ftl_error == 0.0),
                non_decreasing: s
                    .points
                    .windows(2)
                    .all(|w| w[1].ftl_error >= w[0].ftl_error),
                last: s.points.last().map(|p| (p.x, p.ftl_error)),
            })
            .collect();
        let good = curves
            .iter()
            .filter(|c| c.zero_at_zero && c.non_decreasing)
            .count();
        Finding {
            verdict: Verdict::of(curves.len(), good),
            evidence: Evidence::GrowsWithLength {
                angle_deg: FIG5_ANGLE_DEG,
                curves,
            },
        }
    }

    fn few_millimetres(&self) -> Option<Finding> {
        let (curvature, point) = self
            .fig4
            .iter()
            .flat_map(|s| s.points.iter().map(move |p| (s.curvature, p)))
            .max_by(|a, b| a.1.ftl_error.total_cmp(&b.1.ftl_error))?;
        let least_curved = by_curvature(&self.fig4).first().and_then(|s| {
            s.peak().map(|p| CurveValue {
                curvature: s.curvature,
                ftl_error: p.ftl_error,
            })
        });
        Some(Finding {
            verdict: Verdict::holds_if(FEW_MM.contains(&point.ftl_error)),
            evidence: Evidence::FewMillimetres {
                largest: CurveValue {
                    curvature,
                    ftl_error: point.ftl_error,
                },
                angle_deg: point.x,
                least_curved,
            },
        })
    }
}
