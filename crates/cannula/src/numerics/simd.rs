//! The run-time choice of AVX2 code for the integrators' Runge–Kutta steps
//! (`mechanics::torsion::shooting`, `mechanics::loaded::shooting`): each step has a copy
//! compiled for AVX2, taken where the processor has it. The copies do the same arithmetic
//! operation for operation, only wider, so results are the same to the bit either way; the
//! shooting modules' tests compare both. That rests on the copies not fusing multiplies
//! and adds: enabling `fma` here, or writing `mul_add` in the steps, would break it.

#[cfg(target_arch = "x86_64")]
use std::cell::Cell;

#[cfg(target_arch = "x86_64")]
thread_local! {
    /// Whether this thread may run the AVX2 copies (tests compare both paths).
    static ALLOWED: Cell<bool> = const { Cell::new(true) };
}

/// Whether to run the AVX2 copies: the processor has AVX2 (detected once, then cached by
/// the standard library) and this thread allows them.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn avx2() -> bool {
    ALLOWED.with(Cell::get) && std::arch::is_x86_feature_detected!("avx2")
}

/// Defines `fn $name(args)` that runs `$body(args)` (an `#[inline(always)]` function, so that
/// it is compiled into each copy) in its AVX2 copy where [`avx2`] says so, in the plain one
/// otherwise: the one place that calls the copy, behind that check.
macro_rules! avx2_dispatch {
    ($(#[$meta:meta])* $vis:vis fn $name:ident => $body:ident($($arg:ident: $ty:ty),* $(,)?)) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if $crate::numerics::simd::avx2() {
                /// `$body` in AVX2 code. Safety: the processor must support AVX2.
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn wide($($arg: $ty),*) {
                    $body($($arg),*)
                }
                // SAFETY: `avx2` has just checked that this processor supports AVX2.
                unsafe { wide($($arg),*) };
                return;
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use avx2_dispatch;

/// Runs `f` with the AVX2 copies forbidden, then allowed, on this thread, and returns both
/// results (the shooting modules' tests compare them); says so when the processor has no
/// AVX2, both results then being of the plain copy.
#[cfg(test)]
pub(crate) fn both_paths<T>(f: impl Fn() -> T) -> (T, T) {
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this processor: only the plain code runs, nothing to compare");
    }
    let before = allow_avx2(false);
    let plain = f();
    allow_avx2(true);
    let wide = f();
    allow_avx2(before);
    (plain, wide)
}

/// Allows or forbids, on the calling thread, the AVX2 copies of the integrators'
/// Runge–Kutta steps, and returns the previous setting. They are allowed by default and give
/// the same results to the bit; this exists so that benchmarks and checks can run both
/// paths in one process. Without x86-64 there are no copies: no effect, returns `false`.
pub fn allow_avx2(allowed: bool) -> bool {
    #[cfg(target_arch = "x86_64")]
    return ALLOWED.with(|a| a.replace(allowed));
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = allowed;
        false
    }
}
