//! Numerical building blocks: Newton's method with continuation, Runge–Kutta tables and
//! data parallelism.

pub(crate) mod newton;
pub(crate) mod parallel;
pub(crate) mod tableau;
