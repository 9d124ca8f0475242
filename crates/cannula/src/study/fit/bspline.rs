//! Quintic B-splines on uniform clamped knots and the penalised least-squares fit of a
//! space curve by them (docs/tube-from-shape.md):
//!
//! minimise Σ_i |x(t_i) − P_i|² + λ ∫₀ᴸ |x‴(t)|² dt  (eq. F1)
//!
//! over the curves x(t) = Σ_j c_j B_j(t). Its normal equations are (G + λ Q) c = Bᵀ P
//! (eq. F2) with the Gram matrix G_jk = Σ_i B_j(t_i) B_k(t_i) and the penalty
//! Q_jk = ∫ B_j‴ B_k‴ dt, both banded with half-bandwidth 5.
//!
//! Why quintic with a third-derivative penalty: the curvature is a second derivative, and a
//! cubic smoothing spline (a second-derivative penalty, as `csaps` fits) has x″ = 0 at both
//! ends, so it would give the tube zero curvature at its tip. The third-derivative penalty
//! leaves x″ free at the ends, and quintics keep the curvature continuous with a continuous
//! derivative.

use nalgebra::Vector3;

use super::band::Band;

/// Degree of the splines.
pub(super) const DEGREE: usize = 5;
/// Non-zero basis functions at a point.
const ORDER: usize = DEGREE + 1;
/// Derivatives evaluated: 0 (value) to 3.
const DERIVATIVES: usize = 3;

/// Values and derivatives 0..=3 of the `ORDER` basis functions B_first … B_first+5 that are
/// non-zero at a point.
pub(super) struct BasisAt {
    /// Index of the first of them.
    pub first: usize,
    /// `d[k][r]`: the k-th derivative of B_{first + r}.
    pub d: [[f64; ORDER]; DERIVATIVES + 1],
}

/// The clamped uniform knot vector of `intervals` equal intervals on [0, `length`]: each end
/// repeated DEGREE + 1 times.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Knots {
    length: f64,
    intervals: usize,
    u: Vec<f64>,
}

impl Knots {
    /// `intervals` ≥ 1 equal intervals on [0, `length`].
    pub(super) fn uniform(length: f64, intervals: usize) -> Knots {
        let mut u = vec![0.0; DEGREE];
        u.extend((0..=intervals).map(|m| {
            if m == intervals {
                length
            } else {
                length * m as f64 / intervals as f64
            }
        }));
        u.extend(std::iter::repeat(length).take(DEGREE));
        Knots {
            length,
            intervals,
            u,
        }
    }

    /// Number of basis functions, `intervals + DEGREE`.
    pub(super) fn count(&self) -> usize {
        self.intervals + DEGREE
    }

    /// The knot interval [a, b] of interval `m`.
    pub(super) fn interval(&self, m: usize) -> (f64, f64) {
        (self.u[DEGREE + m], self.u[DEGREE + m + 1])
    }

    /// Number of knot intervals.
    pub(super) fn intervals(&self) -> usize {
        self.intervals
    }

    /// The knot span of `t` (clamped to [0, length]): the index of the knot interval.
    fn span(&self, t: f64) -> usize {
        let m = (t / self.length * self.intervals as f64).floor();
        let m = if m.is_finite() {
            m.max(0.0) as usize
        } else {
            0
        };
        let mut m = m.min(self.intervals - 1);
        // Rounding at a knot: step to the interval that holds t.
        while m > 0 && t < self.u[DEGREE + m] {
            m -= 1;
        }
        while m + 1 < self.intervals && t >= self.u[DEGREE + m + 1] {
            m += 1;
        }
        m
    }

    /// The basis functions non-zero at `t` and their derivatives up to the third, by the
    /// Cox–de Boor recursion with derivatives (Piegl & Tiller, The NURBS Book, A2.3).
    pub(super) fn basis(&self, t: f64) -> BasisAt {
        let t = t.clamp(0.0, self.length);
        let span = self.span(t) + DEGREE;
        let u = &self.u;
        let p = DEGREE;
        let mut ndu = [[0.0; ORDER]; ORDER];
        let mut left = [0.0; ORDER];
        let mut right = [0.0; ORDER];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = t - u[span + 1 - j];
            right[j] = u[span + j] - t;
            let mut saved = 0.0;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let mut d = [[0.0; ORDER]; DERIVATIVES + 1];
        for (j, v) in d[0].iter_mut().enumerate() {
            *v = ndu[j][p];
        }
        for r in 0..=p {
            derivatives_of(&ndu, r, &mut d);
        }
        let mut factor = p as f64;
        for (k, row) in d.iter_mut().enumerate().skip(1) {
            row.iter_mut().for_each(|v| *v *= factor);
            factor *= (p - k) as f64;
        }
        BasisAt { first: span - p, d }
    }
}

/// The derivatives (unscaled by p!/(p−k)!) of basis function `r` from the triangle `ndu`
/// (A2.3's second part).
fn derivatives_of(ndu: &[[f64; ORDER]; ORDER], r: usize, d: &mut [[f64; ORDER]; DERIVATIVES + 1]) {
    let p = DEGREE as isize;
    let r = r as isize;
    let mut a = [[0.0; ORDER]; 2];
    let (mut s1, mut s2) = (0, 1);
    a[0][0] = 1.0;
    let at = |i: isize, j: isize| ndu[i as usize][j as usize];
    for k in 1..=DERIVATIVES as isize {
        let mut dk = 0.0;
        let rk = r - k;
        let pk = p - k;
        if r >= k {
            a[s2][0] = a[s1][0] / at(pk + 1, rk);
            dk = a[s2][0] * at(rk, pk);
        }
        let j1 = if rk >= -1 { 1 } else { -rk };
        let j2 = if r - 1 <= pk { k - 1 } else { p - r };
        for j in j1..=j2 {
            let ju = j as usize;
            a[s2][ju] = (a[s1][ju] - a[s1][ju - 1]) / at(pk + 1, rk + j);
            dk += a[s2][ju] * at(rk + j, pk);
        }
        if r <= pk {
            let ku = k as usize;
            a[s2][ku] = -a[s1][ku - 1] / at(pk + 1, r);
            dk += a[s2][ku] * at(r, pk);
        }
        d[k as usize][r as usize] = dk;
        std::mem::swap(&mut s1, &mut s2);
    }
}

/// A space curve x(t) = Σ_j c_j B_j(t) on [0, length].
#[derive(Debug, Clone)]
pub(super) struct Spline {
    /// Its knots.
    pub knots: Knots,
    /// Its control points c_j (m).
    pub coefficients: Vec<Vector3<f64>>,
}

impl Spline {
    /// x(t), x′(t), x″(t), x‴(t).
    pub(super) fn eval(&self, t: f64) -> [Vector3<f64>; DERIVATIVES + 1] {
        let b = self.knots.basis(t);
        let mut out = [Vector3::zeros(); DERIVATIVES + 1];
        for (k, o) in out.iter_mut().enumerate() {
            for r in 0..ORDER {
                *o += self.coefficients[b.first + r] * b.d[k][r];
            }
        }
        out
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1], three points (exact to degree 5).
pub(super) const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// The pieces of eq. F2 that do not depend on λ.
pub(super) struct Design {
    /// The knots.
    pub knots: Knots,
    /// G = BᵀB.
    pub gram: Band,
    /// Q, the third-derivative penalty.
    pub penalty: Band,
    /// BᵀP.
    pub rhs: Vec<Vector3<f64>>,
    /// The basis functions non-zero at each point: the first one's index and their values.
    rows: Vec<(usize, [f64; ORDER])>,
}

impl Design {
    /// The design of points `p` at parameters `t` on `knots`.
    pub(super) fn new(knots: Knots, t: &[f64], p: &[Vector3<f64>]) -> Design {
        let m = knots.count();
        let mut gram = Band::zeros(m, DEGREE);
        let mut rhs = vec![Vector3::zeros(); m];
        let mut rows = Vec::with_capacity(t.len());
        for (&ti, pi) in t.iter().zip(p) {
            let b = knots.basis(ti);
            rows.push((b.first, b.d[0]));
            for r in 0..ORDER {
                rhs[b.first + r] += pi * b.d[0][r];
                for s in r..ORDER {
                    gram.add(b.first + r, b.first + s, b.d[0][r] * b.d[0][s]);
                }
            }
        }
        let penalty = penalty(&knots);
        Design {
            knots,
            gram,
            penalty,
            rhs,
            rows,
        }
    }

    /// Σ_i |x(t_i) − P_i|² of a curve on these knots (its coefficients `c`), evaluated
    /// point by point (no cancellation when it is small).
    pub(super) fn residual_sum(&self, c: &[Vector3<f64>], p: &[Vector3<f64>]) -> f64 {
        self.rows
            .iter()
            .zip(p)
            .map(|((first, b), pi)| {
                let x: Vector3<f64> = (0..ORDER).map(|r| c[first + r] * b[r]).sum();
                (x - pi).norm_squared()
            })
            .sum()
    }

    /// The curve of eq. F2 for this λ, or `None` if its matrix is not positive definite.
    pub(super) fn solve(&self, lambda: f64) -> Option<(Spline, Band)> {
        let a = self.gram.plus(lambda, &self.penalty);
        let f = a.ldl()?;
        let mut c = self.rhs.clone();
        f.solve(&mut c);
        if c.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
            return None;
        }
        let spline = Spline {
            knots: self.knots.clone(),
            coefficients: c,
        };
        Some((spline, f.inverse_band()))
    }
}

/// Q_jk = ∫ B_j‴ B_k‴ dt, by three-point Gauss–Legendre on each knot interval (exact: the
/// integrand is a polynomial of degree 4 there).
fn penalty(knots: &Knots) -> Band {
    let mut q = Band::zeros(knots.count(), DEGREE);
    for m in 0..knots.intervals() {
        let (a, b) = knots.interval(m);
        let half = 0.5 * (b - a);
        for (x, w) in GAUSS3 {
            let basis = knots.basis(a + half * (1.0 + x));
            let d3 = &basis.d[3];
            for r in 0..ORDER {
                for s in r..ORDER {
                    q.add(basis.first + r, basis.first + s, w * half * d3[r] * d3[s]);
                }
            }
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_a_partition_of_unity_with_matching_derivatives() {
        let knots = Knots::uniform(0.3, 7);
        for i in 0..=60 {
            let t = 0.3 * i as f64 / 60.0;
            let b = knots.basis(t);
            let sum: f64 = b.d[0].iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "t = {t}: Σ B = {sum}");
            for k in 1..=3 {
                let s: f64 = b.d[k].iter().sum();
                assert!(s.abs() < 1e-6, "t = {t}: Σ B^({k}) = {s}");
            }
            assert!(b.d[0].iter().all(|&v| v >= -1e-15));
        }
        // Each derivative against a central difference of the one below it.
        let h = 1e-6;
        for t in [0.01, 0.0421, 0.15, 0.2999 - 2e-6] {
            let (b, lo, hi) = (knots.basis(t), knots.basis(t - h), knots.basis(t + h));
            assert_eq!((lo.first, hi.first), (b.first, b.first));
            for k in 1..=3 {
                for r in 0..ORDER {
                    let fd = (hi.d[k - 1][r] - lo.d[k - 1][r]) / (2.0 * h);
                    let scale = 1.0 + b.d[k][r].abs();
                    assert!(
                        (fd - b.d[k][r]).abs() < 1e-5 * scale,
                        "t {t} k {k} r {r}: {fd} vs {}",
                        b.d[k][r]
                    );
                }
            }
        }
    }

    #[test]
    fn a_quintic_curve_is_fitted_exactly_and_the_penalty_spares_quadratics() {
        let curve = |t: f64| {
            Vector3::new(
                t,
                0.3 * t * t - 2.0 * t.powi(5),
                1.0 - t.powi(3) + 0.5 * t.powi(4),
            )
        };
        let t: Vec<f64> = (0..40).map(|i| 0.3 * i as f64 / 39.0).collect();
        let p: Vec<Vector3<f64>> = t.iter().map(|&t| curve(t)).collect();
        let design = Design::new(Knots::uniform(0.3, 6), &t, &p);
        let (spline, _) = design.solve(0.0).unwrap();
        for i in 0..=50 {
            let s = 0.3 * i as f64 / 50.0;
            assert!((spline.eval(s)[0] - curve(s)).norm() < 1e-12);
        }
        // A quadratic has no third derivative: the penalty leaves it alone, whatever λ, up
        // to rounding: Q's entries are ~(p³/h³)² h, so λQ c is computed with an error of
        // about ε λ tr Q |c| per entry, which the Gram matrix turns into ε λ (tr Q / tr G)
        // of the curve (here ε tr Q / tr G = 2.9e-7 per unit λ; the error measured at
        // λ = 1e-2 is a fifth of that, the bound ten times it).
        let quad = |t: f64| Vector3::new(t, 2.0 * t * t, -t * t + 0.1);
        let q: Vec<Vector3<f64>> = t.iter().map(|&t| quad(t)).collect();
        let design = Design::new(Knots::uniform(0.3, 6), &t, &q);
        let ratio = design.penalty.trace() / design.gram.trace();
        for lambda in [1e-8, 1e-4, 1e-2] {
            let (spline, _) = design.solve(lambda).unwrap();
            let bound = 1e-13 + 10.0 * f64::EPSILON * lambda * ratio;
            for i in 0..=50 {
                let s = 0.3 * i as f64 / 50.0;
                let e = (spline.eval(s)[0] - quad(s)).norm();
                assert!(e < bound, "λ = {lambda}: {e:e} (bound {bound:e})");
            }
        }
    }
}
