//! `_FirmwareLoop`: the host's side of processor-in-the-loop (`omnismc.pil`). The scenario's
//! true plant stepped one control period at a time (the core's `Stepper`), the sample the
//! target is sent (17 `f32`, the link protocol's SAMPLE payload) and the host's own `f32` run
//! of the same controller on exactly those inputs, to compare the target's output bit for bit.

use std::sync::Arc;
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::types::PyBytes;

use super::{errors, scenario::Scenario};
use crate::controller::{AsmcRbf, Controller, SlidingMode, Smc, Status};
use crate::scenario::{AnyController, Input, ParameterError, Stepper, ValidScenario};
use crate::trajectory::Reference;
use crate::State;

/// Values of a SAMPLE payload: t, the measured state (6), the reference position, velocity
/// and acceleration (3 each), the period.
const SAMPLE_VALUES: usize = 17;

/// The scenario's controller in `f32`, as the firmware builds it from `omnismc export rust`.
#[allow(clippy::large_enum_variant)] // one per PIL run
enum HostController {
    Smc(Smc<f32>),
    AsmcRbf(AsmcRbf<f32>),
    SlidingMode(SlidingMode<f32>),
}

/// The host's side of a PIL run: see the module documentation.
#[pyclass(name = "_FirmwareLoop", module = "omnismc._core", unsendable)]
pub struct FirmwareLoop {
    stepper: Stepper,
    controller: HostController,
    /// 0 SMC, 1 ASMC-RBF, 2 the normalised ASMC-RBF, 3 the sliding-mode family (the
    /// protocol's kind byte).
    kind: u8,
    adaptation_len: usize,
    steady_from: f64,
    /// `max(|e_x|, |e_y|)` of the true state over the steady-state window so far, m.
    steady_state_error: f64,
}

fn refuse(py: Python<'_>, field: &str, got: Input, expected: &str) -> PyErr {
    errors::parameter(py, &ParameterError::new(field, got, expected))
}

impl FirmwareLoop {
    fn build(py: Python<'_>, valid: Arc<ValidScenario>) -> PyResult<Self> {
        let beyond = |e: crate::Error| {
            refuse(
                py,
                "scenario",
                Input::Unsupported(std::format!("a controller beyond f32 ({e})")),
                "a scenario whose controller settings fit f32 (firmware runs it in f32)",
            )
        };
        let (controller, kind, adaptation_len) = match valid.controller() {
            AnyController::Smc(c) => (HostController::Smc(c.cast().map_err(beyond)?), 0, 0),
            AnyController::AsmcRbf(c) => {
                let raw = c.settings().input_scale.iter().all(|s| *s == 1.0);
                let len = c.adaptation().len();
                (
                    HostController::AsmcRbf(c.cast().map_err(beyond)?),
                    if raw { 1 } else { 2 },
                    len,
                )
            }
            AnyController::SlidingMode(c) => {
                let len = c.adaptation().len();
                (
                    HostController::SlidingMode(c.cast().map_err(beyond)?),
                    3,
                    len,
                )
            }
        };
        Ok(Self {
            stepper: Stepper::new(&valid),
            controller,
            kind,
            adaptation_len,
            steady_from: valid.scenario().metrics.steady_state_from,
            steady_state_error: f64::NAN,
        })
    }
}

/// Little-endian `f32`s of `bytes` (a whole number of them), or None.
fn f32s<const N: usize>(bytes: &[u8]) -> Option<[f32; N]> {
    if bytes.len() != 4 * N {
        return None;
    }
    let mut v = [0.0f32; N];
    for (slot, b) in v.iter_mut().zip(bytes.chunks_exact(4)) {
        *slot = f32::from_le_bytes(b.try_into().ok()?);
    }
    Some(v)
}

#[pymethods]
impl FirmwareLoop {
    #[new]
    fn new(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::build(py, Scenario::arg(scenario, "scenario")?)
    }

    /// The protocol's controller kind: 0 SMC, 1 ASMC-RBF, 2 the normalised ASMC-RBF (input
    /// scales other than 1), 3 the sliding-mode family.
    #[getter]
    fn kind(&self) -> u8 {
        self.kind
    }

    /// Values of the controller's adaptation state (0 for SMC; the family's internal state, 0
    /// to 12).
    #[getter]
    fn adaptation_len(&self) -> usize {
        self.adaptation_len
    }

    /// This control period's SAMPLE payload (68 bytes: t s, the measured state, the reference
    /// position, velocity and acceleration, the period s; each rounded to `f32`).
    fn sample<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let s = &self.stepper;
        let (m, r) = (s.measured(), s.reference());
        let mut values = Vec::with_capacity(SAMPLE_VALUES);
        values.push(s.time());
        values.extend(m.iter().copied());
        for v in [&r.position, &r.velocity, &r.acceleration] {
            values.extend(v.iter().copied());
        }
        values.push(s.scenario().config().control_period());
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| (*v as f32).to_le_bytes())
            .collect();
        PyBytes::new(py, &bytes)
    }

    /// The host's `f32` controller on a SAMPLE payload: `(u bytes (3 f32), status)`, the
    /// status as the C API's (`0` ok, `4` held last).
    fn host_update<'py>(
        &mut self,
        py: Python<'py>,
        payload: &[u8],
    ) -> PyResult<(Bound<'py, PyBytes>, i32)> {
        let Some(v) = f32s::<SAMPLE_VALUES>(payload) else {
            return Err(refuse(
                py,
                "payload",
                Input::Unsupported(std::format!("{} bytes", payload.len())),
                "the 68 bytes of a SAMPLE payload",
            ));
        };
        let [t, x, y, phi, vx, vy, w, px, py_, pphi, vxd, vyd, wd, ax, ay, aw, period] = v;
        let state = State::<f32>::from([x, y, phi, vx, vy, w]);
        let reference = Reference {
            position: nalgebra::Vector3::new(px, py_, pphi),
            velocity: nalgebra::Vector3::new(vxd, vyd, wd),
            acceleration: nalgebra::Vector3::new(ax, ay, aw),
        };
        let d = match &mut self.controller {
            HostController::Smc(c) => c.sample(t, &state, &reference, period),
            HostController::AsmcRbf(c) => c.sample(t, &state, &reference, period),
            HostController::SlidingMode(c) => c.sample(t, &state, &reference, period),
        };
        let status = match d.status() {
            Status::Ok => 0,
            Status::HeldLast => 4,
        };
        let bytes: Vec<u8> = d.u.iter().flat_map(|u| u.to_le_bytes()).collect();
        Ok((PyBytes::new(py, &bytes), status))
    }

    /// Holds the target's output `u` (3 f32 as little-endian bytes) for one control period on
    /// the true plant (actuator limits, delay) and measures; raises `DivergenceError` as a run
    /// does.
    fn step(&mut self, py: Python<'_>, u: &[u8]) -> PyResult<()> {
        let Some(u) = f32s::<3>(u) else {
            return Err(refuse(
                py,
                "u",
                Input::Unsupported(std::format!("{} bytes", u.len())),
                "3 f32 as 12 little-endian bytes",
            ));
        };
        let u = nalgebra::Vector3::from(u.map(f64::from));
        self.stepper.step(&u).map_err(|e| errors::core(py, "", e))?;
        let s = &self.stepper;
        if s.time() >= self.steady_from {
            let e = s.state().fixed_rows::<2>(0) - s.reference().position.fixed_rows::<2>(0);
            let now = e.amax();
            // NaN until the window opens; then the running maximum.
            self.steady_state_error = if self.steady_state_error.is_nan() {
                now
            } else {
                self.steady_state_error.max(now)
            };
        }
        Ok(())
    }

    /// The time now, s.
    #[getter]
    fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// Whether the scenario's `t_end` is reached.
    #[getter]
    fn done(&self) -> bool {
        self.stepper.done()
    }

    /// `max(|e_x|, |e_y|)` of the true state, sampled each control period over the metrics'
    /// steady-state window so far, m (NaN before the window opens).
    #[getter]
    fn steady_state_error(&self) -> f64 {
        self.steady_state_error
    }
}
