//! `Stepper`: a scenario advanced one control period at a time from Python (the gymnasium
//! environment's core).

use std::string::{String, ToString};
use std::sync::Arc;
use std::vec::Vec;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use super::{errors, scenario::Scenario, user::three};
use crate::scenario::{Input, ParameterError, Stepper as CoreStepper, ValidScenario};

/// A logged `step(u)`: this tag, then `u` as three little-endian f64.
const STEP: u8 = b's';
/// A logged `builtin()`.
const BUILTIN: u8 = b'b';
/// Bytes a logged step takes.
const STEP_BYTES: usize = 1 + 3 * 8;

/// A scenario advanced one control period at a time: `step(u)` holds the wheel inputs `u` for
/// one control period on the true plant (disturbance, actuator limits) and measures.
///
/// It copies (`copy.copy`, `copy.deepcopy`) and pickles with its whole state: the plant, the
/// controller, the sensor and its random streams, the time. A pickle holds the scenario, the
/// seed of the last `reset` and every `step` and `builtin` since (25 bytes a step), replayed
/// when it is loaded: the copy continues bit for bit as the original would.
///
/// Parameters
/// ----------
/// scenario : Scenario
///     The scenario to advance.
///
/// Raises
/// ------
/// ParameterError
///     `scenario` is not a `Scenario`.
///
/// Examples
/// --------
/// >>> import omnismc
/// >>> from omnismc._core import Stepper
/// >>> stepper = Stepper(omnismc.paper_scenario(t_end=0.01))
/// >>> while not stepper.done:
/// ...     stepper.step(stepper.builtin())
/// >>> round(stepper.time, 6), stepper.observe().shape
/// (0.01, (9,))
#[pyclass(module = "omnismc._core")]
pub struct Stepper {
    scenario: Arc<ValidScenario>,
    inner: CoreStepper,
    /// The seed of the last `reset` (None: the scenario's own).
    seed: Option<u64>,
    /// Every `step` and `builtin` since the last `reset`, in order.
    log: Vec<u8>,
}

impl Stepper {
    fn at_start(scenario: Arc<ValidScenario>) -> Self {
        Self {
            inner: CoreStepper::new(&scenario),
            scenario,
            seed: None,
            log: Vec::new(),
        }
    }

    fn do_step(&mut self, u: &nalgebra::Vector3<f64>) -> Result<(), crate::Error> {
        self.log.push(STEP);
        for v in u.iter() {
            self.log.extend_from_slice(&v.to_le_bytes());
        }
        self.inner.step(u)
    }

    fn do_builtin(&mut self) -> nalgebra::Vector3<f64> {
        self.log.push(BUILTIN);
        self.inner.builtin()
    }

    /// Replays `log` from a reset with `seed`: the state it describes.
    fn replay(&mut self, seed: Option<u64>, log: &[u8]) -> Result<(), ParameterError> {
        let bad = |why: &str| {
            ParameterError::new(
                "state",
                Input::Unsupported(String::from(why)),
                "the state a Stepper's __reduce__ gives: (seed or None, bytes of its log)",
            )
        };
        self.inner.reset(seed)?;
        self.seed = seed;
        self.log.clear();
        let mut rest = log;
        while let Some((&tag, tail)) = rest.split_first() {
            match (tag, tail.get(..STEP_BYTES - 1)) {
                (STEP, Some(bytes)) => {
                    let mut u = [0.0; 3];
                    for (v, b) in u.iter_mut().zip(bytes.chunks_exact(8)) {
                        let mut le = [0u8; 8];
                        le.copy_from_slice(b);
                        *v = f64::from_le_bytes(le);
                    }
                    // A step that diverged did so in the original too: its state is replayed.
                    let _ = self.do_step(&u.into());
                    rest = tail.get(STEP_BYTES - 1..).unwrap_or_default();
                }
                (BUILTIN, _) => {
                    self.do_builtin();
                    rest = tail;
                }
                _ => return Err(bad("a malformed log")),
            }
        }
        Ok(())
    }

    fn copied(&self) -> Self {
        Self {
            scenario: Arc::clone(&self.scenario),
            inner: self.inner.clone(),
            seed: self.seed,
            log: self.log.clone(),
        }
    }
}

#[pymethods]
impl Stepper {
    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self::at_start(Scenario::arg(scenario, "scenario")?))
    }

    /// Back to the start.
    ///
    /// Parameters
    /// ----------
    /// seed : int, optional
    ///     Re-seeds the sensor's random streams (noise, lost samples); None keeps the scenario's.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     A seed that is not a whole number in range, naming `seed`.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        // The scenario's seed range, stated as everywhere.
        let seed = match seed.map(super::convert::input).transpose()? {
            None | Some(crate::scenario::Input::Null) => None,
            Some(crate::scenario::Input::Int(s)) if (0..=i64::MAX as i128).contains(&s) => {
                Some(s as u64)
            }
            Some(other) => {
                return Err(errors::parameter(
                    py,
                    &crate::scenario::ParameterError::new(
                        "seed",
                        other,
                        "None or a whole number in [0, 2**63)",
                    ),
                ))
            }
        };
        self.inner
            .reset(seed)
            .map_err(|e| errors::parameter(py, &e))?;
        self.seed = seed;
        self.log.clear();
        Ok(())
    }

    /// Holds `u` for one control period on the true plant and measures.
    ///
    /// Parameters
    /// ----------
    /// u : array_like, shape (3,)
    ///     The wheels' drive inputs.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     `u` is not 3 numbers, naming it.
    /// DivergenceError
    ///     The state left the finite region or the state bound, as a run's does.
    fn step(&mut self, py: Python<'_>, u: &Bound<'_, PyAny>) -> PyResult<()> {
        let u = three(u, "u")?;
        self.do_step(&u).map_err(|e| errors::core(py, "", e))
    }

    /// An environment's step: the action clipped, plus the scenario's own controller's command when
    /// `residual`, held for one control period.
    ///
    /// Parameters
    /// ----------
    /// action : array_like, shape (3,)
    ///     The wheels' drive inputs (±inf allowed; NaN refused naming `action`).
    /// bound : float
    ///     The clip: the action is held within `[−bound, bound]` (≥ 0).
    /// residual : bool, default False
    ///     Adds the scenario's own controller's command to the action.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An action that is not 3 numbers or holds NaN, or a negative bound, naming it.
    /// DivergenceError
    ///     The state left the finite region or the state bound, as a run's does.
    #[pyo3(signature = (action, bound, residual=false))]
    fn act(
        &mut self,
        py: Python<'_>,
        action: &Bound<'_, PyAny>,
        bound: f64,
        residual: bool,
    ) -> PyResult<()> {
        if bound.is_nan() || bound < 0.0 {
            return Err(errors::parameter(
                py,
                &ParameterError::new("bound", Input::Float(bound), "a number >= 0"),
            ));
        }
        super::convert::unmasked(action, "action")?;
        let a = match action.extract::<[f64; 3]>() {
            Ok(a) => a,
            Err(_) => three(action, "action")?.into(),
        };
        if a.iter().any(|v| v.is_nan()) {
            return Err(errors::parameter(
                py,
                &ParameterError::new(
                    "action",
                    Input::Unsupported(super::convert::repr(action)),
                    "3 numbers, not NaN (outside the action space they are clipped to it)",
                ),
            ));
        }
        let clipped = nalgebra::Vector3::from(a.map(|v| v.clamp(-bound, bound)));
        let u = if residual {
            self.do_builtin() + clipped
        } else {
            clipped
        };
        self.do_step(&u).map_err(|e| errors::core(py, "", e))
    }

    /// `[e, ė, β̇]` from the measurement: pose error (m, m, rad), its rate (m/s, m/s, rad/s)
    /// and the velocity (m/s, m/s, rad/s), shape (9,). A lost sample holds the last one
    /// (`lost` says so; zeros before any), so that every value is finite.
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.observation())
    }

    /// Whether this sample's measurement was lost (`sensor_dropout`): `observe()` holds the last.
    #[getter]
    fn lost(&self) -> bool {
        self.inner.lost()
    }

    /// The true pose error `β − β_d` now, shape (3,); the heading's modulo 2π, in (−π, π], as
    /// a run's `error` takes it.
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.error().as_slice())
    }

    /// The scenario's own controller's command now (its adaptation advances).
    fn builtin<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.do_builtin().as_slice())
    }

    /// The reference pose at each of `times`.
    ///
    /// Parameters
    /// ----------
    /// times : sequence of float
    ///     The times, s (a list, a 1-d array); anything else is refused naming it.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (len(times), 3)
    ///     The reference poses `[x_d, y_d, φ_d]`, m, m, rad.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     `times` is not a sequence of numbers.
    fn reference_path<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let refuse = |field: String, value: Input| {
            errors::parameter(
                py,
                &ParameterError::new(
                    field,
                    value,
                    "a sequence of finite times, s (a list or a 1-d array)",
                ),
            )
        };
        let times: Vec<f64> = match super::convert::input(times)? {
            Input::List(items) => items
                .into_iter()
                .enumerate()
                .map(|(i, v)| match v {
                    Input::Float(t) => Ok(t),
                    Input::Int(t) => Ok(t as f64),
                    other => Err(refuse(std::format!("times[{i}]"), other)),
                })
                .collect::<PyResult<_>>()?,
            other => return Err(refuse("times".to_string(), other)),
        };
        if let Some((i, t)) = times.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            return Err(errors::parameter(
                py,
                &ParameterError::new(
                    std::format!("times[{i}]"),
                    Input::Float(*t),
                    "a finite time, s",
                ),
            ));
        }
        let rows: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| self.inner.reference_at(t).position.as_slice().to_vec())
            .collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 3], false));
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| errors::simulation(py, e.to_string()))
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

    fn __copy__(&self) -> Self {
        self.copied()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copied()
    }

    /// `(Stepper, (scenario,), (seed, log))`: pickled, it is rebuilt and its log replayed.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let scenario = Bound::new(
            py,
            Scenario {
                inner: Arc::clone(&me.scenario),
            },
        )?;
        let state = (me.seed, PyBytes::new(py, &me.log));
        (slf.get_type(), (scenario,), state).into_pyobject(py)
    }

    /// The state `__reduce__` gave: a reset with its seed, then its log replayed.
    fn __setstate__(&mut self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let Ok((seed, log)) = state.extract::<(Option<u64>, Bound<'_, PyBytes>)>() else {
            return Err(errors::parameter(
                py,
                &ParameterError::new(
                    "state",
                    Input::Unsupported(super::convert::repr(state)),
                    "the state a Stepper's __reduce__ gives: (seed or None, bytes of its log)",
                ),
            ));
        };
        self.replay(seed, log.as_bytes())
            .map_err(|e| errors::parameter(py, &e))
    }
}
