//! The user's own controller and reference, written in Python, run in the Rust loop.
//!
//! They run with the GIL held (each sample calls Python). An exception they raise (Ctrl-C
//! included: Python handles signals while it runs their code) stops the run through its
//! [`RunControl`] and is raised unchanged once the loop has stopped.

use std::cell::RefCell;
use std::string::String;
use std::vec::Vec;

use nalgebra::Vector3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyList, PyTuple};

use super::convert::floats_in;
use crate::controller::{Controller, Diagnostics, SlidingSurface};
use crate::scenario::RunControl;
use crate::{Reference, State, Trajectory};

/// One sample of the reference, as a user's controller sees it.
#[pyclass(module = "omnismc._core", frozen)]
pub struct ReferenceSample {
    r: Reference<f64>,
}

#[pymethods]
impl ReferenceSample {
    /// `β_d = [x_d, y_d, φ_d]`, m, m, rad.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.r.position.as_slice())
    }
    /// `β̇_d`, m/s, m/s, rad/s.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.r.velocity.as_slice())
    }
    /// `β̈_d`, m/s², m/s², rad/s².
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.r.acceleration.as_slice())
    }

    fn __repr__(&self) -> String {
        let r = &self.r;
        std::format!(
            "ReferenceSample(position={:?}, velocity={:?}, acceleration={:?})",
            r.position.as_slice(),
            r.velocity.as_slice(),
            r.acceleration.as_slice()
        )
    }
}

/// Three finite numbers from what Python returned: a fast path for lists and tuples of floats
/// and float64 arrays, the general conversion otherwise, whose error names `field` (a bool, a
/// complex number, bytes or a string is refused as everywhere else) with `context` after what
/// was expected.
pub fn three_in(v: &Bound<'_, PyAny>, field: &str, context: &str) -> PyResult<Vector3<f64>> {
    super::convert::unmasked(v, field)?;
    let fast = if let Ok(seq) = v.cast::<PyList>() {
        exact_floats(seq.iter())
    } else if let Ok(seq) = v.cast::<PyTuple>() {
        exact_floats(seq.iter())
    } else if let Ok(a) = v.cast::<PyArray1<f64>>() {
        a.try_readonly()
            .ok()
            .and_then(|ro| <[f64; 3]>::try_from(ro.as_slice().unwrap_or(&[])).ok())
    } else {
        None
    };
    match fast {
        Some(a) if a.iter().all(|x| x.is_finite()) => Ok(a.into()),
        _ => floats_in::<3>(v, field, context).map(Vector3::from),
    }
}

/// Three numbers from what Python returned (see [`three_in`]).
pub fn three(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Vector3<f64>> {
    three_in(v, field, "")
}

/// The values of exactly three Python floats (not ints, bools or anything else: those take
/// the general conversion).
fn exact_floats<'py>(items: impl Iterator<Item = Bound<'py, PyAny>>) -> Option<[f64; 3]> {
    let mut out = [0.0; 3];
    let mut n = 0;
    for item in items {
        let slot = out.get_mut(n)?;
        *slot = item.cast_exact::<PyFloat>().ok()?.value();
        n += 1;
    }
    (n == 3).then_some(out)
}

/// A controller written in Python: `fn(t, state, reference) -> u`, or an object with
/// `update(t, state, reference, period) -> u` and `reset()`. Sampled and held by the loop like
/// the built-in ones; its diagnostics use the scenario's sliding surface.
pub struct PyController<'py> {
    call: Bound<'py, PyAny>,
    with_period: bool,
    surface: SlidingSurface<f64>,
    control: &'py RunControl,
    last: Diagnostics<f64>,
    /// The first exception it raised (or a malformed or non-finite output).
    pub error: Option<PyErr>,
}

impl<'py> PyController<'py> {
    /// From a callable or an object with `update` (whose `reset()` is called now).
    pub fn new(
        obj: &Bound<'py, PyAny>,
        surface: SlidingSurface<f64>,
        control: &'py RunControl,
    ) -> PyResult<Self> {
        let (call, with_period) = match obj.getattr("update") {
            Ok(update) if update.is_callable() => {
                if let Ok(reset) = obj.getattr("reset") {
                    reset.call0()?;
                }
                (update, true)
            }
            _ if obj.is_callable() => (obj.clone(), false),
            _ => {
                return Err(super::errors::parameter(
                    obj.py(),
                    &crate::scenario::ParameterError::new(
                        "controller",
                        crate::scenario::Input::Unsupported(super::convert::repr(obj)),
                        "fn(t, state, reference) -> u, or an object with update(t, state, reference, period) and reset()",
                    ),
                ))
            }
        };
        Ok(Self {
            call,
            with_period,
            surface,
            control,
            last: Diagnostics::default(),
            error: None,
        })
    }

    fn ask(
        &self,
        t: f64,
        state: &State<f64>,
        reference: &Reference<f64>,
        period: f64,
    ) -> PyResult<Vector3<f64>> {
        let py = self.call.py();
        let x = PyArray1::from_slice(py, state.as_slice());
        let r = Bound::new(py, ReferenceSample { r: *reference })?;
        let u = if self.with_period {
            self.call.call1((t, x, r, period))?
        } else {
            self.call.call1((t, x, r))?
        };
        three_in(
            &u,
            "controller output",
            &std::format!(" (your controller's output at t = {} s)", crate::Num(t)),
        )
    }
}

impl Controller<f64> for PyController<'_> {
    /// A sample the built-in controllers would refuse (a lost measurement: NaN) is not passed
    /// to the Python controller: its last output is held, as theirs is.
    fn update(
        &mut self,
        t: f64,
        state: &State<f64>,
        _: &crate::Heading<f64>,
        reference: &Reference<f64>,
        period: f64,
    ) -> Diagnostics<f64> {
        if self.error.is_some() || !Diagnostics::usable(state, reference, period) {
            return self.last.held();
        }
        match self.ask(t, state, reference, period) {
            Ok(u) => {
                let (error, error_rate, sliding) = self.surface.errors(state, reference);
                self.last = Diagnostics {
                    u,
                    error,
                    error_rate,
                    sliding,
                    estimate: Vector3::zeros(),
                    held: false,
                };
                self.last
            }
            Err(e) => {
                self.error = Some(e);
                self.control.stop();
                self.last.held()
            }
        }
    }

    fn reset(&mut self) {
        self.last = Diagnostics::default();
    }
}

/// A reference written in Python: `fn(t) -> (position, velocity, acceleration)`, each 3
/// numbers (`[x, y, φ]` and their rates).
pub struct PyReference<'py> {
    call: Bound<'py, PyAny>,
    control: &'py RunControl,
    last: RefCell<Reference<f64>>,
    /// The first exception it raised (or a malformed return value).
    pub error: RefCell<Option<PyErr>>,
}

impl<'py> PyReference<'py> {
    /// From a callable, or a `ParameterError` naming `reference`.
    pub fn new(call: &Bound<'py, PyAny>, control: &'py RunControl) -> PyResult<Self> {
        if !call.is_callable() {
            return Err(super::errors::parameter(
                call.py(),
                &crate::scenario::ParameterError::new(
                    "reference",
                    crate::scenario::Input::Unsupported(super::convert::repr(call)),
                    "a function fn(t) returning (position, velocity, acceleration), 3 numbers each",
                ),
            ));
        }
        Ok(Self {
            call: call.clone(),
            control,
            last: RefCell::new(Reference::at_rest(Vector3::zeros())),
            error: RefCell::new(None),
        })
    }

    fn ask(&self, t: f64) -> PyResult<Reference<f64>> {
        let out = self.call.call1((t,))?;
        // At most four items taken (an endless iterator is refused, not read to its end).
        // Not iterable at all (None, a number): refused below as a wrong shape, in its words.
        let parts: Vec<Bound<'_, PyAny>> = match out.try_iter() {
            Ok(items) => items.take(4).collect::<PyResult<_>>()?,
            Err(e) if e.is_instance_of::<pyo3::exceptions::PyTypeError>(out.py()) => Vec::new(),
            Err(e) => return Err(e),
        };
        let [p, v, a] = parts.as_slice() else {
            return Err(super::errors::parameter(
                out.py(),
                &crate::scenario::ParameterError::new(
                    "reference",
                    crate::scenario::Input::Unsupported(super::convert::repr(&out)),
                    "fn(t) returning (position, velocity, acceleration), 3 numbers each",
                ),
            ));
        };
        let context = std::format!(" (your reference's value at t = {} s)", crate::Num(t));
        let read = |part: &Bound<'_, PyAny>, field: &str| -> PyResult<Vector3<f64>> {
            let v = three_in(part, field, &context)?;
            // A value the controllers would refuse as a glitch at every sample (they would
            // hold their output for good): refused here, naming it.
            match v
                .iter()
                .enumerate()
                .find(|(_, x)| x.abs() > crate::MAX_MEASUREMENT)
            {
                None => Ok(v),
                Some((i, x)) => Err(super::errors::parameter(
                    part.py(),
                    &crate::scenario::ParameterError::new(
                        std::format!("{field}[{i}]"),
                        crate::scenario::Input::Float(*x),
                        std::format!(
                            "a value within ±1e+06 (MAX_MEASUREMENT: the controllers refuse a reference beyond it as a glitch){context}"
                        ),
                    ),
                )),
            }
        };
        Ok(Reference {
            position: read(p, "reference position")?,
            velocity: read(v, "reference velocity")?,
            acceleration: read(a, "reference acceleration")?,
        })
    }

    /// The first exception, taken.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.borrow_mut().take()
    }
}

impl Trajectory<f64> for PyReference<'_> {
    fn sample(&self, t: f64) -> Reference<f64> {
        if self.error.borrow().is_none() {
            match self.ask(t) {
                Ok(r) => *self.last.borrow_mut() = r,
                Err(e) => {
                    *self.error.borrow_mut() = Some(e);
                    self.control.stop();
                }
            }
        }
        *self.last.borrow()
    }
}
