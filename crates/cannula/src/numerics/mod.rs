//! Numerical building blocks: Runge–Kutta tables and data parallelism.

pub(crate) mod parallel;
pub(crate) mod tableau;
