//! Numerical building blocks: Newton's method with continuation, Runge–Kutta tables, the
//! run-time choice of AVX2 code and data parallelism.

pub(crate) mod newton;
pub(crate) mod parallel;
pub(crate) mod simd;
pub(crate) mod tableau;
