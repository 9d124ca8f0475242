//! `cannula.Friction`: the `[friction]` table (docs/friction.md), with the same keys, checked
//! by the library's own rules (`Friction::validate`) when it is made. `None` (or both bounds
//! zero) is the frictionless model; anything else the friction model, through the library's
//! model seam (`Model::of_file`, which also refuses friction together with loads).

use cannula::model::{Friction, FrictionInitial};
use cannula::{Model, ModelError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::Failure;
use crate::loads::PyLoads;

/// Coulomb friction between adjacent tubes, with the keys of ``[friction]``:
/// ``torque_per_length`` τ (N·m/m), the bound of the friction torque per unit length along
/// the common length of each pair; ``moment_jump_coefficient`` μ_c (dimensionless), a point
/// friction torque bounded by μ_c·|jump of the bending moment| where it jumps; ``initial``,
/// the state at the first configuration: ``"frictionless"`` (the frictionless equilibrium,
/// every pair stuck with no friction torque) or ``"assembled"`` (the tubes inserted untwisted,
/// held where friction can hold them). Both bounds zero is the frictionless model, bit for
/// bit. Raises InputError naming the keyword for a bound that is negative or not finite, or
/// an unknown ``initial``.
#[pyclass(module = "cannula", name = "Friction", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyFriction {
    pub inner: Friction,
}

/// The library's error about a `[friction]` key as a Python argument's: the key without its
/// `friction.` table (the keyword), the library's problem.
fn keyword_error(e: &ModelError) -> Failure {
    match e {
        ModelError::Friction { key, problem } => {
            Failure::input(key.strip_prefix("friction.").unwrap_or(key), problem)
        }
        other => Failure::from(other),
    }
}

#[pymethods]
impl PyFriction {
    #[new]
    #[pyo3(signature = (torque_per_length=0.0, moment_jump_coefficient=0.0, initial="frictionless"))]
    fn new(torque_per_length: f64, moment_jump_coefficient: f64, initial: &str) -> PyResult<Self> {
        let start = FrictionInitial::from_key(initial).ok_or_else(|| {
            Failure::input(
                "initial",
                format!(
                    "must be one of {}, got {initial:?}",
                    FrictionInitial::KEYS
                        .iter()
                        .map(|k| format!("\"{k}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        let inner = Friction::new(torque_per_length)
            .with_moment_jump_coefficient(moment_jump_coefficient)
            .with_initial(start);
        inner.validate().map_err(|e| keyword_error(&e))?;
        Ok(PyFriction { inner })
    }

    /// τ (N·m/m): the bound of the friction torque per unit length between adjacent tubes.
    #[getter]
    fn torque_per_length(&self) -> f64 {
        self.inner.torque_per_length
    }
    /// μ_c: the coefficient of the point friction where a bending moment jumps.
    #[getter]
    fn moment_jump_coefficient(&self) -> f64 {
        self.inner.moment_jump_coefficient
    }
    /// The initial state: ``"frictionless"`` or ``"assembled"``.
    #[getter]
    fn initial(&self) -> &'static str {
        self.inner.initial.key()
    }
    /// Whether both bounds are zero (the frictionless model then applies, bit for bit).
    fn is_zero(&self) -> bool {
        self.inner.is_zero()
    }

    fn __repr__(&self) -> String {
        format!(
            "Friction(torque_per_length={:?}, moment_jump_coefficient={:?}, initial={:?})",
            self.inner.torque_per_length,
            self.inner.moment_jump_coefficient,
            self.inner.initial.key()
        )
    }

    /// Pickles through the constructor (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let f = &slf.get().inner;
        let args = (
            f.torque_per_length,
            f.moment_jump_coefficient,
            f.initial.key(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}

/// The model of the optional `loads=` and `friction=` arguments, by the library's rule for a
/// file's `[loads]` and `[friction]` (`Model::of_file`): the friction model for friction that
/// is not all zero, else the loaded or torsion model; both not all zero is the library's
/// error, naming `friction`.
pub fn model_of(loads: Option<&PyLoads>, friction: Option<&PyFriction>) -> Result<Model, Failure> {
    Model::of_file(loads.map(|l| l.inner.clone()), friction.map(|f| f.inner))
        .map_err(|e| Failure::from(&e))
}

/// The Python `Friction` of a model, `None` without friction.
pub fn friction_of(model: &Model) -> Option<PyFriction> {
    model.friction().map(|f| PyFriction { inner: *f })
}

/// A model's parameters as one Python object, for pickles: its `Loads`, its `Friction`, or
/// `None` for the torsion model.
pub fn parameters_of(py: Python<'_>, model: &Model) -> PyResult<Option<Py<PyAny>>> {
    if let Some(l) = crate::loads::loads_of(model) {
        return Ok(Some(Py::new(py, l)?.into_any()));
    }
    if let Some(f) = friction_of(model) {
        return Ok(Some(Py::new(py, f)?.into_any()));
    }
    Ok(None)
}

/// The model of the parameters [`parameters_of`] pickled: a `Loads`, a `Friction` or `None`;
/// InputError naming `key` for anything else.
pub fn model_of_parameters(obj: Option<&Bound<'_, PyAny>>, key: &str) -> Result<Model, Failure> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Model::Torsion);
    };
    if let Ok(l) = obj.cast::<PyLoads>() {
        return model_of(Some(l.get()), None);
    }
    if let Ok(f) = obj.cast::<PyFriction>() {
        return model_of(None, Some(f.get()));
    }
    Err(Failure::input(
        key,
        "must be a cannula.Loads, a cannula.Friction or None",
    ))
}
