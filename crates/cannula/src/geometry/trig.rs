//! A fast, accurate `sin_cos` for the solver's hot loop.
//!
//! The torsion equations (eq. 7) and the bending curvature (eq. 9) need the sine and cosine
//! of every tube's angle at every Runge–Kutta stage; with the platform `sin`/`cos` these two
//! calls are most of a solve. This version evaluates both at once: Cody–Waite reduction by
//! π/2 with a 33-bit split of π/2 (exact products for |x| < 2²⁰·π/2), then the classic
//! fdlibm minimax kernels on [−π/4, π/4]. Absolute error is within one ulp of 1 (2.3·10⁻¹⁶) for |x| ≤ 10⁴
//! (checked against `f64::sin_cos` in the tests; the benchmark `solve` shows the gain).
#![allow(clippy::excessive_precision)] // published coefficients, kept as printed

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// First 33 bits of π/2.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
/// π/2 − PIO2_1.
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// Returns `(sin x, cos x)`. Falls back to the platform functions for |x| > 10⁵ or non-finite x.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > 1.0e5 {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5·2⁵² trick (exact for |x·2/π| < 2⁵¹); cheaper than `round`.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let k = (x * FRAC_2_PI + SHIFTER) - SHIFTER;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_std() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -1.0e4 + 2.0e4 * (i as f64) / (n as f64) + 1.0e-3 * (i % 7) as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        for i in 0..=10_000 {
            let x = -4.0 + 8.0 * (i as f64) / 10_000.0;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 2.3e-16, "worst error {worst:e}");
    }

    #[test]
    fn non_finite_falls_back() {
        assert!(sin_cos(f64::NAN).0.is_nan());
        let (s, c) = sin_cos(1.0e7);
        assert_eq!((s, c), 1.0e7f64.sin_cos());
    }
}
