//! `Plant`: the robot's dynamics, RK4 and the segments of identification (the loop in the
//! core, `omnismc::segments`).

use std::format;
use std::vec::Vec;

use nalgebra::{Matrix3, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::arrays::{index_array, real_array};
use super::convert::{self, floats, input};
use super::detach::interruptible;
use super::errors;
use super::params::{build_at, RobotParams};
use crate::scenario::{self, Input};
use crate::segments::{Segments, Table};
use crate::{Plant as CorePlant, RobotParams as CoreParams, State};

/// The error of a plant evaluation that is not finite at `state` with `u`: values too large.
fn not_finite(py: Python<'_>, what: &str, state: &State<f64>, u: &Vector3<f64>) -> PyErr {
    let big = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (field, value) = if big(state.as_slice()) >= big(u.as_slice()) {
        (
            "state",
            Input::List(state.iter().map(|v| Input::Float(*v)).collect()),
        )
    } else {
        (
            "u",
            Input::List(u.iter().map(|v| Input::Float(*v)).collect()),
        )
    };
    errors::parameter(
        py,
        &scenario::ParameterError::new(
            field,
            value,
            format!("values for which the plant's {what} is finite (these are too large)"),
        ),
    )
}

/// `(A, B)` as numpy arrays.
type MatrixPair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn mat3<'py>(py: Python<'py>, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    m.transpose()
        .as_slice()
        .to_vec()
        .into_pyarray(py)
        .reshape([3, 3])
}

fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    v.to_vec().into_pyarray(py)
}

/// The world-frame plant β̈ = A(φ̇) β̇ + B(φ) u + d, state [x, y, φ, ẋ, ẏ, φ̇] (m, m, rad,
/// m/s, m/s, rad/s).
///
/// Parameters
/// ----------
/// params : RobotParams or dict, optional
///     The robot's parameters (a dict of `RobotParamsDict`'s
///     fields); None: Table 1's.
///
/// Raises
/// ------
/// ParameterError
///     Parameters that are not valid, naming the field.
///
/// Examples
/// --------
/// >>> import omnismc
/// >>> plant = omnismc.Plant()
/// >>> states = plant.integrate([0, 0, 0, 0, 0, 0], [1.0, 1.0, 1.0], 1e-3, 10)
/// >>> states.shape
/// (11, 6)
#[pyclass(module = "omnismc._core", frozen)]
pub struct Plant {
    inner: CorePlant<f64>,
}

fn disturbance(d: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    match d {
        Some(d) if !d.is_none() => Ok(floats::<3>(d, "disturbance")?.into()),
        _ => Ok(Vector3::zeros()),
    }
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (params=None))]
    fn new(py: Python<'_>, params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let params = match params {
            None => RobotParams {
                inner: CoreParams::table1(),
            },
            Some(p) if p.is_none() => RobotParams {
                inner: CoreParams::table1(),
            },
            Some(p) => match p.extract::<RobotParams>() {
                Ok(p) => p,
                Err(_) => match input(p)? {
                    fields @ Input::Map(_) => build_at(py, &fields, "params")?,
                    _ => {
                        return Err(errors::parameter(
                            py,
                            &scenario::ParameterError::new(
                                "params",
                                Input::Unsupported(convert::repr(p)),
                                "omnismc.RobotParams or a dict of its fields",
                            ),
                        ))
                    }
                },
            },
        };
        Ok(Self {
            inner: CorePlant::new(params.inner),
        })
    }

    /// Pickles (every protocol) and copies as `Plant(params)`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = slf.get_type().into_any();
        let params = Bound::new(py, slf.borrow().params())?.into_any();
        Ok((cls, PyTuple::new(py, [params])?))
    }

    /// The robot parameters.
    #[getter]
    fn params(&self) -> RobotParams {
        RobotParams {
            inner: *self.inner.params(),
        }
    }

    /// The state derivative [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈] at a state and input.
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (6,)
    ///     The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.
    /// u : array_like, shape (3,)
    ///     The wheels' drive inputs (the model's input u, held constant).
    /// disturbance : array_like, shape (3,), optional
    ///     The additive disturbance d on [ẍ, ÿ, φ̈] (m/s², m/s², rad/s²); None: zero.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (6,)
    ///     [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈]: m/s, m/s, rad/s, m/s², m/s², rad/s².
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An argument of the wrong shape or not finite, naming it.
    #[pyo3(signature = (state, u, disturbance=None))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        disturbance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = State::from(floats::<6>(state, "state")?);
        let u = Vector3::from(floats::<3>(u, "u")?);
        let d = self::disturbance(disturbance)?;
        let dx = self.inner.derivative(&x, &u, &d);
        if !dx.iter().all(|v| v.is_finite()) {
            return Err(not_finite(py, "derivative", &x, &u));
        }
        Ok(vec_out(py, dx.as_slice()))
    }

    /// The model's matrices at a state: A(φ̇) with the true yaw rate, B(φ).
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (6,)
    ///     The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.
    ///
    /// Returns
    /// -------
    /// tuple of numpy.ndarray
    ///     (A, B), each of shape (3, 3).
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An argument of the wrong shape or not finite, naming it.
    fn matrices<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<MatrixPair<'py>> {
        let x = floats::<6>(state, "state")?;
        Ok((
            mat3(py, &self.inner.a_matrix(x[5]))?,
            mat3(py, &self.inner.b_matrix(x[2]))?,
        ))
    }

    /// The wheels' angular speeds at a state.
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (6,)
    ///     The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (3,)
    ///     The wheel angular speeds, rad/s.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An argument of the wrong shape or not finite, naming it.
    fn wheel_speeds<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = State::from(floats::<6>(state, "state")?);
        Ok(vec_out(py, self.inner.wheel_speeds(&x).as_slice()))
    }

    /// The kinetic energy of body and wheels at a state.
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (6,)
    ///     The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s.
    ///
    /// Returns
    /// -------
    /// float
    ///     The kinetic energy, J.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An argument of the wrong shape or not finite, naming it.
    fn kinetic_energy(&self, state: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self
            .inner
            .kinetic_energy(&State::from(floats::<6>(state, "state")?)))
    }

    /// RK4 integration with u (and the disturbance) held constant.
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (6,)
    ///     The state [x, y, φ, ẋ, ẏ, φ̇]: m, m, rad, m/s, m/s, rad/s. The start.
    /// u : array_like, shape (3,)
    ///     The wheels' drive inputs (the model's input u, held constant).
    /// dt : float
    ///     The RK4 step, s (> 0).
    /// steps : int
    ///     The number of steps (≥ 0).
    /// disturbance : array_like, shape (3,), optional
    ///     The additive disturbance d on [ẍ, ÿ, φ̈] (m/s², m/s², rad/s²); None: zero.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (steps + 1, 6)
    ///     The states, the start first.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An argument of the wrong shape or not finite, naming it.
    #[pyo3(signature = (state, u, dt, steps, disturbance=None))]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: &Bound<'py, PyAny>,
        steps: &Bound<'py, PyAny>,
        disturbance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x0 = State::from(floats::<6>(state, "state")?);
        let u = Vector3::from(floats::<3>(u, "u")?);
        let d = self::disturbance(disturbance)?;
        // A number here; its range is the core's to check (`integrate_held`).
        let dt = match input(dt)? {
            Input::Float(x) => x,
            Input::Int(i) => i as f64,
            other => {
                return Err(errors::parameter(
                    py,
                    &scenario::ParameterError::new("dt", other, "a finite number > 0"),
                ))
            }
        };
        // At most 2e7 steps: a trajectory of about 1 GB.
        let bad_steps = || {
            errors::parameter(
                py,
                &scenario::ParameterError::new(
                    "steps",
                    input(steps).unwrap_or(Input::Null),
                    "a whole number in [0, 20000000]",
                ),
            )
        };
        let steps = match input(steps)? {
            Input::Int(n) if (0..=20_000_000).contains(&n) => n as usize,
            _ => return Err(bad_steps()),
        };
        let plant = self.inner;
        let out = interruptible(py, steps as u64, None, move |control| {
            let states = plant.integrate_held(&x0, &u, &d, dt)?;
            let mut out = Vec::new();
            let bytes = 48 * (steps as u64 + 1);
            out.try_reserve_exact(6 * (steps + 1))
                .map_err(|_| crate::Error::OutOfMemory { bytes })?;
            for (k, x) in states.take(steps + 1).enumerate() {
                if k % (crate::CHECK_EVERY as usize) == 0 && control.stopped() {
                    return Err(crate::Error::Interrupted {
                        step: k as u64,
                        time: dt * k as f64,
                    });
                }
                // A state that is not finite ends the integration, as a run's divergence does.
                if let Some(component) = x.iter().position(|v| !v.is_finite()) {
                    return Err(crate::Error::Diverged {
                        step: k as u64,
                        time: dt * k as f64,
                        state: x.into(),
                        component,
                        bound: f64::INFINITY,
                    });
                }
                out.extend_from_slice(x.as_slice());
            }
            Ok(out)
        })?
        .map_err(|e| errors::core(py, "", e))?;
        out.into_pyarray(py).reshape([steps + 1, 6])
    }

    /// Many open-loop segments at once, each from its own start state, with the logged inputs held
    /// piecewise constant (zero-order hold): the output-error model of identification. The GIL is
    /// released while it runs; Ctrl-C stops a long call.
    ///
    /// Parameters
    /// ----------
    /// starts : array_like, shape (M, 6)
    ///     Each segment's start state (m, m, rad, m/s, m/s, rad/s).
    /// inputs : array_like, shape (N, 3)
    ///     `inputs[i]` is held over `[times[i], times[i+1])`.
    /// times : array_like, shape (N,)
    ///     The samples' times, s, strictly increasing.
    /// first : array_like of int, shape (M,)
    ///     Segment `j` starts at sample `first[j]`.
    /// lengths : array_like of int, shape (M,)
    ///     Segment `j` covers `lengths[j]` samples (≥ 1, `first[j] + lengths[j] ≤ N`).
    /// substeps : int, optional
    ///     RK4 steps of each sample interval (1 to 10 000).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (Σ lengths, 6)
    ///     The states at every segment's samples, segment after segment (the first row of a segment
    ///     is its start).
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An invalid argument, naming it (and the entry).
    #[pyo3(signature = (starts, inputs, times, first, lengths, substeps=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate_segments<'py>(
        &self,
        py: Python<'py>,
        starts: &Bound<'py, PyAny>,
        inputs: &Bound<'py, PyAny>,
        times: &Bound<'py, PyAny>,
        first: &Bound<'py, PyAny>,
        lengths: &Bound<'py, PyAny>,
        substeps: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (times, _) = real_array(times, "times", 1, "an array of N times, s")?;
        let (inputs, inputs_shape) = real_array(inputs, "inputs", 2, "an array of shape (N, 3)")?;
        let (starts, starts_shape) = real_array(starts, "starts", 2, "an array of shape (S, 6)")?;
        let first = index_array(first, "first", "an integer array of shape (S,)")?;
        let lengths = index_array(lengths, "lengths", "an integer array of shape (S,)")?;
        let substeps = match substeps.map(input).transpose()?.unwrap_or(Input::Int(1)) {
            Input::Int(k) if i64::try_from(k).is_ok() => k as i64,
            other => {
                let expected = "a whole number in [1, 10000]";
                let e = scenario::ParameterError::new("substeps", other, expected);
                return Err(errors::parameter(py, &e));
            }
        };
        let two = |shape: &[usize]| {
            [shape.first().copied(), shape.get(1).copied()].map(|d| d.unwrap_or(0))
        };
        let segments = Segments {
            starts: Table {
                values: &starts,
                shape: two(&starts_shape),
            },
            inputs: Table {
                values: &inputs,
                shape: two(&inputs_shape),
            },
            times: &times,
            first: &first,
            lengths: &lengths,
            substeps,
        }
        .check()
        .map_err(|e| errors::parameter(py, &e))?;
        let rows = segments.rows();
        let mut out: Vec<f64> = Vec::new();
        out.try_reserve_exact(6 * rows).map_err(|_| {
            errors::core(
                py,
                "",
                crate::Error::OutOfMemory {
                    bytes: 48 * rows as u64,
                },
            )
        })?;
        out.resize(6 * rows, 0.0);
        let plant = self.inner;
        let out = interruptible(py, segments.work(), None, |control| {
            segments
                .simulate_into(&plant, &mut out, control)
                .map(|()| out)
        })?
        .map_err(|e| errors::core(py, "", e))?;
        out.into_pyarray(py).reshape([rows, 6])
    }
}
