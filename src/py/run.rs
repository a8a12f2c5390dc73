//! Runs: `simulate`, `simulate_batch`, `feasibility`, with the GIL released while Rust works.

use std::format;
use std::string::{String, ToString};
use std::sync::Arc;
use std::vec::Vec;

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use super::convert::{input, repr, to_py};
use super::errors;
use super::scenario::{self, Scenario};
use crate::scenario::{Input, Outcome, ParameterError, ValidScenario};
use crate::Error;

/// Runs `f` with the GIL released; a panic (a bug) becomes `SimulationError`, not pyo3's
/// `PanicException`.
pub fn detached<R: Send>(py: Python<'_>, f: impl FnOnce() -> R + Send) -> PyResult<R> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|payload| {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            errors::simulation(
                py,
                format!("internal error in omnismc (please report it): {what}"),
            )
        })
}

fn rows<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(v.into_pyarray(py).reshape(shape)?.into_any())
}

/// The Python view of an outcome: the trace arrays, "metrics" (a dict) and "failure" (None,
/// or the `DivergenceError` that stopped the run, not raised, its `result` this dict).
fn outcome_dict<'py>(
    py: Python<'py>,
    s: &ValidScenario,
    outcome: Outcome,
) -> PyResult<Bound<'py, PyDict>> {
    let tr = outcome.trace;
    let n = tr.len();
    let d = PyDict::new(py);
    d.set_item("t", tr.t.into_pyarray(py))?;
    for (key, v, m) in [
        ("state", tr.state, 6),
        ("reference", tr.reference, 3),
        ("error", tr.error, 3),
        ("control", tr.control, 3),
        ("sliding", tr.sliding, 3),
        ("estimate", tr.estimate, 3),
    ] {
        d.set_item(key, rows(py, v, &[n, m])?)?;
    }
    let shape: Vec<usize> = core::iter::once(n)
        .chain(s.adaptation_shape().iter().copied())
        .collect();
    d.set_item("weights", rows(py, tr.adaptation, &shape)?)?;
    d.set_item("metrics", to_py(py, &outcome.metrics)?)?;
    match outcome.error {
        None => d.set_item("failure", py.None())?,
        Some(e) => d.set_item("failure", errors::divergence(py, &e, d.clone().into_any())?)?,
    }
    Ok(d)
}

fn warn_if_tight(py: Python<'_>, s: &ValidScenario) -> PyResult<()> {
    match s.tight_limits() {
        Some(f) => errors::warn_feasibility(
            py,
            &format!(
                "the reference needs {:.0}% of an actuator limit (peak feed-forward input {:.3}, rate {:.3}/s): little is left for feedback",
                100.0 / f.margin.unwrap_or(1.0),
                f.peak_input,
                f.peak_rate
            ),
        ),
        None => Ok(()),
    }
}

/// Runs a scenario with the GIL released; see `outcome_dict` for the result.
#[pyfunction]
#[pyo3(signature = (scenario, trace=true))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    trace: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = Scenario::arg(scenario, "scenario")?;
    warn_if_tight(py, &s)?;
    let run = Arc::clone(&s);
    let outcome = detached(py, move || run.run(trace))?.map_err(|e| errors::core(py, "", e))?;
    outcome_dict(py, &s, outcome)
}

/// Runs scenarios in parallel on `threads` threads (None: one per core) with the GIL released;
/// a list of results as `simulate` gives, in input order.
#[pyfunction]
#[pyo3(signature = (scenarios, threads=None, trace=true))]
fn simulate_batch<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
    trace: bool,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let threads = match threads.map(input).transpose()? {
        None | Some(Input::Null) => None,
        Some(Input::Int(t)) if (1..=1024).contains(&t) => Some(t as usize),
        Some(other) => {
            return Err(errors::parameter(
                py,
                &ParameterError::new("threads", other, "None or a whole number in [1, 1024]"),
            ))
        }
    };
    let not_a_list = || {
        errors::parameter(
            py,
            &ParameterError::new(
                "scenarios",
                Input::Unsupported(repr(scenarios)),
                "a sequence of omnismc.Scenario",
            ),
        )
    };
    if scenarios.is_instance_of::<PyString>() || scenarios.extract::<Scenario>().is_ok() {
        return Err(not_a_list());
    }
    let items: Vec<Bound<'py, PyAny>> = scenarios
        .try_iter()
        .and_then(|it| it.collect())
        .map_err(|_| not_a_list())?;
    let mut inner: Vec<ValidScenario> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let s = Scenario::arg(item, &format!("scenarios[{i}]"))?;
        warn_if_tight(py, &s)?;
        inner.push((*s).clone());
    }
    let outcomes = detached(py, || crate::scenario::run_batch(&inner, threads, trace))?
        .map_err(|e| errors::simulation(py, format!("could not start the thread pool: {e}")))?;
    inner
        .iter()
        .zip(outcomes)
        .map(|(s, o)| outcome_dict(py, s, o.map_err(|e: Error| errors::core(py, "", e))?))
        .collect()
}

/// What the scenario's reference needs of the actuators: "peak_input" and "peak_rate" of the
/// feed-forward on the controller's model, the limits, and "margin" (the smallest limit / need
/// ratio; None without limits).
#[pyfunction]
fn feasibility<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let s = Scenario::arg(scenario, "scenario")?;
    let run = Arc::clone(&s);
    let f = detached(py, move || run.feasibility())?;
    let d = PyDict::new(py);
    d.set_item("peak_input", f.peak_input)?;
    d.set_item("peak_rate", f.peak_rate)?;
    d.set_item("input_limit", s.scenario().input_limit)?;
    d.set_item("rate_limit", s.scenario().rate_limit)?;
    d.set_item("margin", f.margin)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::controller_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::read_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::write_toml, m)?)?;
    Ok(())
}
