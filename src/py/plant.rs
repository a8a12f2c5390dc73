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
use crate::scenario::{self, Input};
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
        Input::from(&serde_json::to_value(self.inner).unwrap_or_default())
    }
}

fn build(py: Python<'_>, fields: &Input) -> PyResult<RobotParams> {
    build_at(py, fields, "")
}

/// The parameters of `fields` (Table 1's where not given), errors naming them under `at`
/// (e.g. `params.mass`).
fn build_at(py: Python<'_>, fields: &Input, at: &str) -> PyResult<RobotParams> {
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
    /// A factor that is not a real number (a str, a bool) is refused naming it; None is 1.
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

    /// Many open-loop segments at once, each from its own start state, with the logged inputs
    /// held piecewise constant (zero-order hold): the output-error model of identification.
    ///
    /// `times` (N,) s, strictly increasing; `inputs` (N, 3): `inputs[i]` is held over
    /// `[times[i], times[i+1])`; segment `j` starts at sample `first[j]` from `starts[j]`
    /// (6 values) and covers `lengths[j]` samples (≥ 1, `first[j] + lengths[j] ≤ N`); each
    /// sample interval takes `substeps` RK4 steps (1 to 10 000). Returns the states at every
    /// segment's samples, segment after segment, shape (Σ lengths, 6) (the first row of a
    /// segment is its start). The GIL is released while it runs; Ctrl-C stops a long call.
    /// Invalid arguments raise `omnismc.ParameterError` naming the argument (and the entry).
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
        let refuse = |field: &str, value: Input, expected: &str| {
            errors::parameter(
                py,
                &scenario::ParameterError::new(field, value, String::from(expected)),
            )
        };
        let (times, _) = real_array(times, "times", 1, "an array of N times, s", true)?;
        let n = times.len();
        if n < 1 {
            return Err(refuse(
                "times",
                Input::Unsupported(String::from("an empty array")),
                "an array of N >= 1 times, s",
            ));
        }
        if let Some((i, w)) = times
            .windows(2)
            .enumerate()
            .find(|(_, w)| w.get(1) <= w.first())
        {
            let (a, b) = (w.first().copied(), w.get(1).copied());
            return Err(refuse(
                &format!("times[{}]", i + 1),
                Input::Float(b.unwrap_or(f64::NAN)),
                &format!(
                    "a time after times[{i}] = {} (strictly increasing)",
                    a.unwrap_or(f64::NAN)
                ),
            ));
        }
        let (inputs, shape) = real_array(inputs, "inputs", 2, "an array of shape (N, 3)", true)?;
        if shape != [n, 3] {
            return Err(refuse(
                "inputs",
                Input::Unsupported(format!("an array of shape {shape:?}")),
                &format!("an array of shape ({n}, 3): one input per time"),
            ));
        }
        let (starts, shape) = real_array(starts, "starts", 2, "an array of shape (S, 6)", true)?;
        let segments = shape.first().copied().unwrap_or(0);
        if shape.get(1) != Some(&6) {
            return Err(refuse(
                "starts",
                Input::Unsupported(format!("an array of shape {shape:?}")),
                "an array of shape (S, 6): one start state per segment",
            ));
        }
        let first = index_array(first, "first", "an integer array of shape (S,)")?;
        let lengths = index_array(lengths, "lengths", "an integer array of shape (S,)")?;
        for (name, v) in [("first", &first), ("lengths", &lengths)] {
            if v.len() != segments {
                return Err(refuse(
                    name,
                    Input::Unsupported(format!("an array of shape ({},)", v.len())),
                    &format!("an integer array of shape ({segments},): one per segment"),
                ));
            }
        }
        let mut rows = 0usize;
        for (j, (&f, &l)) in first.iter().zip(&lengths).enumerate() {
            if f < 0 || f as u64 >= n as u64 {
                return Err(refuse(
                    &format!("first[{j}]"),
                    Input::Int(f.into()),
                    &format!("a sample index in [0, {n})"),
                ));
            }
            if l < 1 || (f as u64).saturating_add(l as u64) > n as u64 {
                return Err(refuse(
                    &format!("lengths[{j}]"),
                    Input::Int(l.into()),
                    &format!(
                        "a whole number in [1, {}] (the segment must end within the {n} samples)",
                        n as i64 - f
                    ),
                ));
            }
            rows = rows.saturating_add(l as usize);
        }
        let substeps = match substeps.map(input).transpose()?.unwrap_or(Input::Int(1)) {
            Input::Int(k) if (1..=10_000).contains(&k) => k as usize,
            other => return Err(refuse("substeps", other, "a whole number in [1, 10000]")),
        };
        if rows > MAX_SEGMENT_ROWS {
            return Err(refuse(
                "lengths",
                Input::Int(rows as i128),
                &format!("at most {MAX_SEGMENT_ROWS} states in all"),
            ));
        }
        let plant = self.inner;
        let work = (rows as u64).saturating_mul(substeps as u64);
        let out = interruptible(py, work, None, move |control| {
            let mut out: Vec<f64> = Vec::new();
            out.try_reserve_exact(6 * rows)
                .map_err(|_| crate::Error::OutOfMemory {
                    bytes: 48 * rows as u64,
                })?;
            let zero = Vector3::zeros();
            let mut done = 0u64;
            let segments = first.iter().zip(&lengths).zip(starts.chunks_exact(6));
            for (j, ((&f, &l), start)) in segments.enumerate() {
                let mut x = State::from_column_slice(start);
                out.extend_from_slice(x.as_slice());
                let (f, l) = (f as usize, l as usize);
                let span = times.get(f..f + l).unwrap_or_default();
                let held = inputs.get(3 * f..3 * (f + l - 1)).unwrap_or_default();
                for (w, u) in span.windows(2).zip(held.chunks_exact(3)) {
                    let (t0, t1) = (w.first().copied(), w.get(1).copied());
                    let (t0, t1) = (t0.unwrap_or(0.0), t1.unwrap_or(0.0));
                    let u = Vector3::from_column_slice(u);
                    let h = (t1 - t0) / substeps as f64;
                    for s in 0..substeps {
                        x = plant.rk4_step(t0 + h * s as f64, &x, &u, h, |_, _| zero);
                    }
                    out.extend_from_slice(x.as_slice());
                }
                let work = (l as u64).saturating_mul(substeps as u64);
                done = done.saturating_add(work);
                control.add_steps(work);
                if j % 64 == 63 && control.stopped() {
                    return Err(crate::Error::Interrupted {
                        step: done,
                        time: span.first().copied().unwrap_or(0.0),
                    });
                }
            }
            Ok(out)
        })?
        .map_err(|e| errors::core(py, "", e))?;
        out.into_pyarray(py).reshape([rows, 6])
    }
}

/// A numpy array (or anything `numpy.asarray` takes) of real numbers as `f64`s in row-major
/// order with its shape, or a `ParameterError` naming `field`: not numbers (bools, complex,
/// strings, objects), another number of dimensions, or (with `finite`) a value that is not
/// finite, named with its index (`starts[3][2]`).
fn real_array(
    obj: &Bound<'_, PyAny>,
    field: &str,
    ndim: usize,
    expected: &str,
    finite: bool,
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = obj.py();
    let refuse = |value: Input, what: String| {
        errors::parameter(py, &scenario::ParameterError::new(field, value, what))
    };
    convert::unmasked(obj, field)?;
    let np = py.import("numpy")?;
    let arr = match np.call_method1("asarray", (obj,)) {
        Ok(a) => a,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyException>(py) => {
            return Err(refuse(
                Input::Unsupported(convert::repr(obj)),
                String::from(expected),
            ))
        }
        Err(e) => return Err(e),
    };
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") || shape.len() != ndim {
        let got = if matches!(kind.as_str(), "f" | "i" | "u") {
            format!("an array of shape {shape:?}")
        } else {
            format!("an array of dtype kind {kind:?} (not real numbers)")
        };
        return Err(refuse(Input::Unsupported(got), String::from(expected)));
    }
    let floats = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let floats = floats
        .cast_into::<numpy::PyArrayDyn<f64>>()
        .map_err(PyErr::from)?;
    let ro = floats.try_readonly()?;
    let data = ro.as_slice()?;
    let mut out = Vec::new();
    out.try_reserve_exact(data.len())
        .map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("{field}: out of memory")))?;
    out.extend_from_slice(data);
    if finite {
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            let mut index = String::new();
            let mut rest = i;
            let mut strides: Vec<usize> = Vec::with_capacity(shape.len());
            let mut acc = 1usize;
            for d in shape.iter().rev() {
                strides.push(acc);
                acc = acc.saturating_mul(*d);
            }
            strides.reverse();
            for s in strides {
                let s = s.max(1);
                index.push_str(&format!("[{}]", rest / s));
                rest %= s;
            }
            return Err(errors::parameter(
                py,
                &scenario::ParameterError::new(
                    format!("{field}{index}"),
                    Input::Float(out.get(i).copied().unwrap_or(f64::NAN)),
                    "a finite number",
                ),
            ));
        }
    }
    Ok((out, shape))
}

/// Whole numbers from an integer array (not floats or bools), or a `ParameterError` naming
/// `field`.
fn index_array(obj: &Bound<'_, PyAny>, field: &str, expected: &str) -> PyResult<Vec<i64>> {
    let py = obj.py();
    let refuse = |value: Input| {
        errors::parameter(
            py,
            &scenario::ParameterError::new(field, value, String::from(expected)),
        )
    };
    convert::unmasked(obj, field)?;
    let np = py.import("numpy")?;
    let arr = match np.call_method1("asarray", (obj,)) {
        Ok(a) => a,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyException>(py) => {
            return Err(refuse(Input::Unsupported(convert::repr(obj))))
        }
        Err(e) => return Err(e),
    };
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") || shape.len() != 1 {
        return Err(refuse(Input::Unsupported(format!(
            "an array of dtype kind {kind:?} and shape {shape:?}"
        ))));
    }
    if kind == "u" {
        // Beyond i64 is beyond any log's length: refused below as out of range.
        let big: Vec<u64> = arr.call_method0("tolist")?.extract()?;
        return Ok(big
            .into_iter()
            .map(|v| i64::try_from(v).unwrap_or(i64::MAX))
            .collect());
    }
    arr.call_method0("tolist")?.extract()
}

/// At most this many states in one `simulate_segments` answer (1.2 GB).
const MAX_SEGMENT_ROWS: usize = 25_000_000;
