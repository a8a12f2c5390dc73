//! Every exception and warning the extension raises is made here, as the `omnismc.errors`
//! classes: one typed constructor per class, whose parameters are its attributes.
//!
//! The classes stay defined in Python (`python/omnismc/errors.py`), resolved once when `_core`
//! initialises and held in a [`PyOnceLock`], rather than defined here as polars and
//! pydantic-core define theirs. In Python, `ParameterError` derives from both
//! `OmnismcError` and `ValueError` (one base is all `create_exception!` and
//! `#[pyclass(extends = ...)]` give); the classes pickle and copy as plain exceptions do
//! (`BaseException.__reduce__` with the instance's `__dict__`), which a `#[pyclass]` exception
//! would need code for; their docs are read where the API reference reads every other
//! docstring; and `SweepError` and the warnings that Python code raises live beside them. The
//! attribute names are written once, in the constructor of each class below, and
//! `tests/python/test_errors_contract.py` checks each class the extension raises for every
//! attribute its docs promise.

use std::string::{String, ToString};
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

use super::convert::input_to_py;
use crate::scenario::ParameterError;
use crate::{Error, STATE_NAMES};

/// The classes of `omnismc.errors` that the extension makes.
struct Classes {
    parameter_error: Py<PyType>,
    simulation_error: Py<PyType>,
    divergence_error: Py<PyType>,
    feasibility_warning: Py<PyType>,
}

/// The names of the classes in [`Classes`], as `omnismc.errors` spells them (exposed to
/// Python as `_core._ERRORS`, for the contract test).
pub const CLASSES: [&str; 4] = [
    "ParameterError",
    "SimulationError",
    "DivergenceError",
    "FeasibilityWarning",
];

static LOADED: PyOnceLock<Classes> = PyOnceLock::new();

/// The classes, imported from `omnismc.errors` on the first call (the module's initialisation
/// makes it: a broken `omnismc.errors` fails the import of `_core`, not a later raise).
fn classes(py: Python<'_>) -> PyResult<&'static Classes> {
    LOADED.get_or_try_init(py, || {
        let module = py.import("omnismc.errors")?;
        let [parameter_error, simulation_error, divergence_error, feasibility_warning] = CLASSES
            .map(|name| -> PyResult<Py<PyType>> {
                Ok(module.getattr(name)?.cast_into::<PyType>()?.unbind())
            });
        Ok(Classes {
            parameter_error: parameter_error?,
            simulation_error: simulation_error?,
            divergence_error: divergence_error?,
            feasibility_warning: feasibility_warning?,
        })
    })
}

/// Imports the classes (see [`classes`]); called when `_core` initialises.
pub fn load(py: Python<'_>) -> PyResult<()> {
    classes(py).map(|_| ())
}

/// An instance of `class`, made with `message` and the keyword arguments `attrs`.
fn instance<'py>(
    py: Python<'py>,
    class: &Py<PyType>,
    message: String,
    attrs: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(py);
    for (name, value) in attrs {
        kwargs.set_item(name, value)?;
    }
    class.bind(py).call((message,), Some(&kwargs))
}

/// The error to raise: `made` itself, or the error of making it.
fn raised(made: PyResult<Bound<'_, PyAny>>) -> PyErr {
    match made {
        Ok(obj) => PyErr::from_value(obj),
        Err(e) => e,
    }
}

/// `omnismc.ParameterError(message, field=, value=, expected=)`.
fn parameter_error<'py>(
    py: Python<'py>,
    message: String,
    field: &str,
    value: Bound<'py, PyAny>,
    expected: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let c = classes(py)?;
    instance(
        py,
        &c.parameter_error,
        message,
        &[
            ("field", field.into_pyobject(py)?.into_any()),
            ("value", value),
            ("expected", expected.into_pyobject(py)?.into_any()),
        ],
    )
}

/// Where a run diverged: the attributes of a `DivergenceError` beside its result.
struct Divergence<'a> {
    /// Integration step of the bad state.
    step: u64,
    /// Its time, s.
    time: f64,
    /// The state that failed.
    state: &'a [f64; 6],
    /// The name of the first component that tripped (one of [`STATE_NAMES`]).
    component: &'a str,
    /// The scenario's `state_bound`.
    bound: f64,
}

/// `omnismc.DivergenceError(message, step=, time=, state=, component=, bound=, result=)`;
/// without a `divergence`, only `result` (the class's defaults for the rest).
fn divergence_error<'py>(
    py: Python<'py>,
    message: String,
    divergence: Option<Divergence<'_>>,
    result: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = classes(py)?;
    let mut attrs: Vec<(&str, Bound<'py, PyAny>)> = Vec::with_capacity(6);
    if let Some(d) = divergence {
        attrs.push(("step", d.step.into_pyobject(py)?.into_any()));
        attrs.push(("time", d.time.into_pyobject(py)?.into_any()));
        attrs.push(("state", d.state.to_vec().into_pyobject(py)?.into_any()));
        attrs.push(("component", d.component.into_pyobject(py)?.into_any()));
        attrs.push(("bound", d.bound.into_pyobject(py)?.into_any()));
    }
    attrs.push(("result", result));
    instance(py, &c.divergence_error, message, &attrs)
}

/// `omnismc.SimulationError(message)`.
fn simulation_error(py: Python<'_>, message: String) -> PyResult<Bound<'_, PyAny>> {
    let c = classes(py)?;
    instance(py, &c.simulation_error, message, &[])
}

/// `omnismc.ParameterError` with `.field`, `.value` and `.expected`.
pub fn parameter(py: Python<'_>, e: &ParameterError) -> PyErr {
    let value = match &e.value {
        Some(v) => input_to_py(py, v),
        None => Ok(py.None().into_bound(py)),
    };
    raised(value.and_then(|v| parameter_error(py, e.to_string(), &e.field, v, &e.expected)))
}

/// A core error: validation as `ParameterError` (its field under `prefix`), divergence as
/// `DivergenceError` (without a result).
pub fn core(py: Python<'_>, prefix: &str, e: Error) -> PyErr {
    match e {
        Error::InvalidParameter { .. } => parameter(py, &ParameterError::at(prefix, e)),
        Error::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(e.to_string()),
        Error::Interrupted { .. } => simulation(py, e.to_string()),
        Error::Diverged { .. } => raised(divergence(py, &e, py.None().into_bound(py))),
    }
}

/// A `DivergenceError` instance (not raised) with `.step`, `.time`, `.state`, `.component`,
/// `.bound` and `.result`.
pub fn divergence<'py>(
    py: Python<'py>,
    e: &Error,
    result: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let at = match e {
        Error::Diverged {
            step,
            time,
            state,
            component,
            bound,
        } => Some(Divergence {
            step: *step,
            time: *time,
            state,
            component: STATE_NAMES.get(*component).copied().unwrap_or("?"),
            bound: *bound,
        }),
        _ => None,
    };
    divergence_error(py, e.to_string(), at, result)
}

/// `omnismc.SimulationError`.
pub fn simulation(py: Python<'_>, msg: String) -> PyErr {
    raised(simulation_error(py, msg))
}

/// Warns with `omnismc.FeasibilityWarning`, at the user's line: the first frame outside the
/// `omnismc` package.
pub fn warn_feasibility(py: Python<'_>, msg: &str) -> PyResult<()> {
    let cls = classes(py)?.feasibility_warning.bind(py);
    let text = std::ffi::CString::new(msg).unwrap_or_default();
    PyErr::warn(py, cls, &text, user_stacklevel(py))
}

/// `_core._sample_error(name)`: an instance of the named class of [`CLASSES`] made by its
/// constructor here, with sample values. For `tests/python/test_errors_contract.py`, which
/// reaches the others through the API too: a `SimulationError`'s paths (a panic, a lost
/// worker, a thread pool that cannot start) are bugs or failures no test can cause.
#[pyfunction]
pub fn _sample_error<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    match name {
        "ParameterError" => parameter_error(
            py,
            String::from("invalid mass = -1: expected a finite number > 0"),
            "mass",
            (-1.0f64).into_pyobject(py)?.into_any(),
            "a finite number > 0",
        ),
        "SimulationError" => simulation_error(py, String::from("a sample")),
        "DivergenceError" => {
            let e = Error::Diverged {
                step: 3,
                time: 3e-4,
                state: [1.0, 2.0, 3.0, 4.0, f64::INFINITY, 6.0],
                component: 4,
                bound: 1e6,
            };
            divergence(py, &e, py.None().into_bound(py))
        }
        "FeasibilityWarning" => {
            let c = classes(py)?;
            c.feasibility_warning.bind(py).call1(("a sample",))
        }
        _ => Err(pyo3::exceptions::PyValueError::new_err(std::format!(
            "not a class the extension makes: {name:?}; one of {CLASSES:?}"
        ))),
    }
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
