//! `Stepper`: a scenario advanced one control period at a time from Python (the gymnasium
//! environment's core).

use std::vec::Vec;

use numpy::PyArray1;
use pyo3::prelude::*;

use super::{errors, scenario::Scenario, user::three};
use crate::scenario::Stepper as CoreStepper;

/// A scenario advanced one control period at a time: `step(u)` holds the wheel inputs `u` for
/// one control period on the true plant (disturbance, actuator limits) and measures.
#[pyclass(module = "omnismc._core")]
pub struct Stepper {
    inner: CoreStepper,
}

#[pymethods]
impl Stepper {
    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: CoreStepper::new(&*Scenario::arg(scenario, "scenario")?),
        })
    }

    /// Back to the start; `seed` re-seeds the sensor's random streams (noise, lost samples).
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        self.inner
            .reset(seed)
            .map_err(|e| errors::parameter(py, &e))
    }

    /// Holds `u` for one control period; raises `DivergenceError` as a run does.
    fn step(&mut self, py: Python<'_>, u: &Bound<'_, PyAny>) -> PyResult<()> {
        let u = three(u, "u")?;
        self.inner.step(&u).map_err(|e| errors::core(py, "", e))
    }

    /// `[e, ė, β̇]` from the measurement: pose error (m, m, rad), its rate (m/s, m/s, rad/s)
    /// and the velocity (m/s, m/s, rad/s), shape (9,).
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (m, r) = (self.inner.measured(), self.inner.reference());
        let (pose, rate) = (m.fixed_rows::<3>(0), m.fixed_rows::<3>(3));
        let mut e = pose - r.position;
        // The heading error modulo 2π, as the controllers take it (a wrapped yaw works).
        e.z = crate::wrap_angle(e.z);
        let de = rate - r.velocity;
        let out: Vec<f64> = e
            .iter()
            .chain(de.iter())
            .chain(rate.iter())
            .copied()
            .collect();
        PyArray1::from_slice(py, &out)
    }

    /// The true pose error `β − β_d` now, shape (3,).
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (x, r) = (self.inner.state(), self.inner.reference());
        PyArray1::from_slice(py, (x.fixed_rows::<3>(0) - r.position).as_slice())
    }

    /// The scenario's own controller's command now (its adaptation advances).
    fn builtin<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.builtin().as_slice())
    }

    /// The input in force (after the actuator limits).
    #[getter]
    fn input<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.input().as_slice())
    }

    /// The true state `[x, y, φ, ẋ, ẏ, φ̇]` now.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.state().as_slice())
    }

    /// The time now, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Whether the scenario's `t_end` is reached.
    #[getter]
    fn done(&self) -> bool {
        self.inner.done()
    }
}
