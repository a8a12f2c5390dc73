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
    build_at(py, fields, "")
}

/// The parameters of `fields`, errors naming them under `at` (e.g. `params.mass`).
fn build_at(py: Python<'_>, fields: &Input, at: &str) -> PyResult<RobotParams> {
    let prefixed = |mut e: scenario::ParameterError| {
        e.field = scenario::join_path(at, &e.field);
        errors::parameter(py, &e)
    };
    let spec = scenario::patch(&RobotSpec::default(), fields).map_err(prefixed)?;
    let inner = spec.build(at).map_err(|e| errors::parameter(py, &e))?;
    Ok(RobotParams { inner })
}

/// `RobotParams(**fields)`: what a pickled `RobotParams` is rebuilt with.
#[pyfunction]
pub fn _robot_params(py: Python<'_>, fields: &Bound<'_, PyAny>) -> PyResult<RobotParams> {
    build(py, &input(fields)?)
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

    /// Pickles (every protocol) and copies as `RobotParams(**fields)`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let make = py.import("omnismc._core")?.getattr("_robot_params")?;
        Ok((make, PyTuple::new(py, [slf.borrow().to_dict(py)?])?))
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
        let dx = self.inner.derivative(&x, &u, &d);
        if !dx.iter().all(|v| v.is_finite()) {
            return Err(not_finite(py, "derivative", &x, &u));
        }
        Ok(vec_out(py, dx.as_slice()))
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
}
