//! The septic Hermite interpolant the solutions draw their backbone with: on an interval of
//! length h, the polynomial p(s₀ + t h) = Σₖ cₖ tᵏ (k = 0…7) that matches p, p′, p″ and p‴
//! (eq. 1 and its derivatives) at both ends, so positions keep the order of the integrator.

use nalgebra::Vector3;

/// Coefficients cₖ of the interpolant on an interval of length `h` from p, p′, p″, p‴ at its
/// start (`a`) and end (`b`): `coef[k]` = [x, y, z, 0], four lanes so that Horner's scheme
/// runs on the three coordinates at once. Taylor terms at t = 0, then the four end
/// conditions at t = 1.
pub(crate) fn septic_coefficients(
    h: f64,
    a: &[Vector3<f64>; 4],
    b: &[Vector3<f64>; 4],
) -> [[f64; 4]; 8] {
    let [p0, v0, a0, j0] = a;
    let [p1, v1, a1, j1] = b;
    let mut coef = [[0.0; 4]; 8];
    for r in 0..3 {
        let c0 = p0[r];
        let c1 = h * v0[r];
        let c2 = h * h * a0[r] / 2.0;
        let c3 = h * h * h * j0[r] / 6.0;
        let big_p = p1[r] - (c0 + c1 + c2 + c3);
        let big_q = h * v1[r] - (c1 + 2.0 * c2 + 3.0 * c3);
        let big_r = h * h * a1[r] - (2.0 * c2 + 6.0 * c3);
        let big_s = h * h * h * j1[r] - 6.0 * c3;
        let c = [
            c0,
            c1,
            c2,
            c3,
            35.0 * big_p - 15.0 * big_q + 2.5 * big_r - big_s / 6.0,
            -84.0 * big_p + 39.0 * big_q - 7.0 * big_r + 0.5 * big_s,
            70.0 * big_p - 34.0 * big_q + 6.5 * big_r - 0.5 * big_s,
            -20.0 * big_p + 10.0 * big_q - 2.0 * big_r + big_s / 6.0,
        ];
        for (power, value) in c.into_iter().enumerate() {
            coef[power][r] = value;
        }
    }
    coef
}

/// The interpolant at t ∈ [0, 1] (Horner's scheme).
#[inline(always)]
pub(crate) fn septic_eval(coef: &[[f64; 4]; 8], t: f64) -> Vector3<f64> {
    let mut acc = coef[7];
    for c in coef[..7].iter().rev() {
        for l in 0..4 {
            acc[l] = acc[l] * t + c[l];
        }
    }
    Vector3::new(acc[0], acc[1], acc[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q(s) and its first three derivatives, a septic in each coordinate.
    fn q(s: f64) -> [Vector3<f64>; 4] {
        let p = |k: i32| s.powi(k);
        [
            Vector3::new(1.0 + s - 2.0 * p(7), p(4) - 0.5 * p(5), 3.0 * p(6) - s * s),
            Vector3::new(
                1.0 - 14.0 * p(6),
                4.0 * p(3) - 2.5 * p(4),
                18.0 * p(5) - 2.0 * s,
            ),
            Vector3::new(-84.0 * p(5), 12.0 * s * s - 10.0 * p(3), 90.0 * p(4) - 2.0),
            Vector3::new(-420.0 * p(4), 24.0 * s - 30.0 * s * s, 360.0 * p(3)),
        ]
    }

    /// A septic polynomial is reproduced exactly (to rounding) from its end derivatives.
    #[test]
    fn reproduces_a_septic() {
        let (s0, h) = (0.2, 0.5);
        let coef = septic_coefficients(h, &q(s0), &q(s0 + h));
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let err = (septic_eval(&coef, t) - q(s0 + t * h)[0]).norm();
            assert!(err < 1e-13, "t = {t}: {err}");
        }
    }
}
