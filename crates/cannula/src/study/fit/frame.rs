//! From the fitted curve to the tube's precurvature: its arc length, its curvature vector in
//! a rotation-minimising (Bishop) frame, and the profile samples.
//!
//! A free untwisted tube (u*_z = 0) has R′ = R[u*]×, p′ = R e₃ (eq. 1), so its material
//! frame [d₁ d₂ d₃] is a Bishop frame of its centreline: d₃ = T, d₁′ = −u*_y T, d₂′ = u*_x T,
//! and its curvature vector is T′ = u*_y d₁ − u*_x d₂. Hence (eq. F5)
//!
//! u*_x = −k·d₂,  u*_y = k·d₁,  k = dT/dλ = (x″ − (x″·T) T) / |x′|²,
//!
//! with λ the curve's arc length. The frame is carried along the curve by the double
//! reflection method (Wang, Jüttler, Zheng & Liu 2008), fourth-order accurate in the step.

use nalgebra::Vector3;

use super::band::Band;
use super::bspline::{Spline, GAUSS3};
use crate::geometry::sample_arc_length;

/// Steps of the arc-length table and of the frame per knot interval.
const STEPS_PER_INTERVAL: usize = 8;

/// The arc length λ(t) of the fitted curve, tabulated at fine steps of its parameter t.
pub(super) struct ArcLength<'a> {
    spline: &'a Spline,
    /// The table's parameters t_j, uniform from 0 to L.
    t: Vec<f64>,
    /// λ(t_j).
    lambda: Vec<f64>,
}

impl<'a> ArcLength<'a> {
    /// The table of `spline`, by three-point Gauss–Legendre on each step.
    pub(super) fn new(spline: &'a Spline, length: f64) -> ArcLength<'a> {
        let steps = spline.knots.intervals() * STEPS_PER_INTERVAL;
        let t: Vec<f64> = (0..=steps)
            .map(|j| sample_arc_length(length, j, steps + 1))
            .collect();
        let mut lambda = Vec::with_capacity(t.len());
        lambda.push(0.0);
        for w in t.windows(2) {
            let last = lambda[lambda.len() - 1];
            lambda.push(last + speed_integral(spline, w[0], w[1]));
        }
        ArcLength { spline, t, lambda }
    }

    /// The curve's whole length Λ (m).
    pub(super) fn total(&self) -> f64 {
        self.lambda[self.lambda.len() - 1]
    }

    /// The table's parameters.
    pub(super) fn steps(&self) -> &[f64] {
        &self.t
    }

    /// λ(t).
    pub(super) fn at(&self, t: f64) -> f64 {
        let j = self
            .t
            .partition_point(|&x| x <= t)
            .clamp(1, self.t.len() - 1)
            - 1;
        self.lambda[j] + speed_integral(self.spline, self.t[j], t.clamp(self.t[j], self.t[j + 1]))
    }

    /// The parameter t with λ(t) = `lambda` (clamped to the curve), by Newton's method from
    /// the table's step that holds it.
    pub(super) fn param(&self, lambda: f64) -> f64 {
        let lambda = lambda.clamp(0.0, self.total());
        let j = self.lambda.partition_point(|&x| x <= lambda);
        let j = j.clamp(1, self.t.len() - 1) - 1;
        let (a, b) = (self.t[j], self.t[j + 1]);
        let span = self.lambda[j + 1] - self.lambda[j];
        let mut t = if span > 0.0 {
            a + (b - a) * (lambda - self.lambda[j]) / span
        } else {
            a
        };
        for _ in 0..8 {
            let f = self.lambda[j] + speed_integral(self.spline, a, t) - lambda;
            let speed = self.spline.eval(t)[1].norm();
            if speed <= 0.0 {
                break;
            }
            let step = f / speed;
            t = (t - step).clamp(a, b);
            if step.abs() <= 1e-15 * (b - a) {
                break;
            }
        }
        t
    }
}

/// ∫_a^b |x′(t)| dt by three-point Gauss–Legendre.
fn speed_integral(spline: &Spline, a: f64, b: f64) -> f64 {
    let half = 0.5 * (b - a);
    GAUSS3
        .iter()
        .map(|(x, w)| w * half * spline.eval(a + half * (1.0 + x))[1].norm())
        .sum()
}

/// A point of the curve with its tangent and the first Bishop vector d₁.
struct Carried {
    t: f64,
    x: Vector3<f64>,
    tangent: Vector3<f64>,
    d1: Vector3<f64>,
}

impl Carried {
    /// The start of the curve, with d₁ the unit vector ⟂ T closest to the axis T is least
    /// along.
    fn start(spline: &Spline) -> Carried {
        let [x, dx, ..] = spline.eval(0.0);
        let tangent = dx.normalize();
        let axis = (0..3)
            .map(|i| Vector3::ith(i, 1.0))
            .min_by(|a, b| a.dot(&tangent).abs().total_cmp(&b.dot(&tangent).abs()))
            .unwrap_or_else(Vector3::x);
        let d1 = (axis - tangent * axis.dot(&tangent)).normalize();
        Carried {
            t: 0.0,
            x,
            tangent,
            d1,
        }
    }

    /// Carries the frame to parameter `t` by one double reflection.
    fn step(&mut self, spline: &Spline, t: f64) {
        let [x, dx, ..] = spline.eval(t);
        let tangent = dx.normalize();
        let v1 = x - self.x;
        let c1 = v1.norm_squared();
        let (mut r, mut tl) = (self.d1, self.tangent);
        if c1 > 0.0 {
            r -= v1 * (2.0 / c1 * v1.dot(&r));
            tl -= v1 * (2.0 / c1 * v1.dot(&tl));
        }
        let v2 = tangent - tl;
        let c2 = v2.norm_squared();
        if c2 > 0.0 {
            r -= v2 * (2.0 / c2 * v2.dot(&r));
        }
        // Keep d₁ a unit vector ⟂ T against rounding.
        self.d1 = (r - tangent * r.dot(&tangent)).normalize();
        (self.t, self.x, self.tangent) = (t, x, tangent);
    }

    /// [u*_x, u*_y, 0] here, eq. F5.
    fn precurvature(&self, spline: &Spline) -> Vector3<f64> {
        let [_, dx, ddx, _] = spline.eval(self.t);
        let k = (ddx - self.tangent * ddx.dot(&self.tangent)) / dx.norm_squared();
        let d2 = self.tangent.cross(&self.d1);
        Vector3::new(-k.dot(&d2), k.dot(&self.d1), 0.0)
    }
}

/// u* = [u*_x, u*_y, 0] at the increasing parameters `at` (within [0, L]), the frame
/// carried through the arc-length table's steps and these parameters in order.
pub(super) fn precurvature_at(arc: &ArcLength, at: &[f64]) -> Vec<Vector3<f64>> {
    let spline = arc.spline;
    let mut carried = Carried::start(spline);
    let mut steps = arc.steps().iter().copied().skip(1).peekable();
    at.iter()
        .map(|&t| {
            while let Some(s) = steps.next_if(|&s| s < t) {
                carried.step(spline, s);
            }
            if t > carried.t {
                carried.step(spline, t);
            }
            carried.precurvature(spline)
        })
        .collect()
}

/// The profile samples: at `count` ≥ 2 equally spaced σ_k = k L/(count − 1) (the
/// tube's arc length, λ = σ Λ/L on the curve), the values u_k whose linear interpolant is
/// the L² projection of the curve's u*(σ): Σ_l M_kl u_l = ∫ u*(σ) φ_k(σ) dσ (eq. F6) with
/// the hat functions φ_k and their mass matrix M. The interpolant then has the curve's
/// mean curvature over every piece, so its shape error does not build up along the tube.
pub(super) fn profile_samples(
    arc: &ArcLength,
    length: f64,
    count: usize,
) -> (Vec<f64>, Vec<Vector3<f64>>) {
    let sigma: Vec<f64> = (0..count)
        .map(|k| sample_arc_length(length, k, count))
        .collect();
    let scale = arc.total() / length;
    let nodes: Vec<(usize, f64, f64)> = (0..count - 1)
        .flat_map(|k| {
            let (a, b) = (sigma[k], sigma[k + 1]);
            let half = 0.5 * (b - a);
            GAUSS3.map(|(x, w)| (k, a + half * (1.0 + x), w * half))
        })
        .collect();
    let params: Vec<f64> = nodes
        .iter()
        .map(|&(_, s, _)| arc.param(s * scale))
        .collect();
    let u = precurvature_at(arc, &params);
    let mut mass = Band::zeros(count, 1);
    let mut rhs = vec![Vector3::zeros(); count];
    for k in 0..count - 1 {
        let h = sigma[k + 1] - sigma[k];
        mass.add(k, k, h / 3.0);
        mass.add(k, k + 1, h / 6.0);
        mass.add(k + 1, k + 1, h / 3.0);
    }
    for (&(k, s, w), uq) in nodes.iter().zip(&u) {
        let phi = (sigma[k + 1] - s) / (sigma[k + 1] - sigma[k]);
        rhs[k] += uq * (w * phi);
        rhs[k + 1] += uq * (w * (1.0 - phi));
    }
    if let Some(f) = mass.ldl() {
        f.solve(&mut rhs);
    }
    (sigma, rhs)
}

/// Turns the samples' [u*_x, u*_y] about z so that the largest sample points along +x: the
/// material x axis is the direction the tube bends most (a planar tube gets u*_y ≈ 0, as in
/// the constant form u* = [κ, 0, τ]). The Bishop frame is defined up to such a turn.
pub(super) fn align_to_largest(u: &mut [Vector3<f64>]) {
    let Some(big) = u
        .iter()
        .max_by(|a, b| a.xy().norm().total_cmp(&b.xy().norm()))
        .copied()
    else {
        return;
    };
    if big.xy().norm() == 0.0 {
        return;
    }
    let (s, c) = big.y.atan2(big.x).sin_cos();
    for v in u.iter_mut() {
        *v = Vector3::new(c * v.x + s * v.y, c * v.y - s * v.x, 0.0);
    }
}
