//! `RobotParams`: the robot's physical parameters, validated by the core.

use std::format;
use std::string::String;
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{self, input, to_py};
use super::errors;
use crate::scenario::{self, Input};
use crate::RobotParams as CoreParams;

/// Physical parameters of the robot (Table 1 where not given), SI units; validated on
/// construction. The fields are those of a scenario's `params` table.
///
/// Parameters
/// ----------
/// **fields : float
///     The fields of `RobotParamsDict`; Table 1's values where
///     not given: `mass` M 9.4 kg, `body_inertia` I_v 11.25 kg·m², `wheel_distance` L 0.178 m,
///     `drive_gain` k 0.448, `wheel_friction` c 0.1889 kg·m²/s, `wheel_inertia` I_w 0.02108 kg·m²,
///     `wheel_radius` r 0.0245 m.
///
/// Raises
/// ------
/// ParameterError
///     A field that is unknown, not a number or out of its range, naming it.
///
/// Examples
/// --------
/// >>> import omnismc
/// >>> p = omnismc.RobotParams(mass=12.0)
/// >>> p.mass, p.wheel_radius
/// (12.0, 0.0245)
/// >>> omnismc.RobotParams(**p.to_dict()) == p
/// True
#[pyclass(module = "omnismc._core", frozen, eq, from_py_object)]
#[derive(Clone, Copy, PartialEq)]
pub struct RobotParams {
    pub(super) inner: CoreParams<f64>,
}

impl RobotParams {
    pub fn as_input(&self) -> Input {
        Input::from(&serde_json::to_value(self.inner).unwrap_or_default())
    }
}

fn build(py: Python<'_>, fields: &Input) -> PyResult<RobotParams> {
    build_at(py, fields, "")
}

/// The parameters of `fields` (Table 1's where not given), errors naming them under `at`
/// (e.g. `params.mass`).
pub(super) fn build_at(py: Python<'_>, fields: &Input, at: &str) -> PyResult<RobotParams> {
    let prefixed = |mut e: scenario::ParameterError| {
        e.field = scenario::join_path(at, &e.field);
        errors::parameter(py, &e)
    };
    let inner = scenario::patch(&CoreParams::table1(), fields).map_err(prefixed)?;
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
        convert::field(py, &self.inner, "RobotParams", name)
    }

    /// Every field as a dict: `RobotParams(**p.to_dict()) == p`.
    #[allow(clippy::wrong_self_convention)] // Python's name; pyo3 passes `&self`
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner)
    }

    /// The derived coefficients a1, a2, a2_body, a3, b1, b2.
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.coefficients())
    }

    /// The same robot with mass, wheel friction and body inertia multiplied by factors.
    ///
    /// Parameters
    /// ----------
    /// mass : float, optional
    ///     The factor of the mass M (None: 1).
    /// wheel_friction : float, optional
    ///     The factor of the wheel friction c (None: 1).
    /// body_inertia : float, optional
    ///     The factor of the body inertia I_v (None: 1).
    ///
    /// Returns
    /// -------
    /// RobotParams
    ///     The scaled parameters, validated.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     A factor that is not a real number (a str, a bool), naming it.
    ///
    /// Examples
    /// --------
    /// >>> import omnismc
    /// >>> round(omnismc.RobotParams().scaled(mass=1.3).mass, 6)
    /// 12.22
    #[pyo3(signature = (mass=None, wheel_friction=None, body_inertia=None))]
    fn scaled(
        &self,
        py: Python<'_>,
        mass: Option<&Bound<'_, PyAny>>,
        wheel_friction: Option<&Bound<'_, PyAny>>,
        body_inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let factor = |name: &str, v: Option<&Bound<'_, PyAny>>| -> PyResult<f64> {
            match v.map(input).transpose()? {
                None => Ok(1.0),
                Some(Input::Float(x)) => Ok(x),
                Some(Input::Int(i)) => Ok(i as f64),
                Some(other) => Err(errors::parameter(
                    py,
                    &scenario::ParameterError::new(name, other, "a real number > 0 (a factor)"),
                )),
            }
        };
        let (m, c, i) = (
            factor("mass", mass)?,
            factor("wheel_friction", wheel_friction)?,
            factor("body_inertia", body_inertia)?,
        );
        self.inner
            .scaled(m, c, i)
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
        let fields = match serde_json::to_value(self.inner) {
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
