//! PyO3 bindings, built by maturin as `omnismc._core`. Thin: validation, physics and runs live
//! in the core; this module converts types and maps errors to `omnismc.errors`.

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::{Matrix3, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};

use crate::controller::Switching;
use crate::scenario::{self, ControllerKind, DisturbanceSpec, ParameterDrift, PAPER_SCENARIOS};
use crate::{Error, Plant as CorePlant, RobotParams as CoreParams, State};

/// Raises the `omnismc.errors` class `name` with `msg`.
fn raise(py: Python<'_>, name: &str, msg: String) -> PyErr {
    let cls = py
        .import("omnismc.errors")
        .and_then(|m| m.getattr(name))
        .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
    match cls {
        Ok(cls) => PyErr::from_type(cls, msg),
        Err(e) => e,
    }
}

fn parameter_error(py: Python<'_>, msg: String) -> PyErr {
    raise(py, "ParameterError", msg)
}

fn core_error(py: Python<'_>, e: Error) -> PyErr {
    match e {
        Error::InvalidParameter { .. } => parameter_error(py, e.to_string()),
        Error::Diverged { .. } => raise(py, "DivergenceError", e.to_string()),
    }
}

/// `N` floats from any sequence (list, tuple, 1-d array); a clear error naming `field` otherwise.
fn floats<const N: usize>(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; N]> {
    let py = obj.py();
    let bad = |got: String| {
        parameter_error(
            py,
            format!("invalid {field}: expected a sequence of {N} numbers, got {got}"),
        )
    };
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad("a string".into()));
    }
    let v: Vec<f64> = obj.extract().map_err(|_| {
        let shape = obj
            .getattr("shape")
            .map(|s| format!("an array of shape {s}"))
            .unwrap_or_else(|_| {
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            });
        bad(shape)
    })?;
    let arr =
        <[f64; N]>::try_from(v.as_slice()).map_err(|_| bad(format!("{} numbers", v.len())))?;
    if let Some((i, x)) = arr.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(parameter_error(
            py,
            format!("invalid {field}[{i}] = {x}: expected a finite number"),
        ));
    }
    Ok(arr)
}

/// A whole number in `[lo, hi]`, or a clear error naming `field`.
fn whole(obj: &Bound<'_, PyAny>, field: &str, lo: u64, hi: u64) -> PyResult<u64> {
    let bad = || {
        parameter_error(
            obj.py(),
            format!(
                "invalid {field} = {}: expected a whole number in [{lo}, {hi}]",
                repr(obj)
            ),
        )
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad());
    }
    let v: u64 = obj.extract().map_err(|_| bad())?;
    if v < lo || v > hi {
        return Err(bad());
    }
    Ok(v)
}

fn string(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<String> {
    obj.extract::<String>().map_err(|_| {
        parameter_error(
            obj.py(),
            format!("invalid {field} = {}: expected a string", repr(obj)),
        )
    })
}

fn scenario_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<scenario::Scenario> {
    obj.extract::<Scenario>().map(|s| s.inner).map_err(|_| {
        parameter_error(
            obj.py(),
            format!(
                "invalid {field}: expected omnismc.Scenario, got {}",
                repr(obj)
            ),
        )
    })
}

/// Runs `f` with the GIL released; a panic (a bug) becomes `SimulationError`, not pyo3's
/// `PanicException`.
fn detached<R: Send>(py: Python<'_>, f: impl FnOnce() -> R + Send) -> PyResult<R> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|payload| {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            raise(
                py,
                "SimulationError",
                format!("internal error in omnismc (please report it): {what}"),
            )
        })
}

fn float(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<f64> {
    obj.extract::<f64>().map_err(|_| {
        parameter_error(
            obj.py(),
            format!("invalid {field}: expected a number, got {}", repr(obj)),
        )
    })
}

fn optional_float(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Option<f64>> {
    if obj.is_none() {
        Ok(None)
    } else {
        float(obj, field).map(Some)
    }
}

fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// Rows of 3 numbers (an (N, 3) array or a list of triples).
fn triples(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<Vector3<f64>>> {
    let rows: Vec<Bound<'_, PyAny>> = obj.try_iter().and_then(|it| it.collect()).map_err(|_| {
        parameter_error(
            obj.py(),
            format!("invalid {field}: expected rows of 3 numbers"),
        )
    })?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| floats::<3>(r, &format!("{field}[{i}]")).map(Vector3::from))
        .collect()
}

fn numbers(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(parameter_error(
            obj.py(),
            format!("invalid {field}: expected numbers, got a string"),
        ));
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        parameter_error(
            obj.py(),
            format!("invalid {field}: expected a sequence of numbers"),
        )
    })
}

/// A reference from its dict: {"kind": "circle", "radius", "frequency", "yaw_rate"},
/// {"kind": "line", "start", "velocity"}, {"kind": "figure_eight", "width", "height",
/// "frequency", "yaw_rate"}, {"kind": "waypoints", "times", "points"} or
/// {"kind": "samples", "times", "values"}.
fn reference_spec(obj: &Bound<'_, PyAny>) -> PyResult<crate::scenario::ReferenceSpec> {
    use crate::scenario::ReferenceSpec as R;
    let py = obj.py();
    let d = obj.cast::<PyDict>().map_err(|_| {
        parameter_error(
            py,
            format!(
                "invalid reference: expected a dict with a \"kind\" among {:?}",
                R::KINDS
            ),
        )
    })?;
    let get = |k: &str| {
        d.get_item(k)
            .ok()
            .flatten()
            .ok_or_else(|| parameter_error(py, format!("invalid reference: missing {k:?}")))
    };
    let kind = string(&get("kind")?, "reference kind")?;
    let core = |e: Error| core_error(py, e);
    let spec = match kind.as_str() {
        "circle" => R::Circle(
            crate::Circle::new(
                float(&get("radius")?, "radius")?,
                float(&get("frequency")?, "frequency")?,
                float(&get("yaw_rate")?, "yaw_rate")?,
            )
            .map_err(core)?,
        ),
        "line" => R::Line(
            crate::Line::new(
                floats::<3>(&get("start")?, "reference.start")?.into(),
                floats::<3>(&get("velocity")?, "reference.velocity")?.into(),
            )
            .map_err(core)?,
        ),
        "figure_eight" => R::FigureEight(
            crate::FigureEight::new(
                float(&get("width")?, "width")?,
                float(&get("height")?, "height")?,
                float(&get("frequency")?, "frequency")?,
                float(&get("yaw_rate")?, "yaw_rate")?,
            )
            .map_err(core)?,
        ),
        "waypoints" => R::Waypoints(
            crate::Waypoints::new(
                numbers(&get("times")?, "reference.times")?,
                triples(&get("points")?, "reference.points")?,
            )
            .map_err(core)?,
        ),
        "samples" => R::Samples(
            crate::SampledReference::new(
                numbers(&get("times")?, "reference.times")?,
                triples(&get("values")?, "reference.values")?,
            )
            .map_err(core)?,
        ),
        _ => {
            return Err(parameter_error(
                py,
                format!(
                    "unknown reference kind {kind:?}: expected one of {:?}",
                    R::KINDS
                ),
            ))
        }
    };
    Ok(spec)
}

fn reference_dict<'py>(
    py: Python<'py>,
    r: &crate::scenario::ReferenceSpec,
) -> PyResult<Bound<'py, PyDict>> {
    use crate::scenario::ReferenceSpec as R;
    let d = PyDict::new(py);
    d.set_item("kind", r.kind())?;
    let rows = |v: &[Vector3<f64>]| v.iter().map(|p| p.as_slice().to_vec()).collect::<Vec<_>>();
    match r {
        R::Circle(c) => {
            d.set_item("radius", c.radius())?;
            d.set_item("frequency", c.frequency())?;
            d.set_item("yaw_rate", c.yaw_rate())?;
        }
        R::Line(l) => {
            d.set_item("start", l.start().as_slice().to_vec())?;
            d.set_item("velocity", l.velocity().as_slice().to_vec())?;
        }
        R::FigureEight(f) => {
            d.set_item("width", f.width())?;
            d.set_item("height", f.height())?;
            d.set_item("frequency", f.frequency())?;
            d.set_item("yaw_rate", f.yaw_rate())?;
        }
        R::Waypoints(w) => {
            d.set_item("times", w.times().to_vec())?;
            d.set_item("points", rows(w.points()))?;
        }
        R::Samples(s) => {
            d.set_item("times", s.times().to_vec())?;
            d.set_item("values", rows(s.values()))?;
        }
    }
    Ok(d)
}

/// Physical parameters of the robot (Table 1 by default), SI units; validated on construction.
#[pyclass(module = "omnismc._core", frozen, eq, from_py_object)]
#[derive(Clone, Copy, PartialEq)]
pub struct RobotParams {
    inner: CoreParams<f64>,
}

#[pymethods]
impl RobotParams {
    #[new]
    #[pyo3(signature = (*, mass=None, body_inertia=None, wheel_distance=None, drive_gain=None, wheel_friction=None, wheel_inertia=None, wheel_radius=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        mass: Option<&Bound<'_, PyAny>>,
        body_inertia: Option<&Bound<'_, PyAny>>,
        wheel_distance: Option<&Bound<'_, PyAny>>,
        drive_gain: Option<&Bound<'_, PyAny>>,
        wheel_friction: Option<&Bound<'_, PyAny>>,
        wheel_inertia: Option<&Bound<'_, PyAny>>,
        wheel_radius: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let t = CoreParams::<f64>::table1();
        let get = |v: Option<&Bound<'_, PyAny>>, name: &str, default: f64| match v {
            Some(v) if !v.is_none() => float(v, name),
            _ => Ok(default),
        };
        CoreParams::new(
            get(mass, "mass", t.mass())?,
            get(body_inertia, "body_inertia", t.body_inertia())?,
            get(wheel_distance, "wheel_distance", t.wheel_distance())?,
            get(drive_gain, "drive_gain", t.drive_gain())?,
            get(wheel_friction, "wheel_friction", t.wheel_friction())?,
            get(wheel_inertia, "wheel_inertia", t.wheel_inertia())?,
            get(wheel_radius, "wheel_radius", t.wheel_radius())?,
        )
        .map(|inner| Self { inner })
        .map_err(|e| core_error(py, e))
    }

    /// Robot mass M, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    /// Body moment of inertia I_v, kg·m².
    #[getter]
    fn body_inertia(&self) -> f64 {
        self.inner.body_inertia()
    }
    /// Centre-to-wheel distance L, m.
    #[getter]
    fn wheel_distance(&self) -> f64 {
        self.inner.wheel_distance()
    }
    /// Driving gain k.
    #[getter]
    fn drive_gain(&self) -> f64 {
        self.inner.drive_gain()
    }
    /// Viscous wheel friction c, kg·m²/s.
    #[getter]
    fn wheel_friction(&self) -> f64 {
        self.inner.wheel_friction()
    }
    /// Wheel moment of inertia I_w, kg·m².
    #[getter]
    fn wheel_inertia(&self) -> f64 {
        self.inner.wheel_inertia()
    }
    /// Wheel radius r, m.
    #[getter]
    fn wheel_radius(&self) -> f64 {
        self.inner.wheel_radius()
    }

    /// The derived coefficients a1, a2, a2_body, a3, b1, b2.
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.coefficients();
        let d = PyDict::new(py);
        for (k, v) in [
            ("a1", c.a1),
            ("a2", c.a2),
            ("a2_body", c.a2_body),
            ("a3", c.a3),
            ("b1", c.b1),
            ("b2", c.b2),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The same robot with mass, wheel friction and body inertia multiplied by factors.
    #[pyo3(signature = (mass=None, wheel_friction=None, body_inertia=None))]
    fn scaled(
        &self,
        py: Python<'_>,
        mass: Option<&Bound<'_, PyAny>>,
        wheel_friction: Option<&Bound<'_, PyAny>>,
        body_inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let get = |v: Option<&Bound<'_, PyAny>>, name: &str| match v {
            Some(v) if !v.is_none() => float(v, name),
            _ => Ok(1.0),
        };
        self.inner
            .scaled(
                get(mass, "mass")?,
                get(wheel_friction, "wheel_friction")?,
                get(body_inertia, "body_inertia")?,
            )
            .map(|inner| Self { inner })
            .map_err(|e| core_error(py, e))
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "RobotParams(mass={}, body_inertia={}, wheel_distance={}, drive_gain={}, wheel_friction={}, wheel_inertia={}, wheel_radius={})",
            p.mass(), p.body_inertia(), p.wheel_distance(), p.drive_gain(), p.wheel_friction(), p.wheel_inertia(), p.wheel_radius()
        )
    }
}

/// `(A, B)` as numpy arrays.
type MatrixPair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn mat3<'py>(py: Python<'py>, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| m[(i, j)]).collect())
        .collect();
    Ok(PyArray2::from_vec2(py, &rows)?)
}

/// The world-frame plant β̈ = A(φ̇) β̇ + B(φ) u + d, state [x, y, φ, ẋ, ẏ, φ̇].
#[pyclass(module = "omnismc._core", frozen)]
pub struct Plant {
    inner: CorePlant<f64>,
    params: RobotParams,
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (params=None))]
    fn new(params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let params = match params {
            Some(p) if !p.is_none() => p.extract::<RobotParams>().map_err(|_| {
                parameter_error(
                    p.py(),
                    format!(
                        "invalid params: expected omnismc.RobotParams, got {}",
                        repr(p)
                    ),
                )
            })?,
            _ => RobotParams {
                inner: CoreParams::table1(),
            },
        };
        Ok(Self {
            inner: CorePlant::new(params.inner),
            params,
        })
    }

    /// The robot parameters.
    #[getter]
    fn params(&self) -> RobotParams {
        self.params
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
        let d = match disturbance {
            Some(d) => Vector3::from(floats::<3>(d, "disturbance")?),
            None => Vector3::zeros(),
        };
        Ok(self
            .inner
            .derivative(&x, &u, &d)
            .as_slice()
            .to_vec()
            .into_pyarray(py))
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
        Ok(self
            .inner
            .wheel_speeds(&x)
            .as_slice()
            .to_vec()
            .into_pyarray(py))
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
        let d = match disturbance {
            Some(d) => Vector3::from(floats::<3>(d, "disturbance")?),
            None => Vector3::zeros(),
        };
        let dt = float(dt, "dt")?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(parameter_error(
                py,
                format!("invalid dt = {dt}: expected a finite number > 0"),
            ));
        }
        // At most 2e7 steps: a trajectory of about 1 GB.
        let steps = whole(steps, "steps", 0, 20_000_000)? as usize;
        let plant = self.inner;
        let out = detached(py, move || {
            let mut out = Vec::with_capacity(6 * (steps + 1));
            let mut x = x0;
            out.extend_from_slice(x.as_slice());
            for k in 0..steps {
                x = plant.rk4_step(k as f64 * dt, &x, &u, dt, |_, _| d);
                out.extend_from_slice(x.as_slice());
            }
            out
        })?;
        out.into_pyarray(py).reshape([steps + 1, 6])
    }
}

/// A closed-loop scenario: all settings of one run (see `omnismc.paper_scenario`).
#[pyclass(module = "omnismc._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    inner: scenario::Scenario,
}

const OVERRIDES: [&str; 34] = [
    "name",
    "controller",
    "dt",
    "t_end",
    "control_period",
    "initial_state",
    "params",
    "plant_params",
    "drift",
    "disturbance",
    "noise_power",
    "noise_sample_time",
    "seed",
    "lambda_",
    "eta",
    "switching",
    "boundary_layer",
    "learning_rate",
    "momentum",
    "rbf_widths",
    "rbf_centers",
    "input_scale",
    "radius",
    "frequency",
    "yaw_rate",
    "steady_state_from",
    "settling_band",
    "record_every",
    "state_bound",
    "reference",
    "leakage",
    "weight_bound",
    "input_limit",
    "rate_limit",
];

fn switching_name(s: &Switching<f64>) -> (&'static str, f64) {
    match s {
        Switching::Sign => ("sign", 0.0),
        Switching::Saturation(w) => ("saturation", *w),
        Switching::Tanh(w) => ("tanh", *w),
    }
}

impl Scenario {
    fn apply(s: &mut scenario::Scenario, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let py = v.py();
        match key {
            "name" => {
                s.name = v
                    .extract()
                    .map_err(|_| parameter_error(py, "invalid name: expected a string".into()))?
            }
            "controller" => {
                let name: String = v.extract().map_err(|_| {
                    parameter_error(py, "invalid controller: expected a string".into())
                })?;
                let kind = ControllerKind::from_name(&name).ok_or_else(|| {
                    parameter_error(
                        py,
                        format!(
                            "unknown controller {name:?}: expected one of {:?}",
                            ControllerKind::NAMES
                        ),
                    )
                })?;
                s.set_controller(kind);
            }
            "dt" => s.dt = float(v, key)?,
            "t_end" => s.t_end = float(v, key)?,
            "control_period" => s.control_period = float(v, key)?,
            "initial_state" => {
                s.initial_state = if v.is_none() {
                    None
                } else {
                    Some(floats::<6>(v, key)?)
                }
            }
            "reference" => s.reference = reference_spec(v)?,
            "params" | "plant_params" => {
                let p: RobotParams = v.extract().map_err(|_| {
                    parameter_error(
                        py,
                        format!(
                            "invalid {key}: expected omnismc.RobotParams, got {}",
                            repr(v)
                        ),
                    )
                })?;
                if key == "params" {
                    s.params = p.inner
                } else {
                    s.plant_params = p.inner
                }
            }
            "drift" => {
                s.drift = if v.is_none() {
                    None
                } else {
                    let d = v.cast::<PyDict>().map_err(|_| {
                        parameter_error(
                            py,
                            "invalid drift: expected None or a dict with target, start, duration"
                                .into(),
                        )
                    })?;
                    let get = |k: &str| {
                        d.get_item(k).ok().flatten().ok_or_else(|| {
                            parameter_error(py, format!("invalid drift: missing {k:?}"))
                        })
                    };
                    let target: RobotParams = get("target")?.extract().map_err(|_| {
                        parameter_error(
                            py,
                            "invalid drift.target: expected omnismc.RobotParams".into(),
                        )
                    })?;
                    Some(ParameterDrift {
                        target: target.inner,
                        start: float(&get("start")?, "drift.start")?,
                        duration: float(&get("duration")?, "drift.duration")?,
                    })
                }
            }
            "disturbance" => {
                s.disturbance = if v.is_none() {
                    DisturbanceSpec::default()
                } else if let Ok(d) = v.cast::<PyDict>() {
                    let mut spec = DisturbanceSpec::default();
                    for (k, val) in d.iter() {
                        let k: String = k.extract()?;
                        let arr = floats::<3>(&val, &format!("disturbance.{k}"))?;
                        match k.as_str() {
                            "offset" => spec.offset = arr,
                            "amplitude" => spec.amplitude = arr,
                            "frequency" => spec.frequency = arr,
                            "phase" => spec.phase = arr,
                            _ => return Err(parameter_error(py, format!("unknown disturbance key {k:?}: expected offset, amplitude, frequency, phase"))),
                        }
                    }
                    spec
                } else {
                    DisturbanceSpec {
                        offset: floats::<3>(v, key)?,
                        ..Default::default()
                    }
                }
            }
            "noise_power" => s.noise_power = float(v, key)?,
            "noise_sample_time" => s.noise_sample_time = float(v, key)?,
            "seed" => {
                s.seed = v.extract().map_err(|_| {
                    parameter_error(
                        py,
                        format!(
                            "invalid seed = {}: expected a whole number in [0, 2**64)",
                            repr(v)
                        ),
                    )
                })?
            }
            "lambda_" => s.surface.lambda = Vector3::from(floats::<3>(v, "lambda")?),
            "eta" => s.surface.eta = Vector3::from(floats::<3>(v, key)?),
            "switching" => {
                let name: String = v.extract().map_err(|_| {
                    parameter_error(py, "invalid switching: expected a string".into())
                })?;
                let (_, w) = switching_name(&s.surface.switching);
                let w = if w > 0.0 { w } else { 0.01 };
                s.surface.switching = match name.as_str() {
                    "sign" => Switching::Sign,
                    "saturation" => Switching::Saturation(w),
                    "tanh" => Switching::Tanh(w),
                    _ => return Err(parameter_error(py, format!("unknown switching {name:?}: expected one of [\"sign\", \"saturation\", \"tanh\"]"))),
                };
            }
            "boundary_layer" => {
                let w = float(v, key)?;
                s.surface.switching = match s.surface.switching {
                    Switching::Tanh(_) => Switching::Tanh(w),
                    _ => Switching::Saturation(w),
                };
            }
            "learning_rate" => s.asmc.learning_rate = Vector3::from(floats::<3>(v, key)?),
            "momentum" => s.asmc.momentum = float(v, key)?,
            "leakage" => s.asmc.leakage = float(v, key)?,
            "weight_bound" => s.asmc.weight_bound = optional_float(v, key)?,
            "input_limit" => s.input_limit = optional_float(v, key)?,
            "rate_limit" => s.rate_limit = optional_float(v, key)?,
            "rbf_widths" => s.asmc.widths = floats::<5>(v, key)?.into(),
            "rbf_centers" => {
                // Five levels (neuron j at level j on every input), or rows of 5 per input.
                s.asmc.centers = if let Ok(levels) = floats::<5>(v, key) {
                    nalgebra::SMatrix::<f64, 5, 5>::from_fn(|_, j| {
                        levels.get(j).copied().unwrap_or(0.0)
                    })
                } else {
                    let rows: Vec<Bound<'_, PyAny>> =
                        v.try_iter().and_then(|it| it.collect()).map_err(|_| {
                            parameter_error(
                                py,
                                "invalid rbf_centers: expected 5 levels or 5 rows of 5".into(),
                            )
                        })?;
                    if rows.len() != 5 {
                        return Err(parameter_error(
                            py,
                            "invalid rbf_centers: expected 5 levels or 5 rows of 5".into(),
                        ));
                    }
                    let mut c = nalgebra::SMatrix::<f64, 5, 5>::zeros();
                    for (mut row, r) in c.row_iter_mut().zip(&rows) {
                        row.copy_from_slice(&floats::<5>(r, "rbf_centers row")?);
                    }
                    c
                };
            }
            "input_scale" if v.is_none() => s.derive_input_scale = true,
            "input_scale" => {
                let rows: Vec<Bound<'_, PyAny>> =
                    v.try_iter().and_then(|it| it.collect()).map_err(|_| {
                        parameter_error(
                            py,
                            "invalid input_scale: expected 3 rows of 5 numbers".into(),
                        )
                    })?;
                if rows.len() != 3 {
                    return Err(parameter_error(
                        py,
                        format!(
                            "invalid input_scale: expected 3 rows of 5 numbers, got {} rows",
                            rows.len()
                        ),
                    ));
                }
                s.derive_input_scale = false;
                // Row i of the argument is net i's scale: column i of the settings.
                for (mut column, row) in s.asmc.input_scale.column_iter_mut().zip(&rows) {
                    column.copy_from_slice(&floats::<5>(row, "input_scale row")?);
                }
            }
            "radius" | "frequency" | "yaw_rate" => {
                let crate::scenario::ReferenceSpec::Circle(c) = &s.reference else {
                    return Err(parameter_error(
                        py,
                        format!(
                            "invalid {key}: the reference is a {}, not a circle (set reference=...)",
                            s.reference.kind()
                        ),
                    ));
                };
                let (mut r, mut f, mut w) = (c.radius(), c.frequency(), c.yaw_rate());
                let x = float(v, key)?;
                match key {
                    "radius" => r = x,
                    "frequency" => f = x,
                    _ => w = x,
                }
                s.reference = crate::scenario::ReferenceSpec::Circle(
                    crate::Circle::new(r, f, w).map_err(|e| core_error(py, e))?,
                );
            }
            "steady_state_from" => s.metrics.steady_state_from = float(v, key)?,
            "settling_band" => s.metrics.settling_band = float(v, key)?,
            "state_bound" => s.state_bound = float(v, key)?,
            "record_every" => {
                s.record_every = v.extract().map_err(|_| {
                    parameter_error(
                        py,
                        format!(
                            "invalid record_every = {}: expected a whole number >= 1",
                            repr(v)
                        ),
                    )
                })?
            }
            _ => {
                return Err(parameter_error(
                    py,
                    format!("unknown scenario field {key:?}: expected one of {OVERRIDES:?}"),
                ))
            }
        }
        Ok(())
    }
}

#[pymethods]
impl Scenario {
    /// One of the paper's scenarios ("nominal", "disturbance", "varying", "noise").
    #[staticmethod]
    #[pyo3(signature = (name=None, controller=None))]
    fn paper(
        py: Python<'_>,
        name: Option<&Bound<'_, PyAny>>,
        controller: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let name = name.map_or(Ok("nominal".into()), |n| string(n, "scenario"))?;
        let controller = controller.map_or(Ok("asmc_rbf".into()), |c| string(c, "controller"))?;
        let (name, controller) = (name.as_str(), controller.as_str());
        let kind = ControllerKind::from_name(controller).ok_or_else(|| {
            parameter_error(
                py,
                format!(
                    "unknown controller {controller:?}: expected one of {:?}",
                    ControllerKind::NAMES
                ),
            )
        })?;
        let inner = scenario::Scenario::paper(name, kind).ok_or_else(|| {
            parameter_error(
                py,
                format!("unknown scenario {name:?}: expected one of {PAPER_SCENARIOS:?}"),
            )
        })?;
        Ok(Self { inner })
    }

    /// A copy with the given fields replaced; validated as a whole.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut s = self.inner.clone();
        if let Some(o) = overrides {
            // The controller first: switching presets must not undo the other overrides.
            if let Some(c) = o.get_item("controller")? {
                Self::apply(&mut s, "controller", &c)?;
            }
            for (k, v) in o.iter() {
                let k: String = k.extract()?;
                if k != "controller" {
                    Self::apply(&mut s, &k, &v)?;
                }
            }
        }
        s.validate().map_err(|e| core_error(py, e))?;
        Ok(Self { inner: s })
    }

    /// Every field as a dict: `replace(**s.to_dict())` gives an equal scenario.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let d = PyDict::new(py);
        d.set_item("name", &s.name)?;
        d.set_item("controller", s.controller.name())?;
        d.set_item("dt", s.dt)?;
        d.set_item("t_end", s.t_end)?;
        d.set_item("control_period", s.control_period)?;
        d.set_item("initial_state", s.initial_state.map(|x| x.to_vec()))?;
        d.set_item("params", RobotParams { inner: s.params })?;
        d.set_item(
            "plant_params",
            RobotParams {
                inner: s.plant_params,
            },
        )?;
        match &s.drift {
            None => d.set_item("drift", py.None())?,
            Some(dr) => {
                let x = PyDict::new(py);
                x.set_item("target", RobotParams { inner: dr.target })?;
                x.set_item("start", dr.start)?;
                x.set_item("duration", dr.duration)?;
                d.set_item("drift", x)?;
            }
        }
        let dist = PyDict::new(py);
        dist.set_item("offset", s.disturbance.offset.to_vec())?;
        dist.set_item("amplitude", s.disturbance.amplitude.to_vec())?;
        dist.set_item("frequency", s.disturbance.frequency.to_vec())?;
        dist.set_item("phase", s.disturbance.phase.to_vec())?;
        d.set_item("disturbance", dist)?;
        d.set_item("noise_power", s.noise_power)?;
        d.set_item("noise_sample_time", s.noise_sample_time)?;
        d.set_item("seed", s.seed)?;
        d.set_item("lambda_", s.surface.lambda.as_slice().to_vec())?;
        d.set_item("eta", s.surface.eta.as_slice().to_vec())?;
        let (sw, w) = switching_name(&s.surface.switching);
        d.set_item("switching", sw)?;
        if w > 0.0 {
            d.set_item("boundary_layer", w)?;
        }
        d.set_item("learning_rate", s.asmc.learning_rate.as_slice().to_vec())?;
        d.set_item("momentum", s.asmc.momentum)?;
        d.set_item("leakage", s.asmc.leakage)?;
        d.set_item("weight_bound", s.asmc.weight_bound)?;
        d.set_item("input_limit", s.input_limit)?;
        d.set_item("rate_limit", s.rate_limit)?;
        d.set_item("rbf_widths", s.asmc.widths.as_slice().to_vec())?;
        let centers: Vec<Vec<f64>> = s
            .asmc
            .centers
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect();
        d.set_item("rbf_centers", centers)?;
        if s.derive_input_scale {
            d.set_item("input_scale", py.None())?;
        } else {
            let scale: Vec<Vec<f64>> = s
                .asmc
                .input_scale
                .column_iter()
                .map(|c| c.iter().copied().collect())
                .collect();
            d.set_item("input_scale", scale)?;
        }
        d.set_item("reference", reference_dict(py, &s.reference)?)?;
        d.set_item("steady_state_from", s.metrics.steady_state_from)?;
        d.set_item("settling_band", s.metrics.settling_band)?;
        d.set_item("record_every", s.record_every)?;
        d.set_item("state_bound", s.state_bound)?;
        Ok(d)
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Controller name.
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.controller.name()
    }
    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// Duration, s.
    #[getter]
    fn t_end(&self) -> f64 {
        self.inner.t_end
    }
    /// Control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period
    }
    /// Noise power on the measured pose.
    #[getter]
    fn noise_power(&self) -> f64 {
        self.inner.noise_power
    }
    /// Noise seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }
    /// Wheel input limit in the loop, or None.
    #[getter]
    fn input_limit(&self) -> Option<f64> {
        self.inner.input_limit
    }
    /// Wheel input rate limit (per second), or None.
    #[getter]
    fn rate_limit(&self) -> Option<f64> {
        self.inner.rate_limit
    }
    /// Trace decimation.
    #[getter]
    fn record_every(&self) -> u64 {
        self.inner.record_every
    }
    /// Controller's model.
    #[getter]
    fn params(&self) -> RobotParams {
        RobotParams {
            inner: self.inner.params,
        }
    }
    /// True plant at t = 0.
    #[getter]
    fn plant_params(&self) -> RobotParams {
        RobotParams {
            inner: self.inner.plant_params,
        }
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, controller={:?}, dt={}, t_end={}, control_period={})",
            self.inner.name,
            self.inner.controller.name(),
            self.inner.dt,
            self.inner.t_end,
            self.inner.control_period
        )
    }
}

fn rows<'py>(py: Python<'py>, v: Vec<f64>, n: usize, m: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(v.into_pyarray(py).reshape([n, m])?.into_any())
}

/// The Python view of an outcome: a dict of arrays ("t", "state", "reference", "error",
/// "control", "sliding", "estimate", "weights"), "metrics" (a dict) and "failure" (None, or a
/// dict with "message", "step", "time", "state" when the run diverged).
fn outcome_dict<'py>(py: Python<'py>, outcome: scenario::Outcome) -> PyResult<Bound<'py, PyDict>> {
    let tr = outcome.trace;
    let n = tr.len();
    let d = PyDict::new(py);
    d.set_item("t", tr.t.into_pyarray(py))?;
    d.set_item("state", rows(py, tr.state, n, 6)?)?;
    d.set_item("reference", rows(py, tr.reference, n, 3)?)?;
    d.set_item("error", rows(py, tr.error, n, 3)?)?;
    d.set_item("control", rows(py, tr.control, n, 3)?)?;
    d.set_item("sliding", rows(py, tr.sliding, n, 3)?)?;
    d.set_item("estimate", rows(py, tr.estimate, n, 3)?)?;
    // Stored per row as W, V, Z (5 each): shape (N, 3, 5).
    d.set_item(
        "weights",
        tr.weights
            .into_pyarray(py)
            .reshape([n, 3, crate::controller::NEURONS])?,
    )?;
    let m = &outcome.metrics;
    let md = PyDict::new(py);
    for (k, v) in [
        ("settling_time", m.settling_time),
        ("steady_state_error", m.steady_state_error),
        ("steady_state_yaw_error", m.steady_state_yaw_error),
        ("overshoot_percent", m.overshoot_percent),
        ("control_energy", m.control_energy),
        ("max_control", m.max_control),
        ("chattering", m.chattering),
        ("duration", m.duration),
    ] {
        md.set_item(k, v)?;
    }
    for (k, v) in [
        ("iae", m.iae),
        ("ise", m.ise),
        ("itae", m.itae),
        ("rmse", m.rmse),
        ("steady_state_rmse", m.steady_state_rmse),
        ("sliding_max", m.sliding_max),
        ("sliding_rms", m.sliding_rms),
    ] {
        md.set_item(k, v.to_vec())?;
    }
    md.set_item("samples", m.samples)?;
    d.set_item("metrics", md)?;
    match outcome.error {
        None => d.set_item("failure", py.None())?,
        Some(e) => {
            let ed = PyDict::new(py);
            ed.set_item("message", e.to_string())?;
            if let Error::Diverged { step, time, state } = e {
                ed.set_item("step", step)?;
                ed.set_item("time", time)?;
                ed.set_item("state", state.to_vec())?;
            }
            d.set_item("failure", ed)?;
        }
    }
    Ok(d)
}

/// Runs a scenario with the GIL released; see `outcome_dict` for the result.
#[pyfunction]
#[pyo3(signature = (scenario, trace=true))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    trace: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario, "scenario")?;
    let outcome = detached(py, move || s.run_with(trace))?.map_err(|e| core_error(py, e))?;
    outcome_dict(py, outcome)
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
    let threads = match threads {
        Some(t) if !t.is_none() => Some(whole(t, "threads", 1, 1024)? as usize),
        _ => None,
    };
    let not_a_list = || {
        parameter_error(
            py,
            format!(
                "invalid scenarios: expected a sequence of omnismc.Scenario, got {}",
                repr(scenarios)
            ),
        )
    };
    if scenarios.is_instance_of::<pyo3::types::PyString>() {
        return Err(not_a_list());
    }
    let items: Vec<Bound<'py, PyAny>> = scenarios
        .try_iter()
        .and_then(|it| it.collect())
        .map_err(|_| not_a_list())?;
    let mut inner = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        inner.push(scenario_arg(item, &format!("scenarios[{i}]"))?);
    }
    let outcomes =
        detached(py, move || scenario::run_batch(&inner, threads, trace))?.map_err(|e| {
            raise(
                py,
                "SimulationError",
                format!("could not start the thread pool: {e}"),
            )
        })?;
    outcomes
        .into_iter()
        .map(|o| outcome_dict(py, o.map_err(|e| core_error(py, e))?))
        .collect()
}

/// What the scenario's reference needs of the actuators: a dict with "peak_input" and
/// "peak_rate" (of the feed-forward on the controller's model).
#[pyfunction]
fn feasibility<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario, "scenario")?;
    let ff = detached(py, move || s.feedforward())?;
    let d = PyDict::new(py);
    d.set_item("peak_input", ff.peak_input)?;
    d.set_item("peak_rate", ff.peak_rate)?;
    Ok(d)
}

/// The controller names `paper_scenario` accepts.
#[pyfunction]
fn controller_names() -> Vec<&'static str> {
    ControllerKind::NAMES.to_vec()
}

/// The paper's scenario names.
#[pyfunction]
fn scenario_names() -> Vec<&'static str> {
    PAPER_SCENARIOS.to_vec()
}

/// The scenario fields `Scenario.replace` accepts.
#[pyfunction]
fn scenario_fields() -> Vec<&'static str> {
    OVERRIDES.to_vec()
}

/// Label of a controller name for tables and figures.
#[pyfunction]
fn controller_label(py: Python<'_>, name: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    let name = string(name, "controller")?;
    ControllerKind::from_name(&name)
        .map(|k| k.label())
        .ok_or_else(|| {
            parameter_error(
                py,
                format!(
                    "unknown controller {name:?}: expected one of {:?}",
                    ControllerKind::NAMES
                ),
            )
        })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RobotParams>()?;
    m.add_class::<Plant>()?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(controller_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_fields, m)?)?;
    m.add_function(wrap_pyfunction!(controller_label, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
