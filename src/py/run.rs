//! Runs: `simulate`, `simulate_batch`, `feasibility`, with the GIL released while Rust works.

use std::format;
use std::sync::Arc;
use std::vec::Vec;

use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice, PyString, PyTuple};

use super::convert::{input, repr, to_py};
use super::detach::{detached, interruptible};
use super::errors;
use super::scenario::{self, Scenario};
use super::user::{PyController, PyReference};
use crate::metrics::Metrics;
use crate::scenario::{
    AnyController, BatchError, Input, Isa, IsaSource, LaneSettings, Outcome, ParameterError,
    Precision, RunControl, ValidScenario, TRACE_FIELDS,
};
use crate::Error;
use crate::{State, Trajectory};

/// The Python name of each trace field (the adaptation state is the ASMC-RBF's weights).
fn key(field: &str) -> &str {
    match field {
        "adaptation" => "weights",
        f => f,
    }
}

/// The array shape of a trace field of `rows` rows: `(rows,)` for time, `(rows, m)`, and
/// `(rows, *adaptation_shape)` for the adaptation state.
fn shape(rows: usize, values: Option<usize>, adaptation_shape: &[usize]) -> Vec<usize> {
    let row: &[usize] = match values {
        Some(1) => &[],
        Some(ref m) => core::slice::from_ref(m),
        None => adaptation_shape,
    };
    core::iter::once(rows).chain(row.iter().copied()).collect()
}

/// The Python view of an outcome: the trace arrays, "metrics" (a dict) and "failure" (None,
/// or the `DivergenceError` that stopped the run, not raised, its `result` this dict).
fn outcome_dict<'py>(
    py: Python<'py>,
    adaptation_shape: &[usize],
    outcome: Outcome,
) -> PyResult<Bound<'py, PyDict>> {
    let n = outcome.trace.len();
    let mut arrays = Vec::with_capacity(TRACE_FIELDS.len());
    for ((_, m), v) in TRACE_FIELDS.iter().zip(outcome.trace.into_columns()) {
        arrays.push(
            v.into_pyarray(py)
                .reshape(shape(n, *m, adaptation_shape))?
                .into_any(),
        );
    }
    let d = result_dict(
        py,
        arrays,
        &outcome.metrics,
        outcome.error,
        outcome.arithmetic,
    )?;
    d.set_item("lanes_isa", outcome.lanes.map(Isa::name))?;
    Ok(d)
}

/// The result dict of a run: its trace arrays (in the order of `TRACE_FIELDS`), metrics,
/// failure (see `outcome_dict`) and "precision", the floating-point type it ran in ("f64", or
/// "f32" in the f32 lanes: `Outcome::arithmetic`).
fn result_dict<'py>(
    py: Python<'py>,
    arrays: Vec<Bound<'py, PyAny>>,
    metrics: &Metrics,
    error: Option<Error>,
    arithmetic: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("precision", arithmetic)?;
    for ((field, _), a) in TRACE_FIELDS.iter().zip(arrays) {
        d.set_item(key(field), a)?;
    }
    d.set_item("metrics", to_py(py, metrics)?)?;
    match error {
        None => d.set_item("failure", py.None())?,
        Some(e) => d.set_item("failure", errors::divergence(py, &e, d.clone().into_any())?)?,
    }
    Ok(d)
}

/// A run of the scenario's own controller and reference whose trace is written straight into
/// numpy arrays, allocated here uninitialised (`numpy.empty`: no zeroing, no copy after; the
/// pages of a long trace are touched on a helper thread ahead of the writer). The arrays are
/// cut to the rows written when the run stops early.
fn simulate_traced<'py>(
    py: Python<'py>,
    s: &ValidScenario,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (rows, bytes) = s.trace_room().map_err(|e| errors::core(py, "", e))?;
    let empty = py.import("numpy")?.getattr("empty")?;
    let mut arrays = Vec::with_capacity(TRACE_FIELDS.len());
    for (_, m) in TRACE_FIELDS {
        let a = empty
            .call1((PyTuple::new(py, shape(rows, m, s.adaptation_shape()))?,))
            .map_err(|e| {
                if e.is_instance_of::<PyMemoryError>(py) {
                    errors::core(py, "", Error::OutOfMemory { bytes })
                } else {
                    e
                }
            })?;
        arrays.push(a.cast_into::<PyArrayDyn<f64>>()?);
    }
    let mut guards = arrays
        .iter()
        .map(|a| a.try_readwrite())
        .collect::<Result<Vec<_>, _>>()?;
    let mut slices = guards
        .iter_mut()
        .map(|g| g.as_slice_mut())
        .collect::<Result<Vec<_>, _>>()?
        .into_iter();
    let buffers = core::array::from_fn(|_| slices.next().unwrap_or_default());
    let steps = s.config().steps();
    let recorded = interruptible(py, steps, progress, |c| s.run_into(buffers, c))?
        .map_err(|e| errors::core(py, "", e))?;
    drop(guards);
    let cut = (recorded.rows < rows).then(|| PySlice::new(py, 0, recorded.rows as isize, 1));
    let arrays = arrays
        .into_iter()
        .map(|a| match &cut {
            Some(c) => a.get_item(c),
            None => Ok(a.into_any()),
        })
        .collect::<PyResult<Vec<_>>>()?;
    // A single run: `f64`, as every run outside the f32 lanes.
    result_dict(py, arrays, &recorded.metrics, recorded.error, "f64")
}

fn warn_if_tight(py: Python<'_>, s: &ValidScenario) -> PyResult<()> {
    warn_if(py, s.tight_limits())
}

/// Warns with `FeasibilityWarning` when `feasibility` is tight (see [`warn_if_tight`]).
fn warn_if(py: Python<'_>, feasibility: Option<crate::scenario::Feasibility>) -> PyResult<()> {
    let Some(f) = feasibility.and_then(crate::scenario::Feasibility::tight) else {
        return Ok(());
    };
    let msg = match f.plant_margin {
        Some(m) if m < 1.0 => format!(
            "the true plant (plant_params) needs {:.0}% of an actuator limit (peak feed-forward input {:.3}, rate {:.3}/s): the reference is out of its reach, though the controller's model needs only {:.0}%",
            100.0 / m,
            f.plant_peak_input,
            f.plant_peak_rate,
            100.0 / f.margin.unwrap_or(1.0)
        ),
        _ => format!(
            "the reference needs {:.0}% of an actuator limit (peak feed-forward input {:.3}, rate {:.3}/s): little is left for feedback",
            100.0 / f.margin.unwrap_or(1.0),
            f.peak_input,
            f.peak_rate
        ),
    };
    errors::warn_feasibility(py, &msg)
}

/// Runs a scenario with the GIL released, interruptible (Ctrl-C), calling
/// `progress(steps_done, steps)` every 20 ms when given; see `outcome_dict` for the result.
/// With a Python `controller` or `reference` (see `user.rs`) it runs with the GIL held.
#[pyfunction]
#[pyo3(signature = (scenario, trace=true, progress=None, controller=None, reference=None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    trace: bool,
    progress: Option<&Bound<'py, PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    reference: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = Scenario::arg(scenario, "scenario")?;
    let (controller, reference) = (
        controller.filter(|c| !c.is_none()),
        reference.filter(|r| !r.is_none()),
    );
    if controller.is_some() || reference.is_some() {
        return simulate_user(py, &s, trace, controller, reference);
    }
    warn_if_tight(py, &s)?;
    let progress = progress.filter(|p| !p.is_none());
    if trace {
        return simulate_traced(py, &s, progress);
    }
    let run = Arc::clone(&s);
    let steps = s.config().steps();
    let outcome = interruptible(py, steps, progress, move |c| run.run_with(trace, c))?
        .map_err(|e| errors::core(py, "", e))?;
    outcome_dict(py, s.adaptation_shape(), outcome)
}

/// A run with the user's controller and/or reference. Their first exception is raised
/// unchanged, its attribute `omnismc_partial` holding the outcome up to the stop.
fn simulate_user<'py>(
    py: Python<'py>,
    s: &ValidScenario,
    trace: bool,
    controller: Option<&Bound<'py, PyAny>>,
    reference: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let control = RunControl::every_step();
    let user_reference = reference
        .map(|f| PyReference::new(f, &control))
        .transpose()?;
    let (outcome, user_error, shape) = match &user_reference {
        Some(r) => {
            let parts = s.parts_for(r);
            if let Some(e) = r.take_error() {
                return Err(e);
            }
            let parts = parts.map_err(|e| errors::parameter(py, &e))?;
            warn_if(py, parts.feasibility)?;
            run_user(
                s,
                trace,
                &control,
                controller,
                r,
                &parts.start,
                parts.controller,
            )?
        }
        None => {
            warn_if_tight(py, s)?;
            let start = State::from(s.start_state());
            run_user(
                s,
                trace,
                &control,
                controller,
                s.reference(),
                &start,
                s.controller(),
            )?
        }
    };
    let outcome = outcome.map_err(|e| errors::core(py, "", e))?;
    let error = user_error.or_else(|| user_reference.as_ref().and_then(|r| r.take_error()));
    let shape = if controller.is_some() {
        &[0usize][..]
    } else {
        shape
    };
    let d = outcome_dict(py, shape, outcome)?;
    match error {
        Some(e) => {
            e.value(py).setattr("omnismc_partial", d)?;
            Err(e)
        }
        None => Ok(d),
    }
}

type UserRun = (Result<Outcome, Error>, Option<PyErr>, &'static [usize]);

fn run_user<'py, R: Trajectory<f64> + ?Sized>(
    s: &ValidScenario,
    trace: bool,
    control: &'py RunControl,
    controller: Option<&Bound<'py, PyAny>>,
    reference: &R,
    start: &State<f64>,
    builtin: AnyController,
) -> PyResult<UserRun> {
    Ok(match controller {
        Some(obj) => {
            let mut c = PyController::new(obj, s.scenario().surface, control)?;
            let out = s.run_parts(trace, control, &mut c, reference, start);
            (out, c.error.take(), &[0])
        }
        None => (
            s.run_parts(trace, control, builtin, reference, start),
            None,
            s.adaptation_shape(),
        ),
    })
}

/// The lanes' instruction set a caller names: `None` or "auto" for the choice of
/// `OMNISMC_LANES_ISA` or the calibration.
fn asked_isa(py: Python<'_>, lanes_isa: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Isa>> {
    match lanes_isa.map(input).transpose()? {
        None | Some(Input::Null) => Ok(None),
        Some(Input::Str(name)) if name.trim().eq_ignore_ascii_case("auto") => Ok(None),
        Some(Input::Str(name)) => Isa::from_name(&name).map(Some).ok_or(Input::Str(name)),
        Some(other) => Err(other),
    }
    .map_err(|bad| {
        let expected = format!("None, \"auto\" or one of {:?}", Isa::NAMES);
        errors::parameter(py, &ParameterError::new("lanes_isa", bad, expected))
    })
}

/// Runs scenarios in parallel on `threads` threads (None: one per core) with the GIL released,
/// compatible ones in lanes with `precision` ("exact", "fast", "f32", or "one_by_one": one by
/// one) on the instruction set `lanes_isa` (None: `OMNISMC_LANES_ISA`'s, else the fastest
/// measured); a list of results as `simulate` gives, in input order, each with "lanes_isa" (the
/// instruction set of its lanes, None when it ran alone) and "precision" ("f64" or "f32"). With
/// "f32" every scenario runs in the f32 lanes; one they cannot run is refused at `precision`.
#[pyfunction]
#[pyo3(signature = (scenarios, threads=None, trace=true, precision=None, lanes_isa=None))]
fn simulate_batch<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
    trace: bool,
    precision: Option<&Bound<'py, PyAny>>,
    lanes_isa: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let precision = match precision.map(input).transpose()? {
        None | Some(Input::Null) => Ok(Precision::Exact),
        Some(Input::Str(name)) => Precision::from_name(&name).ok_or(Input::Str(name)),
        Some(other) => Err(other),
    }
    .map_err(|bad| {
        errors::parameter(
            py,
            &ParameterError::new("precision", bad, format!("one of {:?}", Precision::NAMES)),
        )
    })?;
    let settings = LaneSettings {
        precision,
        isa: asked_isa(py, lanes_isa)?,
    };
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
    let mut inner: Vec<ValidScenario> = Vec::new();
    inner.try_reserve_exact(items.len()).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot hold {} scenarios in memory: run them in smaller batches",
            items.len()
        ))
    })?;
    for (i, item) in items.iter().enumerate() {
        let s = Scenario::arg(item, &format!("scenarios[{i}]"))?;
        warn_if_tight(py, &s)?;
        inner.push((*s).clone());
    }
    let steps = inner
        .iter()
        .map(|s| s.config().steps())
        .fold(0u64, u64::saturating_add);
    let outcomes = interruptible(py, steps, None, |c| {
        crate::scenario::run_batch(&inner, threads, trace, c, settings)
    })?
    .map_err(|e| match e {
        BatchError::Refused(e) => errors::core(py, "", e),
        BatchError::Isa(e) => errors::parameter(py, &e.into()),
        BatchError::Precision(e) => errors::parameter(py, &e),
        BatchError::ThreadPool(e) => {
            errors::simulation(py, format!("could not start the thread pool: {e}"))
        }
    })?;
    inner
        .iter()
        .zip(outcomes)
        .map(|(s, o)| {
            outcome_dict(
                py,
                s.adaptation_shape(),
                o.map_err(|e: Error| errors::core(py, "", e))?,
            )
        })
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
    d.set_item("plant_peak_input", f.plant_peak_input)?;
    d.set_item("plant_peak_rate", f.plant_peak_rate)?;
    d.set_item("plant_margin", f.plant_margin)?;
    Ok(d)
}

/// The lanes' instruction sets: "available" (what this CPU runs, widest first), "env"
/// (`OMNISMC_LANES_ISA`, None when unset) and, per lane precision ("exact", "fast", "f32"), the
/// one a batch would take ("isa"), why ("source": "env" or "measured") and the calibration's
/// best time of a lane-step on each ("ns_per_lane_step"). Runs the calibration if it has not
/// run (a few milliseconds per precision, GIL released); an invalid `OMNISMC_LANES_ISA` raises.
#[pyfunction]
fn lanes_info(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let available: Vec<&str> = Isa::available().into_iter().map(Isa::name).collect();
    d.set_item("available", available)?;
    d.set_item("env", std::env::var(crate::scenario::ISA_ENV).ok())?;
    for (name, precision) in [
        ("exact", Precision::Exact),
        ("fast", Precision::Fast),
        ("f32", Precision::F32),
    ] {
        let path = detached(py, move || crate::scenario::lanes_path(precision, None))?
            .map_err(|e| errors::parameter(py, &e.into()))?;
        let calibration = detached(py, move || crate::scenario::calibration(precision))?;
        let p = PyDict::new(py);
        p.set_item("isa", path.isa.name())?;
        let source = match path.source {
            IsaSource::Env => "env",
            IsaSource::Measured => "measured",
            IsaSource::Caller => "caller",
        };
        p.set_item("source", source)?;
        let times = PyDict::new(py);
        for (isa, ns) in &calibration.ns_per_lane_step {
            times.set_item(isa.name(), ns)?;
        }
        p.set_item("ns_per_lane_step", times)?;
        p.set_item("measured_fastest", calibration.fastest.name())?;
        d.set_item(name, p)?;
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(lanes_info, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::controller_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::read_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::write_toml, m)?)?;
    Ok(())
}
