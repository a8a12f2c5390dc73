//! numpy arrays in: real numbers and whole numbers with their shape, or a `ParameterError`
//! naming the argument.

use std::format;
use std::string::String;
use std::vec::Vec;

use numpy::PyArrayMethods;
use pyo3::prelude::*;

use super::convert;
use super::errors;
use crate::scenario::{self, Input};

/// A numpy array (or anything `numpy.asarray` takes) of real numbers as `f64`s in row-major
/// order with its shape, or a `ParameterError` naming `field`: not numbers (bools, complex,
/// strings, objects) or another number of dimensions (the core refuses a value that is not
/// finite, `omnismc::segments`).
pub fn real_array(
    obj: &Bound<'_, PyAny>,
    field: &str,
    ndim: usize,
    expected: &str,
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = obj.py();
    let refuse = |value: Input, what: String| {
        errors::parameter(py, &scenario::ParameterError::new(field, value, what))
    };
    convert::unmasked(obj, field)?;
    let np = py.import("numpy")?;
    let arr = match np.call_method1("asarray", (obj,)) {
        Ok(a) => a,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyException>(py) => {
            return Err(refuse(
                Input::Unsupported(convert::repr(obj)),
                String::from(expected),
            ))
        }
        Err(e) => return Err(e),
    };
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") || shape.len() != ndim {
        let got = if matches!(kind.as_str(), "f" | "i" | "u") {
            format!("an array of shape {shape:?}")
        } else {
            format!("an array of dtype kind {kind:?} (not real numbers)")
        };
        return Err(refuse(Input::Unsupported(got), String::from(expected)));
    }
    let floats = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let floats = floats
        .cast_into::<numpy::PyArrayDyn<f64>>()
        .map_err(PyErr::from)?;
    let ro = floats.try_readonly()?;
    let data = ro.as_slice()?;
    let mut out = Vec::new();
    out.try_reserve_exact(data.len())
        .map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("{field}: out of memory")))?;
    out.extend_from_slice(data);
    Ok((out, shape))
}

/// Whole numbers from an integer array (not floats or bools), or a `ParameterError` naming
/// `field`.
pub fn index_array(obj: &Bound<'_, PyAny>, field: &str, expected: &str) -> PyResult<Vec<i64>> {
    let py = obj.py();
    let refuse = |value: Input| {
        errors::parameter(
            py,
            &scenario::ParameterError::new(field, value, String::from(expected)),
        )
    };
    convert::unmasked(obj, field)?;
    let np = py.import("numpy")?;
    let arr = match np.call_method1("asarray", (obj,)) {
        Ok(a) => a,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyException>(py) => {
            return Err(refuse(Input::Unsupported(convert::repr(obj))))
        }
        Err(e) => return Err(e),
    };
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") || shape.len() != 1 {
        return Err(refuse(Input::Unsupported(format!(
            "an array of dtype kind {kind:?} and shape {shape:?}"
        ))));
    }
    if kind == "u" {
        // Beyond i64 is beyond any log's length: refused below as out of range.
        let big: Vec<u64> = arr.call_method0("tolist")?.extract()?;
        return Ok(big
            .into_iter()
            .map(|v| i64::try_from(v).unwrap_or(i64::MAX))
            .collect());
    }
    arr.call_method0("tolist")?.extract()
}
