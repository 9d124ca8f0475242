//! Whether any rotation of the tubes can make the robot snap (docs/stability.md, "Snap-free
//! test").

use std::f64::consts::TAU;

use super::branches::StabilityError;
use crate::mechanics::torsion::equilibrium_at_tip_angles;
use crate::mechanics::{Model, SolveError, SolverOptions};
use crate::model::{Configuration, Robot, Tube};

/// The rotation inputs where the stability measure is smallest.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Worst {
    /// Every tube's rotation input (rad; the kind the configuration uses; NaN when retracted).
    pub rotation: Vec<f64>,
    /// The stability measure there (docs/stability.md): ≤ 0 means an unstable equilibrium
    /// exists, so some rotation snaps.
    pub measure: f64,
}

/// The snap-free verdict of a tube set at its extensions.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SnapFree {
    /// For every combination of rotation inputs there is exactly one equilibrium and it is
    /// stable.
    pub snap_free: bool,
    /// Where the measure is smallest.
    pub worst: Worst,
    /// Two tubes: the λ at which the set stops being snap-free (straight transmissions
    /// included under `actuator_rotation`); `None` otherwise or without coupling.
    pub critical_bifurcation_parameter: Option<f64>,
    /// Two tubes: λ of eq. 13 over the overlapped length.
    pub bifurcation_parameter: Option<f64>,
    /// Fraction of the tip-angle torus scan whose equilibria are unstable.
    pub unstable_fraction: f64,
    /// Equilibria evaluated.
    pub evaluations: usize,
}

/// Grid points per relative tip angle of the torus scan, by number of unknowns.
fn scan_points(unknowns: usize) -> usize {
    match unknowns {
        1 => 180,
        2 => 48,
        3 => 16,
        _ => 8,
    }
}

/// Scans the torus of relative tip angles (every equilibrium at these extensions is the end
/// of one point of it), refines the smallest stability measure by coordinate bisection
/// around the worst grid point, and for two tubes finds the critical λ. Under a model other
/// than the torsion model it refuses ([`StabilityError::Model`]).
pub fn snap_free(
    robot: &Robot,
    config: &Configuration,
    model: &Model,
    options: &SolverOptions,
) -> Result<SnapFree, StabilityError> {
    super::branches::torsion_only(model, "the snap-free test")?;
    super::branches::unkeyed(robot, "the snap-free test")?;
    config.validate(robot, "").map_err(SolveError::from)?;
    let present: Vec<usize> = (0..robot.len())
        .filter(|&i| config.extension[i] > 0.0)
        .collect();
    let scan = scan_torus(robot, config, &present, options)?;
    let (mut evaluations, unstable_fraction) = (scan.evaluations, scan.unstable_fraction);
    let (worst, refine_evals) = refine(robot, config, &present, options, scan.best)?;
    evaluations += refine_evals;
    let snap_free = unstable_fraction == 0.0 && worst.measure > 0.0;
    let (lambda, critical) = if present.len() == 2 {
        let overlap = config.extension[present[0]].min(config.extension[present[1]]);
        let l = crate::model::bifurcation_parameter(
            &robot.tubes()[present[0]],
            &robot.tubes()[present[1]],
            overlap,
        );
        let c = critical_bifurcation_parameter(robot, config, options)?;
        (Some(l), c)
    } else {
        (None, None)
    };
    Ok(SnapFree {
        snap_free,
        worst,
        critical_bifurcation_parameter: critical,
        bifurcation_parameter: lambda,
        unstable_fraction,
        evaluations,
    })
}

struct Scan {
    best: (Vec<f64>, f64),
    unstable_fraction: f64,
    evaluations: usize,
}

/// Absolute tip angles from relative ones (the first present tube at 0).
fn tips_of(robot: &Robot, present: &[usize], rel: &[f64]) -> Vec<f64> {
    let mut tips = vec![0.0; robot.len()];
    for (d, &i) in present.iter().skip(1).enumerate() {
        tips[i] = rel[d];
    }
    tips
}

fn measure_at(
    robot: &Robot,
    config: &Configuration,
    present: &[usize],
    options: &SolverOptions,
    rel: &[f64],
) -> Result<(f64, bool, Vec<f64>), SolveError> {
    let sol = equilibrium_at_tip_angles(robot, config, &tips_of(robot, present, rel), options)?;
    let st = sol.stability();
    let inputs = sol
        .input_rotations()
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    Ok((st.measure, st.stable, inputs))
}

fn scan_torus(
    robot: &Robot,
    config: &Configuration,
    present: &[usize],
    options: &SolverOptions,
) -> Result<Scan, SolveError> {
    let c = present.len().saturating_sub(1);
    if c == 0 {
        return Ok(Scan {
            best: (Vec::new(), 1.0),
            unstable_fraction: 0.0,
            evaluations: 0,
        });
    }
    let m = scan_points(c);
    let total = m.pow(c as u32);
    let point = |idx: usize| -> Vec<f64> {
        let mut k = idx;
        (0..c)
            .map(|_| {
                let i = k % m;
                k /= m;
                TAU * i as f64 / m as f64
            })
            .collect()
    };
    let results = crate::numerics::parallel::map_range(0..total, |idx| {
        measure_at(robot, config, present, options, &point(idx)).map(|(mu, st, _)| (mu, st))
    });
    let mut best = (Vec::new(), f64::INFINITY);
    let mut unstable = 0usize;
    for (idx, r) in results.into_iter().enumerate() {
        let (mu, stable) = r?;
        unstable += usize::from(!stable);
        if mu < best.1 {
            best = (point(idx), mu);
        }
    }
    Ok(Scan {
        best,
        unstable_fraction: unstable as f64 / total as f64,
        evaluations: total,
    })
}

/// Coordinate-wise golden-section refinement of the smallest measure around `start`.
fn refine(
    robot: &Robot,
    config: &Configuration,
    present: &[usize],
    options: &SolverOptions,
    start: (Vec<f64>, f64),
) -> Result<(Worst, usize), SolveError> {
    let (mut x, mut best) = start;
    let c = x.len();
    let mut evals = 0;
    if c > 0 {
        let mut width = TAU / scan_points(c) as f64;
        for _round in 0..4 {
            for d in 0..c {
                let g = 0.618_033_988_749_894_9;
                let (mut a, mut b) = (x[d] - width, x[d] + width);
                let f = |v: f64, x: &Vec<f64>| {
                    let mut y = x.clone();
                    y[d] = v;
                    measure_at(robot, config, present, options, &y).map(|r| r.0)
                };
                for _ in 0..30 {
                    let (p, q) = (b - g * (b - a), a + g * (b - a));
                    evals += 2;
                    if f(p, &x)? < f(q, &x)? {
                        b = q;
                    } else {
                        a = p;
                    }
                }
                let v = 0.5 * (a + b);
                let fv = f(v, &x)?;
                evals += 1;
                if fv < best {
                    best = fv;
                    x[d] = v;
                }
            }
            width *= 0.5;
        }
    }
    let (measure, _, rotation) = measure_at(robot, config, present, options, &x)?;
    Ok((
        Worst {
            rotation,
            measure: measure.min(best),
        },
        evals + 1,
    ))
}

/// For two present tubes, the λ (eq. 13 over the overlapped length) at which the set stops
/// being snap-free: both precurvatures scaled by √μ scale the coupling of eq. 7 and λ by μ;
/// μ* is found by bisection (to 1e-10 relative) on the sign of the smallest stability measure
/// over the relative tip angle, and the answer is μ*·λ. `None` for other tube counts or when
/// the tubes are not coupled (λ = 0).
pub fn critical_bifurcation_parameter(
    robot: &Robot,
    config: &Configuration,
    options: &SolverOptions,
) -> Result<Option<f64>, StabilityError> {
    let present: Vec<usize> = (0..robot.len())
        .filter(|&i| config.extension[i] > 0.0)
        .collect();
    if present.len() != 2 {
        return Ok(None);
    }
    let overlap = config.extension[present[0]].min(config.extension[present[1]]);
    let lambda = crate::model::bifurcation_parameter(
        &robot.tubes()[present[0]],
        &robot.tubes()[present[1]],
        overlap,
    );
    if !(lambda > 0.0 && lambda.is_finite()) {
        return Ok(None);
    }
    let min_measure = |mu: f64| -> Result<f64, StabilityError> {
        let tubes: Vec<Tube> = robot
            .tubes()
            .iter()
            .map(|t| {
                let mut t = t.clone();
                t.precurvature.scale_bending(mu.sqrt());
                t
            })
            .collect();
        let scaled = Robot::new(tubes).map_err(SolveError::from)?;
        let scan = scan_torus(&scaled, config, &present, options)?;
        let (worst, _) = refine(&scaled, config, &present, options, scan.best)?;
        Ok(worst.measure)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    while min_measure(hi)? > 0.0 {
        lo = hi;
        hi *= 2.0;
        if hi > 1e6 {
            return Ok(None);
        }
    }
    while hi - lo > 1e-10 * hi {
        let m = 0.5 * (lo + hi);
        if min_measure(m)? > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    Ok(Some(0.5 * (lo + hi) * lambda))
}
