//! Polynomial pieces of dense curves, and a rigorous bound of how far a difference of two
//! such pieces strays from a chord (used by the FTL error of eq. 14 to bound shapes between
//! their samples without a Lipschitz slack).

use nalgebra::Vector3;

/// Coefficients per piece: polynomials of degree up to 7 (the septic Hermite interpolant of
/// the torsion solution, `geometry::hermite`).
pub const PIECE_COEFFICIENTS: usize = 8;

/// Highest degree of a piece.
const DEGREE: usize = PIECE_COEFFICIENTS - 1;

/// One polynomial piece of a dense curve: on s ∈ [`s0`](Self::s0), [`s1`](Self::s1),
/// p(s) = Σₖ `coef[k]`·tᵏ with t = (s − s0)/(s1 − s0) ∈ [0, 1] (k = 0…7; unused higher
/// coefficients zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolynomialPiece {
    /// Start of the piece (arc length, m).
    pub s0: f64,
    /// End of the piece (m), s1 > s0.
    pub s1: f64,
    /// Monomial coefficients in t (m).
    pub coef: [Vector3<f64>; PIECE_COEFFICIENTS],
}

/// A piece prepared for bounding: coefficients in four lanes (x, y, z, 0), 1/(s1 − s0) and
/// the rounding weight Σₖ 2ᵏ|cₖ| (the Taylor shift's coefficient growth for a shift by at
/// most one piece length).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lanes {
    pub s0: f64,
    pub s1: f64,
    inv_h: f64,
    coef: [[f64; 4]; PIECE_COEFFICIENTS],
    /// Σₖ 2ᵏ|cₖ| (m).
    pub weight: f64,
}

impl Lanes {
    /// From a piece; `None` unless s0 < s1 and everything is finite.
    pub fn new(piece: &PolynomialPiece) -> Option<Self> {
        let ok = piece.s0.is_finite()
            && piece.s1.is_finite()
            && piece.s0 < piece.s1
            && piece.coef.iter().all(|c| c.iter().all(|x| x.is_finite()));
        if !ok {
            return None;
        }
        let mut coef = [[0.0; 4]; PIECE_COEFFICIENTS];
        let mut weight = 0.0;
        for (k, c) in piece.coef.iter().enumerate() {
            coef[k] = [c.x, c.y, c.z, 0.0];
            weight += (1u32 << k) as f64 * c.norm();
        }
        Some(Lanes {
            s0: piece.s0,
            s1: piece.s1,
            inv_h: 1.0 / (piece.s1 - piece.s0),
            coef,
            weight,
        })
    }

    /// A constant "piece" c on [s0, s1] (a reference curve continued past its end).
    pub fn constant(s0: f64, s1: f64, c: Vector3<f64>) -> Self {
        let mut coef = [[0.0; 4]; PIECE_COEFFICIENTS];
        coef[0] = [c.x, c.y, c.z, 0.0];
        Lanes {
            s0,
            s1,
            inv_h: if s1 > s0 { 1.0 / (s1 - s0) } else { 0.0 },
            coef,
            weight: c.norm(),
        }
    }

    /// The polynomial at arc length s (Horner's scheme, t = (s − s0)/(s1 − s0)).
    #[inline]
    pub fn at(&self, s: f64) -> Vector3<f64> {
        let t = (s - self.s0) * self.inv_h;
        let mut acc = self.coef[DEGREE];
        for c in self.coef[..DEGREE].iter().rev() {
            for l in 0..4 {
                acc[l] = acc[l] * t + c[l];
            }
        }
        Vector3::new(acc[0], acc[1], acc[2])
    }

    /// Coefficients dₖ of the same polynomial in x ∈ [0, 1] over [u, v] ⊂ [s0, s1]:
    /// q(α + βx) = Σ dₖ xᵏ with α = (u − s0)/h, β = (v − u)/h (Taylor shift by α, then
    /// the powers of β).
    #[inline]
    fn restricted(&self, u: f64, v: f64) -> [[f64; 4]; PIECE_COEFFICIENTS] {
        let alpha = (u - self.s0) * self.inv_h;
        let beta = (v - u) * self.inv_h;
        let mut a = self.coef;
        if alpha != 0.0 {
            for i in 0..DEGREE {
                for j in (i..DEGREE).rev() {
                    let next = a[j + 1];
                    for (x, y) in a[j].iter_mut().zip(next) {
                        *x += alpha * y;
                    }
                }
            }
        }
        let mut power = beta;
        for c in a.iter_mut().skip(1) {
            for x in c.iter_mut() {
                *x *= power;
            }
            power *= beta;
        }
        a
    }
}

/// C(i, k)/C(n, k): the monomial-to-Bernstein weights of degree n ≤ 7 (rows i ≤ n).
const fn bernstein_weights(n: usize) -> [[f64; PIECE_COEFFICIENTS]; PIECE_COEFFICIENTS] {
    let mut binom = [[0.0; PIECE_COEFFICIENTS]; PIECE_COEFFICIENTS];
    let mut i = 0;
    while i < PIECE_COEFFICIENTS {
        binom[i][0] = 1.0;
        let mut k = 1;
        while k <= i {
            binom[i][k] = binom[i - 1][k - 1] + if k < i { binom[i - 1][k] } else { 0.0 };
            k += 1;
        }
        i += 1;
    }
    let mut w = [[0.0; PIECE_COEFFICIENTS]; PIECE_COEFFICIENTS];
    let mut i = 0;
    while i <= n {
        let mut k = 0;
        while k <= i {
            w[i][k] = binom[i][k] / binom[n][k];
            k += 1;
        }
        i += 1;
    }
    w
}

/// Degree of the second derivative of a piece.
const CURVATURE_DEGREE: usize = DEGREE - 2;

/// Monomial-to-Bernstein weights for the second derivative (degree 5).
const BERNSTEIN_5: [[f64; PIECE_COEFFICIENTS]; PIECE_COEFFICIENTS] =
    bernstein_weights(CURVATURE_DEGREE);

/// Rounding allowance, in units of ε times the pieces' weights, for a Taylor shift by at
/// most one piece length (≤ 2·7 roundings per term, each of size at most the weight), the
/// subtraction and the sums that follow.
const ROUNDING_ULPS: f64 = 64.0;

/// Σ k(k − 1) over k = 2…7: the second derivative's growth of coefficient errors.
const CURVATURE_GROWTH: f64 = 112.0;

/// δ = p − g on an interval [u, v] inside a piece of p and one of g, as a piece of its own
/// (coefficients in (s − u)/(v − u)), with rigorous allowances.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Difference {
    /// The polynomial δ on [u, v].
    pub piece: Lanes,
    /// Bound of the error of its coefficients' values (m): the Taylor shifts' rounding.
    pub rounding: f64,
    /// Upper bound of |δ″(s)| over [u, v] (1/m), rounding included.
    pub curvature: f64,
}

impl Difference {
    /// p − g on [u, v] ⊂ both pieces, u < v.
    pub fn new(p: &Lanes, g: &Lanes, u: f64, v: f64) -> Self {
        let dp = p.restricted(u, v);
        let dg = g.restricted(u, v);
        let mut coef = [[0.0; 4]; PIECE_COEFFICIENTS];
        let mut weight = 0.0;
        for k in 0..PIECE_COEFFICIENTS {
            for l in 0..4 {
                coef[k][l] = dp[k][l] - dg[k][l];
            }
            weight += (1u32 << k) as f64 * norm(&coef[k]);
        }
        let inv_h = 1.0 / (v - u);
        let piece = Lanes {
            s0: u,
            s1: v,
            inv_h,
            coef,
            weight,
        };
        // δ″ in x = (s − u)/(v − u): Σ k(k − 1)δₖ x^(k−2) over (v − u)², in Bernstein form.
        let mut second = [[0.0; 4]; CURVATURE_DEGREE + 1];
        for (k, c) in coef.iter().enumerate().skip(2) {
            let f = (k * (k - 1)) as f64;
            for l in 0..4 {
                second[k - 2][l] = f * c[l];
            }
        }
        let hull = hull_radius(&second, &BERNSTEIN_5);
        // The coefficient errors of the shifted pieces, ≤ 64ε·weight·βᵏ each, give δ″ an
        // error of at most 64ε·112·weight/h² per piece (β = (v − u)/h ≤ 1).
        let error = ROUNDING_ULPS
            * CURVATURE_GROWTH
            * f64::EPSILON
            * (p.weight * p.inv_h * p.inv_h + g.weight * g.inv_h * g.inv_h);
        let curvature = hull * inv_h * inv_h * (1.0 + 8.0 * f64::EPSILON) + error;
        Difference {
            piece,
            rounding: ROUNDING_ULPS * f64::EPSILON * (p.weight + g.weight),
            curvature: if curvature.is_finite() {
                curvature
            } else {
                f64::INFINITY
            },
        }
    }

    /// δ at s ∈ [u, v] and a bound of the error of that value (m).
    #[inline]
    pub fn at(&self, s: f64) -> (Vector3<f64>, f64) {
        (
            self.piece.at(s),
            self.rounding + 16.0 * f64::EPSILON * self.piece.weight,
        )
    }
}

/// Euclidean norm of the first three lanes.
#[inline]
fn norm(c: &[f64; 4]) -> f64 {
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

/// The largest norm of the Bernstein coefficients of the polynomial with monomial
/// coefficients `e` (weights `w` of its degree): the curve lies in their convex hull, so
/// this bounds its norm on [0, 1]. Scaled up by a few ulps for the sums' rounding.
#[inline]
fn hull_radius<const N: usize>(
    e: &[[f64; 4]; N],
    w: &[[f64; PIECE_COEFFICIENTS]; PIECE_COEFFICIENTS],
) -> f64 {
    let mut worst = 0.0f64;
    for row in w.iter().take(N) {
        let mut b = [0.0; 4];
        for (k, ek) in e.iter().enumerate() {
            for l in 0..4 {
                b[l] += row[k] * ek[l];
            }
        }
        worst = worst.max(norm(&b));
    }
    worst * (1.0 + 16.0 * f64::EPSILON)
}

/// Rigorous upper bound of max over s ∈ [u, v] of |δ(s) − ℓ(s)|, δ = `d`'s polynomial
/// ([u, v] inside its interval) and ℓ an affine function with ℓ(u) = `lu`, ℓ(v) = `lv`:
/// δ − ℓ differs from its secant through u and v by at most (v − u)²/8·max|δ″| (as ℓ″ = 0),
/// and the secant, affine, is largest at an end. The ends' values carry their rounding.
pub(crate) fn chord_deviation_bound(
    d: &Difference,
    u: f64,
    v: f64,
    lu: Vector3<f64>,
    lv: Vector3<f64>,
) -> f64 {
    let (du, eu) = d.at(u);
    let (dv, ev) = d.at(v);
    let ends = (du - lu).norm().max((dv - lv).norm()) + eu.max(ev);
    let w = v - u;
    let lift = w * w * 0.125 * d.curvature;
    (ends + lift) * (1.0 + 4.0 * f64::EPSILON) + 4.0 * f64::EPSILON * (lu.norm() + lv.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece() -> PolynomialPiece {
        let mut coef = [Vector3::zeros(); PIECE_COEFFICIENTS];
        for (k, c) in coef.iter_mut().enumerate() {
            let k = k as f64;
            *c = Vector3::new(
                0.3 / (1.0 + k),
                (-1f64).powf(k) * 0.2 / (1.0 + k * k),
                0.05 * k,
            );
        }
        PolynomialPiece {
            s0: 0.01,
            s1: 0.03,
            coef,
        }
    }

    #[test]
    fn restriction_reproduces_the_polynomial() {
        let p = Lanes::new(&piece()).unwrap();
        let (u, v) = (0.014, 0.027);
        let d = p.restricted(u, v);
        for i in 0..=20 {
            let x = i as f64 / 20.0;
            let mut acc = [0.0; 4];
            for c in d.iter().rev() {
                for l in 0..4 {
                    acc[l] = acc[l] * x + c[l];
                }
            }
            let want = p.at(u + x * (v - u));
            let got = Vector3::new(acc[0], acc[1], acc[2]);
            assert!((got - want).norm() < 1e-15, "x {x}: {got} vs {want}");
        }
    }

    #[test]
    fn bound_covers_the_deviation_and_is_tight() {
        let p = Lanes::new(&piece()).unwrap();
        let mut other = piece();
        other.coef[3] += Vector3::new(1e-9, -2e-9, 0.0);
        other.coef[6] += Vector3::new(0.0, 3e-10, 1e-9);
        let g = Lanes::new(&other).unwrap();
        let d = Difference::new(&p, &g, 0.011, 0.024);
        let (u, v) = (0.012, 0.02);
        let (lu, lv) = (
            p.at(u) - g.at(u),
            p.at(v) - g.at(v) + Vector3::new(1e-11, 0.0, 0.0),
        );
        let bound = chord_deviation_bound(&d, u, v, lu, lv);
        let (mut worst, mut curv) = (0.0f64, 0.0f64);
        let step = (v - u) / 1000.0;
        for i in 0..=1000 {
            let s = u + step * i as f64;
            let lin = lu + (lv - lu) * ((s - u) / (v - u));
            worst = worst.max((p.at(s) - g.at(s) - lin).norm());
            if (1..1000).contains(&i) {
                let dd = |s: f64| p.at(s) - g.at(s);
                curv = curv.max(((dd(s + step) - dd(s)) - (dd(s) - dd(s - step))).norm());
            }
        }
        curv /= step * step;
        assert!(worst <= bound, "{worst} > {bound}");
        assert!(bound < 3.0 * worst + 1e-14, "{bound} vs {worst}");
        assert!(curv <= d.curvature * 1.01, "{curv} > {}", d.curvature);
        assert!(d.curvature < 3.0 * curv, "{} vs {curv}", d.curvature);
        // Identical pieces: only the rounding allowance is left, a few hundred ulps of the
        // pieces' weight (~100 m here; ~0.3 m for a 10 cm robot).
        let same = Difference::new(&p, &p, u, v);
        let zero = chord_deviation_bound(&same, u, v, Vector3::zeros(), Vector3::zeros());
        assert!(zero < 1024.0 * f64::EPSILON * p.weight, "{zero}");
        let h = p.s1 - p.s0;
        assert!(same.curvature < 1e5 * f64::EPSILON * p.weight / (h * h));
    }
}
