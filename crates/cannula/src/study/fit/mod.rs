//! From a measured tube to an input: the precurvature profile of a tube whose free
//! (unloaded) centreline was measured (docs/tube-from-shape.md;
//! `cannula tube-from-shape`).
//!
//! Given points P_1 … P_n along the centreline from the proximal end, in any frame, and the
//! tube's length L, [`fit_profile`]:
//! 1. parametrises the points by their cumulative chord length scaled to L, t_i ∈ [0, L];
//! 2. fits them by a quintic B-spline x(t) with a third-derivative penalty, eq. F1
//!    (`bspline`), whose smoothing length S is given or chosen by generalised
//!    cross-validation (`smooth`, eq. F3–F4), and corrects the parameters to the points'
//!    feet on the fit, fitting again (`param`); estimates the points' noise σ̂ and so the
//!    noise it leaves in u* (eq. F7);
//! 3. takes its curvature vector in a rotation-minimising (Bishop) frame, which is the
//!    material frame of an untwisted tube, u* = [u*_x, u*_y, 0] (`frame`, eq. F5), at the
//!    tube's arc length σ = L λ/Λ (λ the curve's arc length, Λ its whole length);
//! 4. samples it at K equally spaced σ as the L² projection onto the profile's
//!    piecewise-linear form (eq. F6), the material x axis along the largest curvature;
//! 5. solves the free tube of that profile (extension L, rotation 0) with the torsion model
//!    and measures the points' distances from it after the best rigid alignment (`align`).
//!
//! Pure data in and out: the points and options in, a [`Profile`], its residual and any
//! warnings out.

mod align;
mod band;
mod bspline;
mod frame;
mod param;
mod points;
mod smooth;

use nalgebra::Vector3;

pub use align::Residual;
pub use points::{MAX_TURN_DEGREES, MIN_POINTS, REPEAT_FRACTION, STRIDE_NOISES};
pub use smooth::{Smoothing, MAX_INTERVALS};

use crate::mechanics::{SolveError, SolverOptions};
use crate::model::{ModelError, Precurvature, Profile};
use crate::{Configuration, Robot, Solution, Tube};

/// A measured length further than this fraction from the tube's length is warned about.
pub const LENGTH_WARNING: f64 = 0.01;
/// A measured length further than this fraction from the tube's length is refused.
pub const LENGTH_REFUSAL: f64 = 0.10;
/// Fewest profile samples.
pub const MIN_SAMPLES: usize = 5;
/// Most parameter-correction passes (each a fit); they stop sooner once no parameter moves
/// by more than [`SETTLED`] times the length.
pub const MAX_PASSES: usize = 3;
/// See [`MAX_PASSES`].
pub const SETTLED: f64 = 1e-9;

/// What a fit is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The tube's length L (m).
    pub length: f64,
    /// The smoothing of the fitted curve.
    pub smoothing: Smoothing,
}

/// A fitted precurvature profile and how well it reproduces the points.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileFit {
    /// The profile: K samples of u* = [u*_x, u*_y, 0] at σ_k = k L/(K − 1).
    pub profile: Profile,
    /// The smoothing length S used (m), given or chosen.
    pub smoothing: f64,
    /// Whether S was chosen by generalised cross-validation.
    pub automatic: bool,
    /// The fit's effective number of parameters per coordinate, tr H (between 3 and the
    /// number of basis functions): about L/S for a strong smoothing.
    pub effective_parameters: f64,
    /// The length Λ of the fitted centreline (m).
    pub measured_length: f64,
    /// σ̂, the noise of one coordinate of the points estimated from the fit (m):
    /// √(RSS / (2 (n − tr H))), the residuals being across the curve (two of three
    /// coordinates) once the parameters are corrected.
    pub noise: f64,
    /// The RMS of the noise that σ̂ leaves in [u*_x, u*_y] (1/m), eq. F7:
    /// σ̂ √(2h/(18 S⁵)) with h = L/n, the fit's smoothing bias not included; `None` when S
    /// is below the knot spacing, where the spline's knots, not S, limit the fit's detail
    /// and eq. F7 does not hold.
    pub precurvature_noise: Option<f64>,
    /// Parameter-correction passes made.
    pub passes: usize,
    /// Distances of the points from the profile's free shape.
    pub residual: Residual,
    /// What the caller should be told.
    pub warnings: Vec<FitWarning>,
}

/// Something about a fit worth telling, that does not stop it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitWarning {
    /// The fitted centreline's length is more than [`LENGTH_WARNING`] off the tube's.
    #[error(
        "the points' centreline is {measured} m long, {:.1} % off the tube's length {given} m; \
         the profile takes the curvature measured at the same fraction of the length",
        100.0 * (measured - given) / given
    )]
    Length {
        /// The fitted centreline's length Λ (m).
        measured: f64,
        /// The tube's length L (m).
        given: f64,
    },
}

/// Why points cannot be fitted. Errors about one point say which ([`FitError::point`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// The tube's length is not a positive finite number.
    #[error("the tube's length must be a positive finite number (m), got {value}")]
    Length {
        /// The length given.
        value: f64,
    },
    /// The smoothing length is not a finite number ≥ 0.
    #[error("the smoothing must be a finite length ≥ 0 (m) or automatic, got {value}")]
    Smoothing {
        /// The smoothing given.
        value: f64,
    },
    /// Fewer than [`MIN_POINTS`] points.
    #[error("a fit needs at least {MIN_POINTS} points, got {count}")]
    TooFewPoints {
        /// The number of points.
        count: usize,
    },
    /// A coordinate that is NaN or infinite.
    #[error("point {}: `{axis}` must be a finite number, got {value}", point + 1)]
    NotFinite {
        /// The point (0-based).
        point: usize,
        /// Its coordinate: `x`, `y` or `z`.
        axis: &'static str,
        /// The value.
        value: f64,
    },
    /// A point that repeats the one before it.
    #[error(
        "point {} repeats point {} ({distance:e} m from it, the points' mean spacing being \
         {mean_spacing:e} m): the points must follow each other along the tube",
        point + 1,
        point
    )]
    Repeated {
        /// The point (0-based).
        point: usize,
        /// Its distance from the one before (m).
        distance: f64,
        /// The mean distance between consecutive points (m).
        mean_spacing: f64,
    },
    /// The centreline turns back on itself at a point.
    #[error(
        "point {}: the centreline turns by {angle_degrees:.0}° there, between the chords to \
         the points {stride} places before and after it (more than {MAX_TURN_DEGREES}°): the points \
         must be in order along the tube, from its proximal end",
        point + 1
    )]
    TurnsBack {
        /// The point (0-based) where it turns.
        point: usize,
        /// The angle between the chords before and after it (degrees).
        angle_degrees: f64,
        /// The stride k of the chords (points), longer than one where the noise is heavy
        /// against the spacing.
        stride: usize,
    },
    /// The fitted centreline's length is more than [`LENGTH_REFUSAL`] off the tube's.
    #[error(
        "the points' centreline is {measured} m long, far from the tube's length {given} m \
         (more than {}% off): are the points in metres, and do they cover the whole tube?",
        100.0 * LENGTH_REFUSAL
    )]
    LengthMismatch {
        /// The fitted centreline's length Λ (m).
        measured: f64,
        /// The tube's length L (m).
        given: f64,
    },
    /// The fit's equations are singular: the points do not determine a curve.
    #[error("the points do not determine a curve (the fit's equations are singular)")]
    NoCurve,
    /// The fitted profile is not a valid tube (docs/limits.md).
    #[error("the fitted profile is not a valid tube: {0}")]
    Model(#[source] ModelError),
    /// The fitted profile's free shape could not be solved.
    #[error("the fitted profile's free shape could not be solved: {0}")]
    Solve(#[source] SolveError),
}

impl FitError {
    /// The point (0-based) an error is about, if it is about one.
    pub fn point(&self) -> Option<usize> {
        match self {
            FitError::NotFinite { point, .. }
            | FitError::Repeated { point, .. }
            | FitError::TurnsBack { point, .. } => Some(*point),
            _ => None,
        }
    }
}

/// Fits the precurvature profile of a tube of length `options.length` whose free centreline
/// passes through `points` (from the proximal end, any frame); see the module's steps.
pub fn fit_profile(points: &[Vector3<f64>], options: &FitOptions) -> Result<ProfileFit, FitError> {
    let length = options.length;
    if !(length > 0.0 && length.is_finite()) {
        return Err(FitError::Length { value: length });
    }
    if let Smoothing::Length(s) = options.smoothing {
        if !(s >= 0.0 && s.is_finite()) {
            return Err(FitError::Smoothing { value: s });
        }
    }
    let t = points::parameters(points, length)?;
    let (fitted, t, passes) = corrected_fit(points, t, length, options.smoothing)?;
    let n = points.len() as f64;
    let noise = (fitted.rss / (2.0 * (n - fitted.dof)).max(f64::MIN_POSITIVE)).sqrt();
    let arc = frame::ArcLength::new(&fitted.spline, length);
    let measured = arc.total();
    let warnings = check_length(measured, length)?;
    let count = sample_count(points.len(), fitted.smoothing, length);
    let (arc_length, mut precurvature) = frame::profile_samples(&arc, length, count);
    frame::align_to_largest(&mut precurvature);
    let profile = Profile {
        arc_length,
        precurvature,
    };
    let shape = free_shape(&profile, length)?;
    let residual = align::residual(points, &shape, t);
    Ok(ProfileFit {
        profile,
        smoothing: fitted.smoothing,
        automatic: options.smoothing == Smoothing::Auto,
        effective_parameters: fitted.dof,
        measured_length: measured,
        noise,
        precurvature_noise: (fitted.smoothing >= length / smooth::intervals(points.len()) as f64)
            .then(|| precurvature_noise(noise, length / n, fitted.smoothing)),
        passes,
        residual,
        warnings,
    })
}

/// The fit of the points from their chord-length parameters `t`, with the parameters
/// corrected to the feet on each fit (`param`) and fitted again, at most [`MAX_PASSES`]
/// times; returns the last fit, the parameters it was made with and the passes made.
fn corrected_fit(
    points: &[Vector3<f64>],
    mut t: Vec<f64>,
    length: f64,
    smoothing: Smoothing,
) -> Result<(smooth::Fitted, Vec<f64>, usize), FitError> {
    let mut fitted = smooth::fit(&t, points, length, smoothing).ok_or(FitError::NoCurve)?;
    for pass in 1..=MAX_PASSES {
        let next = param::corrected(&fitted.spline, points, &t, length);
        let moved = next
            .iter()
            .zip(&t)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        t = next;
        fitted = smooth::fit(&t, points, length, smoothing).ok_or(FitError::NoCurve)?;
        if moved <= SETTLED * length {
            return Ok((fitted, t, pass));
        }
    }
    Ok((fitted, t, MAX_PASSES))
}

/// Eq. F7: the RMS noise of [u*_x, u*_y] (1/m) that a noise `sigma` (m) of each coordinate
/// of points spaced `h` leaves after the smoothing `s`: each component across the curve is
/// x″ of the noise passed by 1/(1 + (ωS)⁶), of variance
/// (σ²h/2π) ∫ ω⁴/(1 + (ωS)⁶)² dω = σ² h/(18 S⁵); two components.
pub fn precurvature_noise(sigma: f64, h: f64, s: f64) -> f64 {
    sigma * (2.0 * h / (18.0 * s.powi(5))).sqrt()
}

/// The length check: refused beyond [`LENGTH_REFUSAL`], warned beyond [`LENGTH_WARNING`].
fn check_length(measured: f64, given: f64) -> Result<Vec<FitWarning>, FitError> {
    let off = (measured - given).abs() / given;
    if off.is_nan() || off > LENGTH_REFUSAL {
        return Err(FitError::LengthMismatch { measured, given });
    }
    Ok(if off > LENGTH_WARNING {
        vec![FitWarning::Length { measured, given }]
    } else {
        Vec::new()
    })
}

/// K, the number of profile samples: a spacing of half the larger of the smoothing length S
/// and the knot spacing L/J (the fit has no detail finer than either), between
/// [`MIN_SAMPLES`] and the number of points.
pub fn sample_count(points: usize, smoothing: f64, length: f64) -> usize {
    let knot_spacing = length / smooth::intervals(points) as f64;
    let spacing = 0.5 * smoothing.max(knot_spacing);
    let k = (length / spacing).ceil() as usize + 1;
    k.clamp(MIN_SAMPLES, points.max(MIN_SAMPLES))
}

/// The free shape of a tube of `length` precurved by `profile`: extended by its length at
/// rotation 0, so that p(0) = 0 and R(0) = I. It does not depend on the tube's stiffness
/// (a single tube takes its precurvature, u = u*), so the tube is given EI = GJ = 1.
pub fn free_shape(profile: &Profile, length: f64) -> Result<Solution, FitError> {
    let tube =
        Tube::new(length, 0.0, 1.0, 1.0).with_precurvature(Precurvature::Profile(profile.clone()));
    let robot = Robot::new(vec![tube]).map_err(FitError::Model)?;
    let config = Configuration::with_base_rotation(vec![length], vec![0.0]);
    crate::solve(&robot, &config, &SolverOptions::default()).map_err(FitError::Solve)
}

/// The distances of `points` (any frame) from the free shape of a tube of `length`
/// precurved by `profile`, after the rigid motion that brings them closest (`align`), the
/// points' arc lengths on the shape started from their chord lengths. The residual of a fit
/// is this for the fitted points; for other points (the noise-free ones in a test, a second
/// scan) it says how far the fitted tube is from them.
pub fn shape_residual(
    points: &[Vector3<f64>],
    profile: &Profile,
    length: f64,
) -> Result<Residual, FitError> {
    let t = points::parameters(points, length)?;
    let shape = free_shape(profile, length)?;
    Ok(align::residual(points, &shape, t))
}
