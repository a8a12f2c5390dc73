//! `RobotParams` and `Plant`.

use std::format;
use std::string::String;
use std::vec::Vec;

use nalgebra::{Matrix3, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{self, floats, input, to_py};
use super::{errors, run::interruptible};
use crate::scenario::{self, Input, RobotSpec};
use crate::{Plant as CorePlant, RobotParams as CoreParams, State};

/// Physical parameters of the robot (Table 1 where not given), SI units; validated on
/// construction. The fields are those of a scenario's `params` table.
#[pyclass(module = "omnismc._core", frozen, eq, from_py_object)]
#[derive(Clone, Copy, PartialEq)]
pub struct RobotParams {
    inner: CoreParams<f64>,
}

impl RobotParams {
    pub fn as_input(&self) -> Input {
        Input::from(&serde_json::to_value(RobotSpec::from(self.inner)).unwrap_or_default())
    }
}

fn build(py: Python<'_>, fields: &Input) -> PyResult<RobotParams> {
    let spec =
        scenario::patch(&RobotSpec::default(), fields).map_err(|e| errors::parameter(py, &e))?;
    let inner = spec.build("").map_err(|e| errors::parameter(py, &e))?;
    Ok(RobotParams { inner })
}

#[pymethods]
impl RobotParams {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        build(py, &convert::kwargs(fields)?)
    }

    /// A field: `mass` (kg), `body_inertia` (kg·m²), `wheel_distance` (m), `drive_gain`,
    /// `wheel_friction` (kg·m²/s), `wheel_inertia` (kg·m²), `wheel_radius` (m).
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        convert::field(py, &RobotSpec::from(self.inner), "RobotParams", name)
    }

    /// Every field as a dict: `RobotParams(**p.to_dict()) == p`.
    #[allow(clippy::wrong_self_convention)] // Python's name; pyo3 passes `&self`
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &RobotSpec::from(self.inner))
    }

    /// The derived coefficients a1, a2, a2_body, a3, b1, b2.
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.coefficients())
    }

    /// The same robot with mass, wheel friction and body inertia multiplied by factors.
    #[pyo3(signature = (mass=1.0, wheel_friction=1.0, body_inertia=1.0))]
    fn scaled(
        &self,
        py: Python<'_>,
        mass: f64,
        wheel_friction: f64,
        body_inertia: f64,
    ) -> PyResult<Self> {
        self.inner
            .scaled(mass, wheel_friction, body_inertia)
            .map(|inner| Self { inner })
            .map_err(|e| errors::core(py, "", e))
    }

    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyAny>)> {
        Ok((PyTuple::empty(py), self.to_dict(py)?))
    }

    fn __repr__(&self) -> String {
        let fields = match serde_json::to_value(RobotSpec::from(self.inner)) {
            Ok(serde_json::Value::Object(m)) => m
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(", "),
            _ => String::new(),
        };
        format!("RobotParams({fields})")
    }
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

/// The world-frame plant β̈ = A(φ̇) β̇ + B(φ) u + d, state [x, y, φ, ẋ, ẏ, φ̇].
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
                Err(_) => build(py, &input(p)?).map_err(|_| {
                    errors::parameter(
                        py,
                        &scenario::ParameterError::new(
                            "params",
                            Input::Unsupported(convert::repr(p)),
                            "omnismc.RobotParams or a dict of its fields",
                        ),
                    )
                })?,
            },
        };
        Ok(Self {
            inner: CorePlant::new(params.inner),
        })
    }

    /// The robot parameters.
    #[getter]
    fn params(&self) -> RobotParams {
        RobotParams {
            inner: *self.inner.params(),
        }
    }

    /// The state derivative [ẋ, ẏ, φ̇, ẍ, ÿ, φ̈], shape (6,).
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
        Ok(vec_out(py, self.inner.derivative(&x, &u, &d).as_slice()))
    }

    /// (A, B) at the state, each (3, 3): A(φ̇) with the true yaw rate, B(φ).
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

    /// Wheel angular speeds, rad/s, shape (3,).
    fn wheel_speeds<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = State::from(floats::<6>(state, "state")?);
        Ok(vec_out(py, self.inner.wheel_speeds(&x).as_slice()))
    }

    /// Kinetic energy of body and wheels, J.
    fn kinetic_energy(&self, state: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self
            .inner
            .kinetic_energy(&State::from(floats::<6>(state, "state")?)))
    }

    /// RK4 with u (and the disturbance) held constant: shape (steps + 1, 6).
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
                out.extend_from_slice(x.as_slice());
            }
            Ok(out)
        })?
        .map_err(|e| errors::core(py, "", e))?;
        out.into_pyarray(py).reshape([steps + 1, 6])
    }
}
