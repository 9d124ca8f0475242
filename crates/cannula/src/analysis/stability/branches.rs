//! The equilibrium curve of one tube's rotation input (docs/stability.md, "Branches").

use std::f64::consts::TAU;

use nalgebra::Vector3;

use crate::mechanics::torsion::{equilibrium_at_tip_angles, Solution};
use crate::mechanics::{Model, SolveError, SolverOptions};
use crate::model::{Configuration, Robot};

/// Why a stability analysis could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StabilityError {
    /// Solving the configuration (or one point of the curve) failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The request does not fit the robot.
    #[error("{0}")]
    Unsupported(String),
    /// The analysis walks the torsion model's equilibria by their tip angles, so it cannot
    /// answer for another model (it would answer for the robot without the model's effects).
    #[error(
        "{analysis} is computed for the torsion model (it walks its equilibria by their tip \
         angles) and cannot answer for {model}: it would give the answer without them. \
         `cannula solve` gives the stability of one configuration under the loads"
    )]
    Model {
        /// The analysis: `branches`, `the snap-free test`.
        analysis: &'static str,
        /// The model's description ([`Model::description`]).
        model: &'static str,
    },
}

/// Refuses keyed robots for `analysis`: it walks one tip angle per tube, and a keyed chain
/// has one for all its tubes.
pub(super) fn unkeyed(robot: &Robot, analysis: &'static str) -> Result<(), StabilityError> {
    match robot.is_keyed() {
        false => Ok(()),
        true => Err(StabilityError::Unsupported(format!(
            "{analysis}: walks one tip angle per tube, and this robot has keyed tubes (a keyed \
             chain turns as one); `cannula solve` gives the stability of one configuration"
        ))),
    }
}

/// Refuses a model other than the torsion model for `analysis`.
pub(super) fn torsion_only(model: &Model, analysis: &'static str) -> Result<(), StabilityError> {
    match model.is_torsion() {
        true => Ok(()),
        false => Err(StabilityError::Model {
            analysis,
            model: model.description(),
        }),
    }
}

/// One equilibrium on the curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BranchPoint {
    /// Tube K's rotation input (rad), continuous along the curve.
    pub rotation: f64,
    /// ψ_i at each tube's end (rad; `None` for a retracted tube).
    pub tip_angles: Vec<Option<f64>>,
    /// The Jacobi test's verdict.
    pub stable: bool,
    /// Elastic energy (J).
    pub energy: f64,
    /// The stability measure (docs/stability.md).
    pub measure: f64,
    /// Tip position (m).
    #[serde(skip)]
    pub tip_position: Vector3<f64>,
}

/// A turning point of the curve: ∂(input)/∂(tip angle) = 0, where stability changes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fold {
    /// Tube K's rotation input at the fold (rad).
    pub rotation: f64,
    /// ψ_i at each tube's end (rad).
    pub tip_angles: Vec<Option<f64>>,
}

/// Where a rotation past a fold takes the robot: the stable equilibrium with the same input
/// on another part of the curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SnapThrough {
    /// Index of the fold in [`Branches::folds`].
    pub fold: usize,
    /// The input at the fold (rad).
    pub rotation: f64,
    /// Tip angles of the equilibrium snapped to (rad).
    pub to_tip_angles: Vec<Option<f64>>,
    /// How far the tip jumps (m).
    pub tip_jump: f64,
}

/// The equilibrium curve of tube K's rotation input over one period.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Branches {
    /// Tube K (0-based).
    pub tube: usize,
    /// Points in order along the curve (tube K's tip angle relative to the others advancing
    /// by 2π over the period).
    pub points: Vec<BranchPoint>,
    /// The folds of that period.
    pub folds: Vec<Fold>,
    /// Where the robot snaps to past each fold that ends a stable part of the curve.
    pub snaps: Vec<SnapThrough>,
}

/// The curve's parametrisation: tube K's tip angle relative to the other tube's, θ.
struct Curve<'a> {
    robot: &'a Robot,
    config: &'a Configuration,
    options: &'a SolverOptions,
    k: usize,
    other: usize,
    /// The other tube's input, which stays fixed.
    other_input: f64,
}

impl Curve<'_> {
    /// The equilibrium at θ, turned so that the other tube's input is the file's.
    fn at(&self, theta: f64) -> Result<(BranchPoint, Solution), SolveError> {
        let mut tips = vec![0.0; self.robot.len()];
        tips[self.k] = theta;
        let sol = equilibrium_at_tip_angles(self.robot, self.config, &tips, self.options)?;
        let inputs = sol.input_rotations();
        let (uk, uo) = (
            inputs[self.k].unwrap_or(0.0),
            inputs[self.other].unwrap_or(0.0),
        );
        let shift = self.other_input - uo;
        let st = sol.stability();
        let tip_angles = sol
            .tip_angles()
            .into_iter()
            .map(|t| t.map(|v| v + shift))
            .collect();
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), shift);
        let point = BranchPoint {
            rotation: uk + shift,
            tip_angles,
            stable: st.stable,
            energy: sol.elastic_energy(),
            measure: st.measure,
            tip_position: rz * sol.tip_position(),
        };
        Ok((point, sol))
    }

    /// Signed ∂(input)/∂θ up to a positive factor: (−1)^(conjugate points) |measure|.
    fn slope(&self, theta: f64) -> Result<f64, SolveError> {
        let (p, sol) = self.at(theta)?;
        let sign = if sol.stability().count() % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        Ok(sign * p.measure.abs())
    }
}

/// Traces every equilibrium of `config` as tube `tube`'s rotation input (of the kind the
/// configuration uses) runs over a full turn, the other inputs fixed, by stepping tube K's
/// tip angle relative to the other tube's over one period in `points` steps from the
/// equilibrium the solver returns for `config`. Folds (zeros of ∂r/∂x, where the stability
/// measure changes sign) are located by bisection. Two present tubes only.
///
/// Under a model other than the torsion model it refuses ([`StabilityError::Model`]).
pub fn branches(
    robot: &Robot,
    config: &Configuration,
    tube: usize,
    points: usize,
    model: &Model,
    options: &SolverOptions,
) -> Result<Branches, StabilityError> {
    torsion_only(model, "branches")?;
    unkeyed(robot, "branches")?;
    config.validate(robot, "").map_err(SolveError::from)?;
    let present: Vec<usize> = (0..robot.len())
        .filter(|&i| config.extension[i] > 0.0)
        .collect();
    if present.len() != 2 || !present.contains(&tube) {
        return Err(StabilityError::Unsupported(format!(
            "branches: traced for two present tubes, tube {} among them; this configuration has \
             {} present tube(s){}",
            tube + 1,
            present.len(),
            if present.contains(&tube) {
                ""
            } else {
                " and tube K is retracted"
            }
        )));
    }
    if points < 2 {
        return Err(StabilityError::Unsupported(format!(
            "branches: points must be at least 2, got {points}"
        )));
    }
    let other = present[0] + present[1] - tube;
    let start = crate::mechanics::torsion::solve(robot, config, options)?;
    let tips = start.tip_angles();
    let theta0 = tips[tube].unwrap_or(0.0) - tips[other].unwrap_or(0.0);
    let curve = Curve {
        robot,
        config,
        options,
        k: tube,
        other,
        other_input: config.rotation.values()[other],
    };
    let thetas: Vec<f64> = (0..points)
        .map(|i| theta0 + TAU * i as f64 / points as f64)
        .collect();
    let evaluated: Vec<Result<(BranchPoint, f64), SolveError>> =
        crate::numerics::parallel::map(&thetas, |&th| {
            let (p, sol) = curve.at(th)?;
            let sign = if sol.stability().count() % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let slope = sign * p.measure.abs();
            Ok((p, slope))
        });
    let mut pts = Vec::with_capacity(points);
    let mut slopes = Vec::with_capacity(points);
    for r in evaluated {
        let (p, s) = r?;
        pts.push(p);
        slopes.push(s);
    }
    unwrap_rotations(&curve, &thetas, &slopes, &mut pts)?;
    let folds = find_folds(&curve, &thetas, &slopes, &pts)?;
    let snaps = find_snaps(&curve, &thetas, &slopes, &pts, &folds)?;
    Ok(Branches {
        tube,
        points: pts,
        folds: folds.into_iter().map(|(_, f)| f).collect(),
        snaps,
    })
}

/// Largest predicted change of the input (rad) over an interval taken without subdividing it.
const SAFE_INCREMENT: f64 = 0.5;
/// Most halvings of an interval when unwrapping the input.
const MAX_HALVINGS: usize = 12;

impl Curve<'_> {
    /// The raw input and signed slope at θ.
    fn input_and_slope(&self, theta: f64) -> Result<(f64, f64), SolveError> {
        let (p, sol) = self.at(theta)?;
        let sign = if sol.stability().count() % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        Ok((p.rotation, sign * p.measure.abs()))
    }

    /// The continuous change of tube K's input from θ = `a` to `b`, given the raw inputs
    /// (known up to whole turns) and slopes d(input)/dθ at both ends: the wrapped difference
    /// nearest to the trapezoidal prediction h(s_a + s_b)/2, the interval halved (with new
    /// evaluations) until the prediction is below [`SAFE_INCREMENT`].
    #[allow(clippy::too_many_arguments)]
    fn increment(
        &self,
        a: f64,
        b: f64,
        ra: f64,
        rb: f64,
        sa: f64,
        sb: f64,
        depth: usize,
    ) -> Result<f64, SolveError> {
        let h = b - a;
        if h.abs() * sa.abs().max(sb.abs()) <= SAFE_INCREMENT || depth >= MAX_HALVINGS {
            let predicted = 0.5 * h * (sa + sb);
            let d = rb - ra;
            return Ok(d - TAU * ((d - predicted) / TAU).round());
        }
        let m = 0.5 * (a + b);
        let (rm, sm) = self.input_and_slope(m)?;
        Ok(self.increment(a, m, ra, rm, sa, sm, depth + 1)?
            + self.increment(m, b, rm, rb, sm, sb, depth + 1)?)
    }
}

/// Makes tube K's input continuous along the curve ([`Curve::increment`] between
/// neighbours), starting from the first point's value.
fn unwrap_rotations(
    curve: &Curve<'_>,
    thetas: &[f64],
    slopes: &[f64],
    pts: &mut [BranchPoint],
) -> Result<(), SolveError> {
    let raw: Vec<f64> = pts.iter().map(|p| p.rotation).collect();
    let increments: Vec<Result<f64, SolveError>> =
        crate::numerics::parallel::map_range(1..pts.len(), |i| {
            curve.increment(
                thetas[i - 1],
                thetas[i],
                raw[i - 1],
                raw[i],
                slopes[i - 1],
                slopes[i],
                0,
            )
        });
    for (i, d) in increments.into_iter().enumerate() {
        pts[i + 1].rotation = pts[i].rotation + d?;
    }
    Ok(())
}

/// Folds between neighbouring points where the slope changes sign (the closing interval from
/// the last point back to the first included), by bisection in θ; returned with their θ.
fn find_folds(
    curve: &Curve<'_>,
    thetas: &[f64],
    slopes: &[f64],
    pts: &[BranchPoint],
) -> Result<Vec<(f64, Fold)>, SolveError> {
    let n = thetas.len();
    let mut folds = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b) = (thetas[i], if j == 0 { thetas[0] + TAU } else { thetas[j] });
        let (sa, sb) = (slopes[i], slopes[j]);
        if sa == 0.0 || sa.signum() == sb.signum() {
            continue;
        }
        let (mut lo, mut hi) = (a, b);
        for _ in 0..50 {
            let m = 0.5 * (lo + hi);
            if curve.slope(m)?.signum() == sa.signum() {
                lo = m;
            } else {
                hi = m;
            }
        }
        let theta_f = 0.5 * (lo + hi);
        let (p, _) = curve.at(theta_f)?;
        let (rf, sf) = curve.input_and_slope(theta_f)?;
        let raw_i = curve.at(a)?.0.rotation;
        let rotation = pts[i].rotation + curve.increment(a, theta_f, raw_i, rf, sa, sf, 0)?;
        folds.push((
            0.5 * (lo + hi),
            Fold {
                rotation,
                tip_angles: p.tip_angles,
            },
        ));
    }
    Ok(folds)
}

/// For each fold that ends a stable stretch, the first stable point beyond it along the curve
/// (the curve continued periodically: θ + 2π has the input + 2π) whose input equals the fold's
/// up to whole turns, located by bisection in θ.
fn find_snaps(
    curve: &Curve<'_>,
    thetas: &[f64],
    slopes: &[f64],
    pts: &[BranchPoint],
    folds: &[(f64, Fold)],
) -> Result<Vec<SnapThrough>, SolveError> {
    let n = pts.len();
    let period = TAU / n as f64;
    let theta0 = thetas[0];
    // Point j of the periodic continuation (any integer j): (θ, input, slope, stable).
    let ext = |j: isize| {
        let (q, r) = (j.div_euclid(n as isize), j.rem_euclid(n as isize) as usize);
        let turn = TAU * q as f64;
        (
            thetas[r] + turn,
            pts[r].rotation + turn,
            slopes[r],
            pts[r].stable,
        )
    };
    let mut out = Vec::new();
    for (fi, (theta_f, fold)) in folds.iter().enumerate() {
        let i = ((theta_f - theta0) / period).floor() as isize;
        let (before, after) = (ext(i).3, ext(i + 1).3);
        if before == after {
            continue;
        }
        let forward = before;
        let level = fold.rotation;
        let (fp, _) = curve.at(*theta_f)?;
        for step in 1..=n as isize {
            let (ja, jb) = if forward {
                (i + step, i + step + 1)
            } else {
                (i - step, i - step + 1)
            };
            let (ta, ra, sa, st_a) = ext(ja);
            let (tb, rb, _, st_b) = ext(jb);
            if !(st_a && st_b) {
                continue;
            }
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            let k = ((lo - level) / TAU).ceil();
            let target = level + TAU * k;
            if !(target > lo && target < hi) {
                continue;
            }
            // Bisection on the continuous input between the two points.
            let raw_a = curve.at(ta)?.0.rotation;
            let (mut x0, mut x1) = (ta, tb);
            let below_at_a = ra < target;
            for _ in 0..50 {
                let m = 0.5 * (x0 + x1);
                let (rm, sm) = curve.input_and_slope(m)?;
                let r = ra + curve.increment(ta, m, raw_a, rm, sa, sm, 0)?;
                if (r < target) == below_at_a {
                    x0 = m;
                } else {
                    x1 = m;
                }
            }
            let (to, _) = curve.at(0.5 * (x0 + x1))?;
            out.push(SnapThrough {
                fold: fi,
                rotation: level,
                tip_jump: (to.tip_position - fp.tip_position).norm(),
                to_tip_angles: to.tip_angles,
            });
            break;
        }
    }
    Ok(out)
}
