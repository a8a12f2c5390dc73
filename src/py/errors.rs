//! Every exception the extension raises is made here, as the `omnismc.errors` classes.

use std::string::{String, ToString};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};

use super::convert::input_to_py;
use crate::scenario::ParameterError;
use crate::{Error, STATE_NAMES};

fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    py.import("omnismc.errors")?
        .getattr(name)?
        .cast_into::<PyType>()
        .map_err(PyErr::from)
}

fn make(py: Python<'_>, name: &str, msg: String, attrs: Bound<'_, PyDict>) -> PyErr {
    match class(py, name).and_then(|cls| cls.call((msg,), Some(&attrs))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(e) => e,
    }
}

/// `omnismc.ParameterError` with `.field`, `.value` and `.expected`.
pub fn parameter(py: Python<'_>, e: &ParameterError) -> PyErr {
    let attrs = PyDict::new(py);
    let value = match &e.value {
        Some(v) => input_to_py(py, v),
        None => Ok(py.None().into_bound(py)),
    };
    let filled = value.and_then(|v| {
        attrs.set_item("field", &e.field)?;
        attrs.set_item("value", v)?;
        attrs.set_item("expected", &e.expected)
    });
    match filled {
        Ok(()) => make(py, "ParameterError", e.to_string(), attrs),
        Err(err) => err,
    }
}

/// A core error: validation as `ParameterError` (its field under `prefix`), divergence as
/// `DivergenceError` (without a result).
pub fn core(py: Python<'_>, prefix: &str, e: Error) -> PyErr {
    match e {
        Error::InvalidParameter { .. } => parameter(py, &ParameterError::at(prefix, e)),
        Error::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(e.to_string()),
        Error::Interrupted { .. } => simulation(py, e.to_string()),
        Error::Diverged { .. } => match divergence(py, &e, py.None().into_bound(py)) {
            Ok(err) => PyErr::from_value(err),
            Err(err) => err,
        },
    }
}

/// A `DivergenceError` instance (not raised) with `.step`, `.time`, `.state`, `.component`,
/// `.bound` and `.result`.
pub fn divergence<'py>(
    py: Python<'py>,
    e: &Error,
    result: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let attrs = PyDict::new(py);
    if let Error::Diverged {
        step,
        time,
        state,
        component,
        bound,
    } = e
    {
        attrs.set_item("step", step)?;
        attrs.set_item("time", time)?;
        attrs.set_item("state", state.to_vec())?;
        attrs.set_item(
            "component",
            STATE_NAMES.get(*component).copied().unwrap_or("?"),
        )?;
        attrs.set_item("bound", bound)?;
    }
    attrs.set_item("result", result)?;
    class(py, "DivergenceError")?.call((e.to_string(),), Some(&attrs))
}

/// `omnismc.SimulationError`.
pub fn simulation(py: Python<'_>, msg: String) -> PyErr {
    make(py, "SimulationError", msg, PyDict::new(py))
}

/// Warns with `omnismc.FeasibilityWarning`, at the user's line: the first frame outside the
/// `omnismc` package.
pub fn warn_feasibility(py: Python<'_>, msg: &str) -> PyResult<()> {
    let cls = class(py, "FeasibilityWarning")?;
    let text = std::ffi::CString::new(msg).unwrap_or_default();
    PyErr::warn(py, &cls, &text, user_stacklevel(py))
}

/// The `stacklevel` of `warnings.warn` from the extension that names the innermost frame not
/// in the `omnismc` package (1 is the extension's Python caller).
fn user_stacklevel(py: Python<'_>) -> i32 {
    let ours = |frame: &Bound<'_, PyAny>| -> bool {
        frame
            .getattr("f_globals")
            .and_then(|g| g.get_item("__name__"))
            .and_then(|n| n.extract::<String>())
            .is_ok_and(|n| n == "omnismc" || n.starts_with("omnismc."))
    };
    let Ok(mut frame) = py
        .import("sys")
        .and_then(|sys| sys.call_method1("_getframe", (0,)))
    else {
        return 1;
    };
    let mut level = 1;
    while ours(&frame) {
        match frame.getattr("f_back") {
            Ok(back) if !back.is_none() => frame = back,
            _ => break,
        }
        level += 1;
    }
    level
}
