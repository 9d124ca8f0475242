//! A timing helper for `bench/bench.py`: the Rust solve alone, in the same process, so the
//! script can print the per-call overhead of `robot.solve` over it.

use std::time::Instant;

use cannula::{solve, Configuration, SolverOptions};
use pyo3::prelude::*;

use crate::args::vector;
use crate::errors::Failure;
use crate::model::PyRobot;

/// Seconds taken by `n` calls of the library's `cannula::solve` (default options, base
/// rotations) on `robot`, without Python in the loop. Hidden (for bench/bench.py).
#[pyfunction]
fn _rust_solve_loop(
    py: Python<'_>,
    robot: &PyRobot,
    extension: &Bound<'_, PyAny>,
    rotation: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<f64> {
    let config = Configuration::with_base_rotation(
        vector(extension, "extension")?,
        vector(rotation, "rotation")?,
    );
    let robot = &robot.inner;
    config.validate(robot, "").map_err(|e| Failure::from(&e))?;
    let options = SolverOptions::default();
    let seconds = py.detach(|| {
        let start = Instant::now();
        for _ in 0..n {
            let sol = solve(robot, &config, &options).map_err(|e| Failure::from(&e))?;
            std::hint::black_box(&sol);
        }
        Ok::<f64, Failure>(start.elapsed().as_secs_f64())
    })?;
    Ok(seconds)
}

/// Registers the helper.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_rust_solve_loop, m)?)?;
    Ok(())
}
