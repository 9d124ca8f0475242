//! Reading Python arguments: arrays of numbers (lists, tuples, numpy arrays) with their shape
//! checked, solver options, and numpy results that own their memory.

use cannula::SolverOptions;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::Failure;

/// The shape of an array for messages: `(2, 3)`, `(4,)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Any array-like as a float64 numpy array (`numpy.asarray(obj, dtype=float)`).
fn as_float_array<'py>(
    obj: &Bound<'py, PyAny>,
    key: &str,
) -> Result<Bound<'py, PyArrayDyn<f64>>, Failure> {
    let py = obj.py();
    let not_numbers = || {
        Failure::input(
            key,
            format!(
                "must be an array of numbers, got {}",
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ),
        )
    };
    let np = py
        .import("numpy")
        .map_err(|_| Failure::input(key, "numpy is not importable"))?;
    let kwargs = PyDict::new(py);
    kwargs
        .set_item("dtype", "float64")
        .map_err(|_| not_numbers())?;
    let arr = np
        .call_method("asarray", (obj,), Some(&kwargs))
        .map_err(|_| not_numbers())?;
    arr.cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| not_numbers())
}

/// A 1-D array of numbers from a list, a tuple or anything numpy reads as one.
pub fn vector(obj: &Bound<'_, PyAny>, key: &str) -> Result<Vec<f64>, Failure> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        return Ok(a.readonly().as_array().to_vec());
    }
    // Lists and tuples of numbers directly; anything else (nested lists included) through
    // numpy, which gives the shape for the message.
    let direct = |items: Vec<Bound<'_, PyAny>>| -> Option<Vec<f64>> {
        items.iter().map(|x| x.extract::<f64>().ok()).collect()
    };
    if let Ok(list) = obj.cast::<PyList>() {
        if let Some(v) = direct(list.iter().collect()) {
            return Ok(v);
        }
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        if let Some(v) = direct(tuple.iter().collect()) {
            return Ok(v);
        }
    }
    let arr = as_float_array(obj, key)?;
    if arr.ndim() != 1 {
        return Err(Failure::input(
            key,
            format!("must be a 1-D array, got shape {}", shape_text(arr.shape())),
        ));
    }
    Ok(arr.readonly().as_array().iter().copied().collect())
}

/// A 2-D array of `cols` columns, row by row (one row per configuration, one column per
/// tube); returns the values and the number of rows.
pub fn matrix(
    obj: &Bound<'_, PyAny>,
    key: &str,
    cols: usize,
) -> Result<(Vec<f64>, usize), Failure> {
    rows(
        obj,
        key,
        cols,
        "one row per configuration, one column per tube",
    )
}

/// A 2-D array of `cols` columns, row by row, `what` saying what rows and columns are in
/// messages; returns the values and the number of rows.
pub fn rows(
    obj: &Bound<'_, PyAny>,
    key: &str,
    cols: usize,
    what: &str,
) -> Result<(Vec<f64>, usize), Failure> {
    let arr = as_float_array(obj, key)?;
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || shape[1] != cols {
        return Err(Failure::input(
            key,
            format!(
                "must be an array of shape (M, {cols}) ({what}), got shape {}",
                shape_text(&shape)
            ),
        ));
    }
    Ok((
        arr.readonly().as_array().iter().copied().collect(),
        shape[0],
    ))
}

/// Values that must all be finite; the first that is not is named as `key[i]`, counted from
/// 1 as in the input files' keys.
pub fn finite(values: &[f64], key: &str) -> Result<(), Failure> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Failure::input(
            format!("{key}[{}]", i + 1),
            format!("must be a finite number, got {}", values[i]),
        )),
        None => Ok(()),
    }
}

/// Solver options from keyword arguments: `tolerance`, `max_iterations`, `max_step`,
/// `max_step_angle`, `continuation`, `prefer_stable` (see docs/solver.md); unknown keys and
/// bad values are errors naming the option.
pub fn options(kwargs: Option<&Bound<'_, PyDict>>) -> Result<SolverOptions, Failure> {
    let mut o = SolverOptions::default();
    let Some(kwargs) = kwargs else {
        return Ok(o);
    };
    for (k, v) in kwargs.iter() {
        let key: String = k.extract().unwrap_or_default();
        let number = || {
            v.extract::<f64>()
                .map_err(|_| Failure::input(key.as_str(), "must be a number"))
        };
        let flag = || {
            v.extract::<bool>()
                .map_err(|_| Failure::input(key.as_str(), "must be True or False"))
        };
        match key.as_str() {
            "tolerance" => o.tolerance = number()?,
            "max_step" => o.max_step = number()?,
            "max_step_angle" => o.max_step_angle = number()?,
            "max_iterations" => {
                o.max_iterations = v.extract::<usize>().map_err(|_| {
                    Failure::input("max_iterations", "must be a non-negative integer")
                })?
            }
            "continuation" => o.continuation = flag()?,
            "prefer_stable" => o.prefer_stable = flag()?,
            _ => {
                return Err(Failure::input(
                    key.as_str(),
                    "unknown solver option; the options are tolerance, max_iterations, max_step, \
                     max_step_angle, continuation and prefer_stable",
                ))
            }
        }
    }
    o.validate().map_err(|e| Failure::from(&e))?;
    Ok(o)
}

/// A new 1-D float64 array holding a copy of `data` (numpy owns its memory).
pub fn array1<'py>(py: Python<'py>, data: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, data)
}

/// A new 1-D float64 array of optional values, NaN where a value is absent (`null` in the
/// CLI's JSON: a tube that is not present).
pub fn array1_or_nan<'py>(py: Python<'py>, data: &[Option<f64>]) -> Bound<'py, PyArray1<f64>> {
    let v: Vec<f64> = data.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
    array1(py, &v)
}

/// A count given in Python (`steps=`, `points=`, …) that must be at least `min`: InputError
/// naming `key` otherwise.
pub fn count(key: &str, x: i64, min: i64) -> Result<usize, Failure> {
    if x < min {
        Err(Failure::input(
            key,
            format!("must be at least {min}, got {x}"),
        ))
    } else {
        usize::try_from(x).map_err(|_| Failure::input(key, format!("is too large, got {x}")))
    }
}

/// A new C-ordered float64 array of `shape` holding a copy of `data` (numpy owns its memory).
pub fn array<'py>(py: Python<'py>, data: &[f64], shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    let arr = PyArrayDyn::<f64>::zeros(py, shape, false);
    // SAFETY: the array was just created here, is C-contiguous, and nothing else refers to it.
    if let Ok(out) = unsafe { arr.as_slice_mut() } {
        if out.len() == data.len() {
            out.copy_from_slice(data);
        }
    }
    arr
}

/// Checks that `count` values of `bytes_each` bytes can be allocated, before anything is:
/// the product must fit in `isize` and the allocator must grant it (probed with
/// `try_reserve_exact` and released at once). Rust aborts the process when an allocation
/// fails, so a request no machine could hold (`backbone(points=10**12)`) must become a
/// Python `MemoryError` here instead.
pub fn ensure_memory(key: &str, count: usize, bytes_each: usize) -> Result<(), Failure> {
    let too_big = || {
        Failure::Memory(format!(
            "{key}: {count} values of {bytes_each} bytes do not fit in this machine's memory"
        ))
    };
    let bytes = count
        .checked_mul(bytes_each)
        .filter(|&b| b <= isize::MAX as usize)
        .ok_or_else(too_big)?;
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| too_big())
}

/// Most threads `solve_many` starts for one call (`threads=`): far more than any machine's
/// cores, few enough that a typo (`threads=10**6`) cannot exhaust the system's threads.
pub const MAX_THREADS: i64 = 1024;
