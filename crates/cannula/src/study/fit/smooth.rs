//! The smoothing of the fit: the length S that sets eq. F1's λ, and its automatic choice by
//! generalised cross-validation.
//!
//! With n points over the length L, eq. F1 is, for a smooth distribution of points,
//! (n/L) ∫ |x − P|² dt + λ ∫ |x‴|² dt, which passes a wiggle of wavenumber ω (rad/m) of the
//! points by the factor 1/(1 + (ω S)⁶) when λ = (n/L) S⁶ (eq. F3). So S (m) is the length
//! below which the points' wiggles are taken as noise: a wiggle with ω = 1/S is halved, one
//! ten times longer kept to 1e-6, one three times shorter removed to 0.14 %.

use nalgebra::Vector3;

use super::bspline::{Design, Knots, Spline};

/// Most knot intervals of the fit (so at most 505 basis functions).
pub const MAX_INTERVALS: usize = 500;
/// Trial smoothing lengths of the coarse search, log-spaced.
const COARSE_TRIALS: usize = 32;
/// Golden-section steps that refine the coarse search's best trial.
const REFINE_STEPS: usize = 30;
/// λ is at least this fraction of tr G / tr Q, so that the fit stays unique where a knot
/// interval holds few points.
const LAMBDA_FLOOR: f64 = 1e-12;

/// How smooth the fitted curve is.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Smoothing {
    /// S chosen by generalised cross-validation (GCV): the S that minimises
    /// V(S) = (RSS/3n) / (1 − tr H/n)² (eq. F4), where H is the fit's hat matrix (P ↦ x(t)).
    Auto,
    /// A given smoothing length S ≥ 0 (m), eq. F3; 0 fits as closely as the spline can.
    Length(f64),
}

/// A fitted curve with its smoothing.
#[derive(Debug, Clone)]
pub(super) struct Fitted {
    /// The curve x(t), t ∈ [0, L].
    pub spline: Spline,
    /// The smoothing length S used (m).
    pub smoothing: f64,
    /// The effective number of parameters tr H per coordinate.
    pub dof: f64,
    /// The residual sum Σ_i |x(t_i) − P_i|² (m²).
    pub rss: f64,
}

/// Number of knot intervals for `n` points: one for every two points, at most
/// [`MAX_INTERVALS`] (the curve's finest detail is then about two point spacings or L/500).
pub(super) fn intervals(n: usize) -> usize {
    (n / 2).clamp(1, MAX_INTERVALS)
}

/// λ of eq. F3 for smoothing `s` with `n` points over `length`, floored.
fn lambda(design: &Design, s: f64, n: usize, length: f64) -> f64 {
    let floor = LAMBDA_FLOOR * design.gram.trace() / design.penalty.trace();
    (n as f64 / length * s.powi(6)).max(floor)
}

/// The fit with smoothing `s`, and its GCV score (eq. F4; infinite when the fit has as many
/// parameters as points).
fn trial(design: &Design, p: &[Vector3<f64>], s: f64, length: f64) -> Option<(f64, Fitted)> {
    let n = p.len();
    let (spline, inverse) = design.solve(lambda(design, s, n, length))?;
    let rss = design.residual_sum(&spline.coefficients, p);
    let dof = inverse.trace_of_product(&design.gram);
    let free = 1.0 - dof / n as f64;
    let score = if free > 0.5 / n as f64 {
        rss / (3 * n) as f64 / (free * free)
    } else {
        f64::INFINITY
    };
    let fitted = Fitted {
        spline,
        smoothing: s,
        dof,
        rss,
    };
    Some((score, fitted))
}

/// Fits the points `p` at parameters `t` (on [0, `length`]) with the given smoothing.
/// `None` if no trial fit can be solved (the points do not determine a curve).
pub(super) fn fit(
    t: &[f64],
    p: &[Vector3<f64>],
    length: f64,
    smoothing: Smoothing,
) -> Option<Fitted> {
    let knots = Knots::uniform(length, intervals(p.len()));
    let spacing = length / knots.intervals() as f64;
    let design = Design::new(knots, t, p);
    match smoothing {
        Smoothing::Length(s) => trial(&design, p, s, length).map(|(_, f)| f),
        Smoothing::Auto => search(&design, p, length, spacing),
    }
}

/// The GCV search: log-spaced trials of S from a twentieth of the knot spacing to half the
/// length, then golden-section steps (in log S) between the best trial's neighbours.
fn search(design: &Design, p: &[Vector3<f64>], length: f64, spacing: f64) -> Option<Fitted> {
    let (lo, hi) = ((spacing / 20.0).ln(), (0.5 * length).ln());
    let at = |k: usize| lo + (hi - lo) * k as f64 / (COARSE_TRIALS - 1) as f64;
    let score = |x: f64| trial(design, p, x.exp(), length);
    let trials: Vec<(f64, Option<(f64, Fitted)>)> =
        (0..COARSE_TRIALS).map(|k| (at(k), score(at(k)))).collect();
    let best = trials
        .iter()
        .enumerate()
        .filter_map(|(k, (_, r))| r.as_ref().map(|(v, _)| (k, *v)))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)?;
    let (mut a, mut b) = (
        at(best.saturating_sub(1)),
        at((best + 1).min(COARSE_TRIALS - 1)),
    );
    let mut chosen = trials.into_iter().nth(best)?.1?;
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..REFINE_STEPS {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        let (fc, fd) = (score(c), score(d));
        let value = |r: &Option<(f64, Fitted)>| r.as_ref().map_or(f64::INFINITY, |r| r.0);
        let (vc, vd) = (value(&fc), value(&fd));
        if vc <= vd {
            b = d;
            keep_better(&mut chosen, fc);
        } else {
            a = c;
            keep_better(&mut chosen, fd);
        }
    }
    Some(chosen.1)
}

/// Replaces `chosen` by `candidate` if that has a lower score.
fn keep_better(chosen: &mut (f64, Fitted), candidate: Option<(f64, Fitted)>) {
    if let Some(c) = candidate {
        if c.0 < chosen.0 {
            *chosen = c;
        }
    }
}
