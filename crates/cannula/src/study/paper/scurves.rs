//! The S-curves of the report (Sec. V.C, eq. 13): the paper's pair (κ = 12 1/m) at two
//! overlaps, one with λ below π²/4 (10 cm, λ = 1.872: one stable equilibrium for every base
//! rotation) and one above (14 cm, λ = 3.67: folds, an unstable stretch, snaps), traced by
//! [`branches`] as the outer tube's base angle runs over a full turn. They show why the
//! paper asks for λ < π²/4.

use crate::analysis::stability::{branches, Branches, StabilityError};
use crate::mechanics::{Model, SolverOptions};
use crate::model::Configuration;

use super::tube;

/// Precurvature of the S-curves' pair (1/m), the paper's largest.
pub const SCURVE_CURVATURE: f64 = 12.0;

/// Overlaps (m) of the report's S-curves: the paper's 10 cm, and 14 cm (λ ≈ 1.49 π²/4).
pub const SCURVE_OVERLAPS: [f64; 2] = [0.10, 0.14];

/// One S-curve of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct SCurveResult {
    /// Both tubes' extension (m).
    pub overlap: f64,
    /// λ of eq. 13 at that overlap.
    pub lambda: f64,
    /// The equilibrium curve as the outer tube's base angle runs over a full turn, the
    /// inner tube's held at 0.
    pub branches: Branches,
}

/// Why an S-curve could not be traced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("S-curve at {overlap} m overlap: {source}")]
pub struct SCurveError {
    /// The overlap (m).
    pub overlap: f64,
    /// What failed.
    #[source]
    pub source: StabilityError,
}

/// Traces the S-curves of [`SCURVE_OVERLAPS`] for the pair of [`SCURVE_CURVATURE`] with
/// `points` points each.
pub fn run_scurves(
    points: usize,
    options: &SolverOptions,
) -> Result<Vec<SCurveResult>, SCurveError> {
    let k = SCURVE_CURVATURE;
    let robot = crate::model::Robot::new(vec![tube(k), tube(k)]).expect("valid tubes");
    SCURVE_OVERLAPS
        .iter()
        .map(|&overlap| {
            let config = Configuration::with_base_rotation(vec![overlap; 2], vec![0.0, 0.0]);
            let lambda = robot.bifurcation_parameter(overlap).unwrap_or(f64::NAN);
            let curve = branches(&robot, &config, 1, points, &Model::Torsion, options)
                .map_err(|source| SCurveError { overlap, source })?;
            Ok(SCurveResult {
                overlap,
                lambda,
                branches: curve,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below π²/4 the curve is monotone and stable everywhere; above it has two folds and
    /// an unstable stretch (the two-tube theory of docs/stability.md).
    #[test]
    fn below_and_above_the_bifurcation() {
        let curves = run_scurves(200, &SolverOptions::default()).unwrap();
        let limit = std::f64::consts::PI.powi(2) / 4.0;
        let (below, above) = (&curves[0], &curves[1]);
        assert!((below.lambda - 1.872).abs() < 5e-4 && below.lambda < limit);
        assert!(below.branches.folds.is_empty());
        assert!(below.branches.points.iter().all(|p| p.stable));
        assert!(above.lambda > limit);
        assert_eq!(above.branches.folds.len(), 2);
        assert!(above.branches.points.iter().any(|p| !p.stable));
        assert!(above.branches.points.iter().any(|p| p.stable));
    }
}
