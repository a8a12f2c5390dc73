//! `Scenario`: a validated scenario; every field through serde, none listed here.

use std::string::String;
use std::sync::Arc;
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{input, input_to_py, kwargs, to_py};
use super::errors;
use crate::scenario::{self, ControllerSpec, Input, ValidScenario, PAPER_SCENARIOS};

/// A closed-loop scenario: all settings of one run, validated (see `omnismc.paper_scenario`).
/// `Scenario(**fields)` builds one from its fields (missing ones take the paper's nominal
/// values); each field is also an attribute. Every field, its unit and default:
/// `help(omnismc.types.ScenarioDict)`; the rules of `replace`: `docs/guide.md`.
#[pyclass(module = "omnismc._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: Arc<ValidScenario>,
}

impl Scenario {
    fn wrap(py: Python<'_>, r: Result<ValidScenario, scenario::ParameterError>) -> PyResult<Self> {
        r.map(|v| Self { inner: Arc::new(v) })
            .map_err(|e| errors::parameter(py, &e))
    }

    /// A `Scenario` argument, or a `ParameterError` naming `field`.
    pub fn arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Arc<ValidScenario>> {
        obj.extract::<Scenario>().map(|s| s.inner).map_err(|_| {
            errors::parameter(
                obj.py(),
                &scenario::ParameterError::new(
                    field,
                    Input::Unsupported(super::convert::repr(obj)),
                    "an omnismc.Scenario",
                ),
            )
        })
    }
}

#[pymethods]
impl Scenario {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::wrap(py, scenario::Scenario::from_input(&kwargs(fields)?))
    }

    /// One of the paper's scenarios (`scenario_names()`) with a controller preset
    /// (`controller_names()`).
    #[staticmethod]
    #[pyo3(signature = (name=None, controller=None))]
    fn paper(
        py: Python<'_>,
        name: Option<&Bound<'_, PyAny>>,
        controller: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let text = |v: Option<&Bound<'_, PyAny>>, field: &str, default: &str| -> PyResult<String> {
            match v.map(input).transpose()? {
                None | Some(Input::Null) => Ok(String::from(default)),
                Some(Input::Str(s)) => Ok(s),
                Some(other) => Err(errors::parameter(
                    py,
                    &scenario::ParameterError::new(field, other, "a string"),
                )),
            }
        };
        let name = text(name, "scenario", "nominal")?;
        let controller = text(controller, "controller", "asmc_rbf")?;
        Self::wrap(py, scenario::Scenario::paper(&name, &controller))
    }

    /// A scenario from a dict of fields (missing ones take their defaults).
    #[staticmethod]
    fn from_dict(py: Python<'_>, fields: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap(py, scenario::Scenario::from_input(&input(fields)?))
    }

    /// A copy with the given fields overridden by the override rules (a dict merges into the
    /// current value, a new kind replaces it, None unsets), validated as a whole.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::wrap(py, self.inner.scenario().with(&kwargs(overrides)?))
    }

    /// Every field as plain data (None for unset optional fields): `Scenario(**s.to_dict()) == s`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.scenario().to_value())
    }

    /// The scenario as TOML text; `Scenario.from_toml` reads it back equal.
    fn to_toml(&self) -> String {
        self.inner.scenario().to_toml()
    }

    /// A scenario from TOML text (the fields at the top level).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        Self::wrap(py, scenario::Scenario::from_toml(text))
    }

    /// The initial state `[x, y, φ, ẋ, ẏ, φ̇]` the run starts from.
    #[getter]
    fn start_state(&self) -> Vec<f64> {
        self.inner.start_state().to_vec()
    }

    /// A field of the scenario, as `to_dict()` gives it.
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        super::convert::field(py, self.inner.scenario(), "Scenario", name)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<Scenario>()
            .is_ok_and(|o| o.inner.scenario() == self.inner.scenario())
    }

    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyAny>)> {
        Ok((PyTuple::empty(py), self.to_dict(py)?))
    }

    fn __repr__(&self) -> String {
        self.inner.scenario().summary()
    }
}

/// The paper's scenario names.
#[pyfunction]
pub fn scenario_names() -> Vec<&'static str> {
    PAPER_SCENARIOS.to_vec()
}

/// The controller presets `paper_scenario` and `controller=` accept.
#[pyfunction]
pub fn controller_names() -> Vec<&'static str> {
    ControllerSpec::PRESETS.to_vec()
}

/// Reads TOML text with the top-level tables named in `extra` taken out: `(scenario, dict)`.
#[pyfunction]
#[pyo3(signature = (text, extra=Vec::new()))]
pub fn read_toml<'py>(
    py: Python<'py>,
    text: &str,
    extra: Vec<String>,
) -> PyResult<(Scenario, Bound<'py, PyDict>)> {
    let names: Vec<&str> = extra.iter().map(String::as_str).collect();
    let (valid, taken) =
        scenario::Scenario::from_toml_with(text, &names).map_err(|e| errors::parameter(py, &e))?;
    let d = PyDict::new(py);
    for (k, v) in taken {
        d.set_item(k, input_to_py(py, &v)?)?;
    }
    Ok((
        Scenario {
            inner: Arc::new(valid),
        },
        d,
    ))
}

/// The scenario as TOML followed by the `extra` top-level tables.
#[pyfunction]
pub fn write_toml(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    extra: &Bound<'_, PyDict>,
) -> PyResult<String> {
    let s = Scenario::arg(scenario, "scenario")?;
    let mut tables = Vec::new();
    for (k, v) in extra.iter() {
        tables.push((k.extract::<String>()?, input(&v)?));
    }
    s.scenario()
        .to_toml_with(&tables)
        .map_err(|e| errors::parameter(py, &e))
}
