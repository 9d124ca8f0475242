"""Comparing a study's Python result with the CLI's --json output, to the last bit.

The rule of docs/python.md ("Studies"): the result is a dict with the keys of the JSON; a list of
numbers is a numpy array (NaN where the JSON has null), a list of lists of numbers a 2-D array;
every number is equal bit for bit; a `deployment` object is a `cannula.Deployment`.
"""

import math

import numpy as np

import cannula


def bits_equal(a, b):
    """Bitwise equality of two float arrays (NaN equal to NaN, -0.0 not equal to 0.0)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def _flat(values):
    for v in values:
        if isinstance(v, list):
            yield from _flat(v)
        else:
            yield v


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _numbers(values):
    """Whether a JSON list holds numbers (or nulls, with at least one number) only, at any
    depth of lists."""
    flat = list(_flat(values))
    return all(v is None or _is_number(v) for v in flat) and any(_is_number(v) for v in flat)


def _nan_for_null(values):
    return [
        _nan_for_null(v) if isinstance(v, list) else (math.nan if v is None else v)
        for v in values
    ]


def _deployment_matches(py, js, where):
    assert isinstance(py, cannula.Deployment), where
    assert py.steps == js["steps"] and py.samples == js["samples"], where
    assert len(py.waypoints) == len(js["waypoints"]), where
    for i, (a, b) in enumerate(zip(py.waypoints, js["waypoints"])):
        assert set(a) == set(b), f"{where}.waypoints[{i}]"
        for k in b:
            assert bits_equal(a[k], b[k]), f"{where}.waypoints[{i}].{k}"


def assert_matches(py, js, where="result", leave_out=()):
    """Asserts that the Python result `py` is the JSON value `js` (keys in `leave_out` of the
    top-level object are the ones the Python API leaves out, e.g. `seconds`)."""
    if isinstance(js, dict):
        assert isinstance(py, dict), f"{where}: a dict, got {type(py).__name__}"
        missing = set(js) - set(py) - set(leave_out)
        assert not missing, f"{where}: keys missing: {sorted(missing)}"
        for key, value in js.items():
            if key in leave_out:
                continue
            if key == "deployment" and isinstance(value, dict):
                _deployment_matches(py[key], value, f"{where}.{key}")
                continue
            assert_matches(py[key], value, f"{where}.{key}")
    elif isinstance(js, list) and js and _numbers(js):
        assert isinstance(py, np.ndarray), f"{where}: an array, got {type(py).__name__}"
        assert py.dtype == np.float64, where
        assert bits_equal(py, _nan_for_null(js)), f"{where}: {py!r} != {js!r}"
    elif isinstance(js, list):
        if not js and isinstance(py, np.ndarray):
            assert py.size == 0, where
            return
        assert isinstance(py, list), f"{where}: a list, got {type(py).__name__}"
        assert len(py) == len(js), f"{where}: {len(py)} items, not {len(js)}"
        for i, (a, b) in enumerate(zip(py, js)):
            assert_matches(a, b, f"{where}[{i}]")
    elif isinstance(js, float):
        assert isinstance(py, float), f"{where}: a float, got {py!r}"
        assert bits_equal(py, js), f"{where}: {py!r} != {js!r}"
    else:
        # Strings, booleans, integers, null: equal and of the same type.
        assert type(py) is type(js) and py == js, f"{where}: {py!r} != {js!r}"


def as_json(py):
    """A Python result as the JSON value it stands for (arrays as lists, NaN as null), to
    compare two Python results with `assert_matches`."""
    if isinstance(py, dict):
        return {k: as_json(v) for k, v in py.items() if not isinstance(v, (cannula.FtlResult,))}
    if isinstance(py, np.ndarray):
        return [as_json(v) for v in py.tolist()] if py.ndim else as_json(float(py))
    if isinstance(py, list):
        return [as_json(v) for v in py]
    if isinstance(py, float) and math.isnan(py):
        return None
    return py
