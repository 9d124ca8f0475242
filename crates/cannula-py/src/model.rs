//! `cannula.Tube`, `cannula.Robot` and `cannula.Configuration`: the model's inputs, validated
//! when they are made, with the keys of the input files (docs/python.md) in every message.
//! Each pickles through its own constructor, with the stored numbers, so a copy is exact.

use std::sync::Arc;

use cannula::model::{ConstantCurvature, Precurvature, Profile, Segment, StiffnessKeys};
use cannula::{Configuration, Robot, Rotation, Tube};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyMapping, PyTuple};

use crate::args::{array1, vector};
use crate::errors::Failure;

/// A precurved tube (SI units). Stiffness is given either directly (``bending_stiffness`` EI,
/// ``torsional_stiffness`` GJ, N·m²) or from the material and the annular cross-section
/// (``youngs_modulus`` E, ``poisson_ratio`` ν or ``shear_modulus`` G, ``outer_diameter``,
/// ``inner_diameter``; I = π(OD⁴−ID⁴)/64, J = 2I, G = E/(2(1+ν))). The distal
/// ``curved_length`` (default: the whole tube) has precurvature ``curvature`` κ and precurved
/// torsion ``torsion`` τ (u* = [κ, 0, τ]); the rest is straight.
///
/// Raises InputError naming the keyword when a value is missing, not finite or out of range.
#[pyclass(module = "cannula", name = "Tube", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyTube {
    pub inner: Tube,
}

#[pymethods]
impl PyTube {
    #[new]
    #[pyo3(signature = (
        length, curvature=None, bending_stiffness=None, torsional_stiffness=None,
        curved_length=None, torsion=0.0, name=None, youngs_modulus=None, poisson_ratio=None,
        shear_modulus=None, outer_diameter=None, inner_diameter=None, density=None,
        segments=None, profile=None, keyed=false, key_angle=0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        length: f64,
        curvature: Option<f64>,
        bending_stiffness: Option<f64>,
        torsional_stiffness: Option<f64>,
        curved_length: Option<f64>,
        torsion: f64,
        name: Option<String>,
        youngs_modulus: Option<f64>,
        poisson_ratio: Option<f64>,
        shear_modulus: Option<f64>,
        outer_diameter: Option<f64>,
        inner_diameter: Option<f64>,
        density: Option<f64>,
        segments: Option<&Bound<'_, PyAny>>,
        profile: Option<&Bound<'_, PyAny>>,
        keyed: bool,
        key_angle: f64,
    ) -> PyResult<Self> {
        let keys = StiffnessKeys {
            bending_stiffness,
            torsional_stiffness,
            youngs_modulus,
            poisson_ratio,
            shear_modulus,
            outer_diameter,
            inner_diameter,
        };
        // The library's rules for the stiffness keys, as for a file's [[tubes]].
        let stiffness = keys
            .resolve()
            .map_err(|e| Failure::input(e.keyword().unwrap_or(""), e.to_string()))?;
        let form = Form {
            curvature,
            curved_length,
            torsion,
            segments,
            profile,
        };
        let precurvature = form.precurvature(length)?;
        let mut tube = Tube::with_stiffness(length, precurvature, &stiffness);
        tube.name = name;
        tube.density = density;
        if keyed {
            tube.key = Some(key_angle);
        } else if key_angle != 0.0 {
            return Err(Failure::input(
                "key_angle",
                "needs keyed=True (a key angle of a tube that is not keyed)",
            )
            .into());
        }
        tube.validate(0).map_err(|e| match e {
            cannula::ModelError::Tube { key, problem, .. } => Failure::input(key, problem),
            other => Failure::from(&other),
        })?;
        Ok(PyTube { inner: tube })
    }

    /// Label used in messages, or None.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name.clone()
    }
    /// Physical length (m).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }
    /// Length of the distal precurved part (m).
    #[getter]
    fn curved_length(&self) -> Option<f64> {
        self.form().map(|c| c.curved_length)
    }
    /// Precurvature κ of the curved part (1/m).
    #[getter]
    fn curvature(&self) -> Option<f64> {
        self.form().map(|c| c.curvature)
    }
    /// Precurved torsion τ of the curved part (1/m).
    #[getter]
    fn torsion(&self) -> Option<f64> {
        self.form().map(|c| c.torsion)
    }
    /// Density ρ (kg/m³), or None.
    #[getter]
    fn density(&self) -> Option<f64> {
        self.inner.density
    }
    /// The precurvature segments, proximal first: a list of ``{"length", "precurvature"}``
    /// (the precurvature a (3,) array), or None for a tube of another form.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyList>>> {
        let Precurvature::Segments(segments) = &self.inner.precurvature else {
            return Ok(None);
        };
        let items = segments
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("length", s.length)?;
                d.set_item("precurvature", array1(py, s.precurvature.as_slice()))?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Some(PyList::new(py, items)?))
    }
    /// The sampled profile: ``{"arc_length": (K,), "precurvature": (K, 3)}``, or None.
    #[getter]
    fn profile<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Precurvature::Profile(p) = &self.inner.precurvature else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("arc_length", array1(py, &p.arc_length))?;
        let rows: Vec<f64> = p
            .precurvature
            .iter()
            .flat_map(|u| [u.x, u.y, u.z])
            .collect();
        d.set_item(
            "precurvature",
            crate::args::array(py, &rows, &[p.precurvature.len(), 3]),
        )?;
        Ok(Some(d))
    }
    /// Whether the tube is keyed to the next tube out.
    #[getter]
    fn keyed(&self) -> bool {
        self.inner.key.is_some()
    }
    /// The key angle (rad): ψ_i − ψ_{i+1} of a keyed tube, 0 otherwise.
    #[getter]
    fn key_angle(&self) -> f64 {
        self.inner.key.unwrap_or(0.0)
    }
    /// Bending stiffness EI (N·m²), given or computed from the material.
    #[getter]
    fn bending_stiffness(&self) -> f64 {
        self.inner.bending_stiffness
    }
    /// Torsional stiffness GJ (N·m²), given or computed from the material.
    #[getter]
    fn torsional_stiffness(&self) -> f64 {
        self.inner.torsional_stiffness
    }
    /// Outer diameter (m), or None.
    #[getter]
    fn outer_diameter(&self) -> Option<f64> {
        self.inner.outer_diameter
    }
    /// Inner diameter (m), or None.
    #[getter]
    fn inner_diameter(&self) -> Option<f64> {
        self.inner.inner_diameter
    }

    fn __repr__(&self) -> String {
        let t = &self.inner;
        let name = t
            .name
            .as_ref()
            .map(|n| format!("name={n:?}, "))
            .unwrap_or_default();
        let c = self.form().unwrap_or(STRAIGHT);
        format!(
            "Tube({name}length={}, curvature={}, torsion={}, curved_length={}, bending_stiffness={}, torsional_stiffness={})",
            t.length, c.curvature, c.torsion, c.curved_length, t.bending_stiffness, t.torsional_stiffness
        )
    }

    /// Pickles through the constructor with the stored stiffness (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let t = &slf.get().inner;
        let c = slf.get().form().unwrap_or(STRAIGHT);
        let kwargs = PyDict::new(py);
        kwargs.set_item("length", t.length)?;
        kwargs.set_item("curvature", c.curvature)?;
        kwargs.set_item("bending_stiffness", t.bending_stiffness)?;
        kwargs.set_item("torsional_stiffness", t.torsional_stiffness)?;
        kwargs.set_item("curved_length", c.curved_length)?;
        kwargs.set_item("torsion", c.torsion)?;
        kwargs.set_item("name", t.name.clone())?;
        kwargs.set_item("outer_diameter", t.outer_diameter)?;
        kwargs.set_item("inner_diameter", t.inner_diameter)?;
        kwargs.set_item("density", t.density)?;
        kwargs.set_item("keyed", t.key.is_some())?;
        kwargs.set_item("key_angle", t.key.unwrap_or(0.0))?;
        if t.precurvature.constant_form().is_none() {
            for key in ["curvature", "curved_length", "torsion"] {
                kwargs.del_item(key)?;
            }
            kwargs.set_item("segments", slf.get().segments(py)?)?;
            kwargs.set_item("profile", slf.get().profile(py)?)?;
        }
        let restore = py
            .import("cannula._cannula")?
            .getattr("_tube_from_kwargs")?;
        let args = PyTuple::new(py, [kwargs])?;
        PyTuple::new(py, [restore, args.into_any()])
    }
}

/// The precurvature keywords of `cannula.Tube`, as given: exactly one of the three forms.
struct Form<'a, 'py> {
    curvature: Option<f64>,
    curved_length: Option<f64>,
    torsion: f64,
    segments: Option<&'a Bound<'py, PyAny>>,
    profile: Option<&'a Bound<'py, PyAny>>,
}

impl Form<'_, '_> {
    /// The precurvature of a tube of `length` (checked by the library with the tube).
    fn precurvature(&self, length: f64) -> Result<Precurvature, Failure> {
        let given: Vec<&str> = [
            ("curvature", self.curvature.is_some()),
            ("segments", self.segments.is_some()),
            ("profile", self.profile.is_some()),
        ]
        .iter()
        .filter(|(_, g)| *g)
        .map(|(k, _)| *k)
        .collect();
        match (given.as_slice(), self.segments, self.profile) {
            ([_, _, ..], _, _) => Err(Failure::input(
                "",
                format!(
                    "give the precurvature in one form only: `curvature` (with `curved_length`, \
                     `torsion`), `segments` or `profile`; found `{}` and `{}`",
                    given[0], given[1]
                ),
            )),
            ([], _, _) => Err(Failure::input(
                "curvature",
                "missing: give `curvature` (with `curved_length`, `torsion`), `segments` or `profile`",
            )),
            (_, Some(s), _) => self.plain_only("segments").and_then(|()| segments(s)),
            (_, _, Some(p)) => self.plain_only("profile").and_then(|()| profile(p)),
            _ => Ok(Precurvature::constant(
                self.curved_length.unwrap_or(length),
                self.curvature.unwrap_or(0.0),
                self.torsion,
            )),
        }
    }

    /// Refuses the constant form's `curved_length` and `torsion` beside `form`.
    fn plain_only(&self, form: &str) -> Result<(), Failure> {
        for (key, given) in [
            ("curved_length", self.curved_length.is_some()),
            ("torsion", self.torsion != 0.0),
        ] {
            if given {
                return Err(Failure::input(
                    key,
                    format!("belongs to the constant form (`curvature`), not to `{form}`"),
                ));
            }
        }
        Ok(())
    }
}

/// A (3,) vector argument.
fn vector3(obj: &Bound<'_, PyAny>, key: &str) -> Result<nalgebra::Vector3<f64>, Failure> {
    let v = vector(obj, key)?;
    if v.len() != 3 {
        return Err(Failure::input(
            key,
            format!("must have 3 components [x, y, z], got {}", v.len()),
        ));
    }
    Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
}

/// `segments=[{"length", "precurvature"}, …]`, proximal first.
fn segments(obj: &Bound<'_, PyAny>) -> Result<Precurvature, Failure> {
    let items = obj.try_iter().map_err(|_| {
        Failure::input(
            "segments",
            "must be a list of {\"length\", \"precurvature\"}",
        )
    })?;
    let mut out = Vec::new();
    for (i, item) in items.enumerate() {
        let key = format!("segments[{}]", i + 1);
        let item = item.map_err(|_| Failure::input(&key, "cannot be read"))?;
        let map = item.cast::<PyMapping>().map_err(|_| {
            Failure::input(&key, "must be a mapping with `length` and `precurvature`")
        })?;
        let get = |k: &str| map.get_item(k).ok();
        let length: f64 = get("length")
            .ok_or_else(|| Failure::input(format!("{key}.length"), "missing"))?
            .extract()
            .map_err(|_| Failure::input(format!("{key}.length"), "must be a number"))?;
        let precurvature = match get("precurvature") {
            Some(p) if !p.is_none() => vector3(&p, &format!("{key}.precurvature"))?,
            _ => nalgebra::Vector3::zeros(),
        };
        out.push(Segment {
            length,
            precurvature,
        });
    }
    Ok(Precurvature::Segments(out))
}

/// `profile={"arc_length": (K,), "precurvature": (K, 3)}`.
fn profile(obj: &Bound<'_, PyAny>) -> Result<Precurvature, Failure> {
    let map = obj.cast::<PyMapping>().map_err(|_| {
        Failure::input(
            "profile",
            "must be a mapping with `arc_length` and `precurvature`",
        )
    })?;
    let get = |k: &str| {
        map.get_item(k)
            .map_err(|_| Failure::input(format!("profile.{k}"), "missing"))
    };
    let arc_length = vector(&get("arc_length")?, "profile.arc_length")?;
    let (rows, k) = crate::args::rows(
        &get("precurvature")?,
        "profile.precurvature",
        3,
        "one row [u*_x, u*_y, u*_z] per sample",
    )?;
    let precurvature = (0..k)
        .map(|i| nalgebra::Vector3::new(rows[3 * i], rows[3 * i + 1], rows[3 * i + 2]))
        .collect();
    Ok(Precurvature::Profile(Profile {
        arc_length,
        precurvature,
    }))
}

/// The straight constant form, for a tube given in another form.
const STRAIGHT: ConstantCurvature = ConstantCurvature {
    curved_length: 0.0,
    curvature: 0.0,
    torsion: 0.0,
};

impl PyTube {
    /// The tube's constant form, when its precurvature is given in it.
    fn form(&self) -> Option<ConstantCurvature> {
        self.inner.precurvature.constant_form()
    }
}

/// Unpickles a Tube: the constructor with keyword arguments.
#[pyfunction]
pub fn _tube_from_kwargs(py: Python<'_>, kwargs: &Bound<'_, PyDict>) -> PyResult<PyTube> {
    let tube = py.import("cannula._cannula")?.getattr("Tube")?;
    Ok(tube
        .call((), Some(kwargs))?
        .cast_into::<PyTube>()?
        .get()
        .clone())
}

/// A set of nested tubes, innermost first: ``Robot([inner, …, outer])``. Checks each tube and,
/// where diameters are given, that the tubes nest (InputError naming ``tubes[i].key``, tubes
/// numbered from 1 as in the input files).
#[pyclass(module = "cannula", name = "Robot", frozen)]
#[derive(Debug, Clone)]
pub struct PyRobot {
    pub inner: Arc<Robot>,
}

impl PyRobot {
    /// A Python robot of a library robot.
    pub fn of(robot: Robot) -> Self {
        PyRobot {
            inner: Arc::new(robot),
        }
    }
}

#[pymethods]
impl PyRobot {
    #[new]
    fn new(tubes: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut list = Vec::new();
        for (i, item) in tubes.try_iter()?.enumerate() {
            let item = item?;
            let tube = item.cast::<PyTube>().map_err(|_| {
                Failure::input(
                    format!("tubes[{}]", i + 1),
                    format!(
                        "must be a cannula.Tube, got {}",
                        item.get_type()
                            .name()
                            .map(|n| n.to_string())
                            .unwrap_or_default()
                    ),
                )
            })?;
            list.push(tube.get().inner.clone());
        }
        let robot = Robot::new(list).map_err(|e| Failure::from(&e))?;
        Ok(PyRobot::of(robot))
    }

    /// The tubes, innermost first (a new list of Tube).
    #[getter]
    fn tubes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let tubes: Vec<PyTube> = self
            .inner
            .tubes()
            .iter()
            .map(|t| PyTube { inner: t.clone() })
            .collect();
        PyList::new(py, tubes)
    }

    /// The bifurcation parameter λ of eq. 13 for the two tubes overlapped over ``length`` (m);
    /// None unless the robot has exactly two tubes. No bifurcation occurs for λ < π²/4.
    /// InputError for a length that is not finite, negative, or longer than the shorter tube
    /// (the tubes cannot overlap over more).
    fn bifurcation_parameter(&self, length: f64) -> PyResult<Option<f64>> {
        let shortest = self
            .inner
            .tubes()
            .iter()
            .map(|t| t.length)
            .fold(f64::INFINITY, f64::min);
        if !(length.is_finite() && (0.0..=shortest).contains(&length)) {
            return Err(Failure::input(
                "length",
                format!(
                    "must be an overlapped length in [0, {shortest}] m (the shorter tube's \
                     length), got {length}"
                ),
            )
            .into());
        }
        Ok(self.inner.bifurcation_parameter(length))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyRobot>() {
            Ok(o) => *o.get().inner == *self.inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        let tubes: Vec<String> = self
            .inner
            .tubes()
            .iter()
            .map(|t| PyTube { inner: t.clone() }.__repr__())
            .collect();
        format!("Robot([{}])", tubes.join(", "))
    }

    /// Pickles through the constructor with the list of tubes (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let tubes = slf.get().tubes(py)?;
        let args = PyTuple::new(py, [tubes])?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}

/// Joint values: ``extension`` e_i (m) and exactly one of ``rotation`` ψ_i(0) and
/// ``actuator_rotation`` α_i (rad; in degrees with ``degrees=True``, converted once to
/// radians by x·π/180), one value per tube, innermost first. Checked for finiteness here and
/// against a robot when it is solved. The angles are kept (and returned) in radians.
#[pyclass(module = "cannula", name = "Configuration", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyConfiguration {
    pub inner: Configuration,
}

/// Angles given in degrees (`degrees=True`) in radians, each converted once by
/// `f64::to_radians` (x · π/180, as `numpy.radians` and the input files' `[units] angle =
/// "degree"` do); radians are returned as they are.
pub fn radians(values: Vec<f64>, degrees: bool) -> Vec<f64> {
    if degrees {
        values.into_iter().map(f64::to_radians).collect()
    } else {
        values
    }
}

/// A configuration from the three arguments of `solve`, before it is checked against a robot;
/// with `degrees` the rotation values are in degrees.
pub fn configuration(
    extension: &Bound<'_, PyAny>,
    rotation: Option<&Bound<'_, PyAny>>,
    actuator_rotation: Option<&Bound<'_, PyAny>>,
    degrees: bool,
) -> Result<Configuration, Failure> {
    let ext = vector(extension, "extension")?;
    let angles = |a: &Bound<'_, PyAny>, key| vector(a, key).map(|v| radians(v, degrees));
    let rotation = match (rotation, actuator_rotation) {
        (Some(r), None) => Rotation::Base(angles(r, "rotation")?),
        (None, Some(a)) => Rotation::Actuator(angles(a, "actuator_rotation")?),
        (Some(_), Some(_)) => {
            return Err(Failure::input(
                "",
                "give exactly one of `rotation` and `actuator_rotation`, not both",
            ))
        }
        (None, None) => {
            return Err(Failure::input(
                "",
                "give exactly one of `rotation` and `actuator_rotation`; neither is given",
            ))
        }
    };
    Ok(Configuration {
        extension: ext,
        rotation,
    })
}

#[pymethods]
impl PyConfiguration {
    #[new]
    #[pyo3(signature = (extension, rotation=None, actuator_rotation=None, *, degrees=false))]
    fn new(
        extension: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        actuator_rotation: Option<&Bound<'_, PyAny>>,
        degrees: bool,
    ) -> PyResult<Self> {
        let c = configuration(extension, rotation, actuator_rotation, degrees)?;
        crate::args::finite(&c.extension, "extension")?;
        crate::args::finite(c.rotation.values(), c.rotation.key())?;
        if c.rotation.values().len() != c.extension.len() {
            return Err(Failure::input(
                c.rotation.key(),
                format!(
                    "has {} values but `extension` has {}",
                    c.rotation.values().len(),
                    c.extension.len()
                ),
            )
            .into());
        }
        Ok(PyConfiguration { inner: c })
    }

    /// Extensions e_i (m), a new array.
    #[getter]
    fn extension<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.extension)
    }
    /// Base angles ψ_i(0) (rad), or None when the configuration gives actuator angles.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.inner.rotation {
            Rotation::Base(v) => Some(array1(py, v)),
            Rotation::Actuator(_) => None,
        }
    }
    /// Actuator angles α_i (rad), or None when the configuration gives base angles.
    #[getter]
    fn actuator_rotation<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.inner.rotation {
            Rotation::Actuator(v) => Some(array1(py, v)),
            Rotation::Base(_) => None,
        }
    }
    /// The robot's length L = max(0, max e_i) (m).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.robot_length()
    }

    fn __repr__(&self) -> String {
        format!(
            "Configuration(extension={:?}, {}={:?})",
            self.inner.extension,
            self.inner.rotation.key(),
            self.inner.rotation.values()
        )
    }

    /// Pickles through the constructor (exact).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let c = &slf.get().inner;
        let (rot, act) = match &c.rotation {
            Rotation::Base(v) => (Some(v.clone()), None),
            Rotation::Actuator(v) => (None, Some(v.clone())),
        };
        let args = (c.extension.clone(), rot, act).into_pyobject(py)?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}
