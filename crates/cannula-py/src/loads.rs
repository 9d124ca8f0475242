//! `cannula.Loads`: the external loads of a file's `[loads]` table (docs/loads.md), with the
//! same keys and the base frame, checked by the library's own rules (`Loads::validate`) when
//! a robot is solved under them. `None` (or all zero) is the torsion model; anything else the
//! loaded model, through the library's model seam (`cannula::Model`).

use cannula::model::{Loads, PointForce};
use cannula::Model;
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::args::{array1, vector};
use crate::errors::Failure;

/// External loads, every vector in the base frame (p(0) = 0, the robot leaving along +z):
/// ``tip_force`` (N) and ``tip_moment`` (N·m) at the tip, ``distributed_force`` (N/m) along
/// the backbone, ``gravity`` (m/s², needs every tube's ``density`` and diameters), and
/// ``point_forces``, a list of ``(s, (fx, fy, fz))`` (s in m, 0 < s ≤ L). Raises InputError
/// naming the key (``tip_force[2]``, ``point_forces[1].s``) for a value that is not finite or a
/// vector that does not have 3 components.
#[pyclass(module = "cannula", name = "Loads", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyLoads {
    pub inner: Loads,
}

/// A 3-vector argument.
fn vector3(obj: &Bound<'_, PyAny>, key: &str) -> Result<Vector3<f64>, Failure> {
    let v = vector(obj, key)?;
    if v.len() != 3 {
        return Err(Failure::input(
            key,
            format!("must have 3 components [x, y, z], got {}", v.len()),
        ));
    }
    crate::args::finite(&v, key)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// The point forces from a list of `(s, (fx, fy, fz))`.
fn point_forces(obj: &Bound<'_, PyAny>) -> Result<Vec<PointForce>, Failure> {
    let mut out = Vec::new();
    let items = obj
        .try_iter()
        .map_err(|_| Failure::input("point_forces", "must be a list of (s, (fx, fy, fz))"))?;
    for (i, item) in items.enumerate() {
        let key = format!("point_forces[{}]", i + 1);
        let bad = || Failure::input(&key, "must be a pair (s, (fx, fy, fz))");
        let item = item.map_err(|_| bad())?;
        let (s, force): (f64, Bound<'_, PyAny>) = item.extract().map_err(|_| bad())?;
        if !s.is_finite() || s <= 0.0 {
            return Err(Failure::input(
                format!("{key}.s"),
                format!("must be a positive arc length (0 < s ≤ L), got {s}"),
            ));
        }
        let force = vector3(&force, &format!("{key}.force"))?;
        out.push(PointForce { s, force });
    }
    Ok(out)
}

fn tuple3(v: &Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

#[pymethods]
impl PyLoads {
    #[new]
    #[pyo3(signature = (tip_force=None, tip_moment=None, distributed_force=None, gravity=None, point_forces=None))]
    fn new(
        tip_force: Option<&Bound<'_, PyAny>>,
        tip_moment: Option<&Bound<'_, PyAny>>,
        distributed_force: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        point_forces: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let v = |obj: Option<&Bound<'_, PyAny>>, key| match obj {
            Some(o) => vector3(o, key),
            None => Ok(Vector3::zeros()),
        };
        let inner = Loads {
            tip_force: v(tip_force, "tip_force")?,
            tip_moment: v(tip_moment, "tip_moment")?,
            distributed_force: v(distributed_force, "distributed_force")?,
            gravity: v(gravity, "gravity")?,
            point_forces: match point_forces {
                Some(p) => self::point_forces(p)?,
                None => Vec::new(),
            },
        };
        Ok(PyLoads { inner })
    }

    /// Tip force (N), shape (3,).
    #[getter]
    fn tip_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.tip_force.as_slice())
    }
    /// Tip moment (N·m), shape (3,).
    #[getter]
    fn tip_moment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.tip_moment.as_slice())
    }
    /// Distributed force (N/m), shape (3,).
    #[getter]
    fn distributed_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.distributed_force.as_slice())
    }
    /// Gravitational acceleration (m/s²), shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.gravity.as_slice())
    }
    /// The point forces, a list of ``(s, (fx, fy, fz))``.
    #[getter]
    fn point_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items: Vec<(f64, (f64, f64, f64))> = self
            .inner
            .point_forces
            .iter()
            .map(|p| (p.s, tuple3(&p.force)))
            .collect();
        PyList::new(py, items)
    }
    /// Whether every load is zero (the torsion model then applies).
    fn is_zero(&self) -> bool {
        self.inner.is_zero()
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        let points: Vec<String> = l
            .point_forces
            .iter()
            .map(|p| format!("({}, {:?})", p.s, tuple3(&p.force)))
            .collect();
        format!(
            "Loads(tip_force={:?}, tip_moment={:?}, distributed_force={:?}, gravity={:?}, point_forces=[{}])",
            tuple3(&l.tip_force),
            tuple3(&l.tip_moment),
            tuple3(&l.distributed_force),
            tuple3(&l.gravity),
            points.join(", ")
        )
    }

    /// Pickles through the constructor (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let l = &slf.get().inner;
        let points = slf.get().point_forces(py)?;
        let args = (
            tuple3(&l.tip_force),
            tuple3(&l.tip_moment),
            tuple3(&l.distributed_force),
            tuple3(&l.gravity),
            points,
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}

/// The model of an optional `loads=` argument: the torsion model without loads (or with
/// loads all zero), the loaded model otherwise.
pub fn model_of(loads: Option<&PyLoads>) -> Model {
    Model::with_loads(loads.map(|l| l.inner.clone()))
}

/// The Python `Loads` of a model, `None` for the torsion model.
pub fn loads_of(model: &Model) -> Option<PyLoads> {
    model.loads().map(|l| PyLoads { inner: l.clone() })
}
