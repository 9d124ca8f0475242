//! `import cannula`: the Python package of the cannula library (PyO3, abi3 for CPython ≥ 3.9).
//!
//! One file per capability, each with a `register` function called below:
//! - [`errors`]: `InputError`, `SolveError` and the conversion of library errors;
//! - [`args`]: reading arrays and solver options, making numpy results;
//! - [`model`]: `Tube`, `Robot`, `Configuration`;
//! - [`loads`]: `Loads` (the loaded model's input; `loads=` on `solve` and `ftl`);
//! - [`friction`]: `Friction` (the friction model's input; `friction=` on `solve` and `ftl`);
//! - [`hysteresis`]: `Robot.hysteresis`, `cannula.hysteresis` (the loop of a rotation cycle
//!   under friction);
//! - [`io`]: `load`, `loads`, `Input`;
//! - [`solve`]: `Robot.solve`, `Robot.solve_many`, `Solution`, `cannula.solve`;
//! - [`ftl`]: `Deployment`, `Robot.ftl`, `cannula.ftl`, `FtlResult` (with its shapes);
//! - [`plan`]: the function `cannula.plan`;
//! - [`optimize`]: the function `cannula.optimize`;
//! - [`design`]: `Task`, `cannula.load_task`, `cannula.design`;
//! - [`stability`]: `Robot.branches`, `Robot.snap_free`;
//! - [`sweep`]: the function `cannula.sweep`;
//! - [`interrupt`]: long calls on a worker thread, interruptible by Ctrl-C;
//! - [`bench`]: the hidden timing helper of `bench/bench.py`.
//!
//! A new capability is one more file: its classes, its `#[pymethods] impl PyRobot` block
//! (the `multiple-pymethods` feature) and its `register`.

mod args;
mod bench;
mod design;
mod errors;
mod friction;
mod ftl;
mod hysteresis;
mod interrupt;
mod io;
mod loads;
mod model;
mod optimize;
mod plan;
mod solve;
mod stability;
mod sweep;

use pyo3::prelude::*;

/// The compiled core of the ``cannula`` package; import ``cannula`` instead.
#[pymodule]
fn _cannula(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<model::PyTube>()?;
    m.add_class::<model::PyRobot>()?;
    m.add_class::<model::PyConfiguration>()?;
    m.add_class::<loads::PyLoads>()?;
    m.add_class::<friction::PyFriction>()?;
    m.add_function(wrap_pyfunction!(model::_tube_from_kwargs, m)?)?;
    io::register(m)?;
    solve::register(m)?;
    ftl::register(m)?;
    plan::register(m)?;
    optimize::register(m)?;
    design::register(m)?;
    sweep::register(m)?;
    hysteresis::register(m)?;
    bench::register(m)?;
    Ok(())
}
