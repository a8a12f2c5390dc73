//! Open-loop segments of the plant under logged inputs held piecewise constant (zero-order
//! hold): the output-error model of identification, each segment from its own start state.
//! What `Plant.simulate_segments` runs in Python; the binding only converts the arrays.
//!
//! ```
//! use omnismc::segments::{Segments, Table};
//! use omnismc::{scenario::RunControl, Plant, RobotParams};
//!
//! let plant = Plant::new(RobotParams::<f64>::table1());
//! let times = [0.0, 0.01, 0.02];
//! let inputs = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
//! let starts = [0.0; 6];
//! let segments = Segments {
//!     starts: Table { values: &starts, shape: [1, 6] },
//!     inputs: Table { values: &inputs, shape: [3, 3] },
//!     times: &times,
//!     first: &[0],
//!     lengths: &[3],
//!     substeps: 4,
//! };
//! let checked = segments.check()?;
//! let mut out = vec![0.0; 6 * checked.rows()];
//! checked.simulate_into(&plant, &mut out, &RunControl::default())?;
//! let end = &out[6 * 2..]; // the state at t = 0.02 s
//! assert!(end[3].hypot(end[4]) > 0.0, "the held input moves the robot");
//! # Ok::<(), std::boxed::Box<dyn std::error::Error>>(())
//! ```

use std::format;
use std::string::String;

use nalgebra::Vector3;

use crate::scenario::{Input, ParameterError, RunControl};
use crate::{Error, Expected, Heading, Plant, State};

/// At most this many RK4 steps per sample interval.
pub const MAX_SUBSTEPS: i64 = 10_000;
/// At most this many states in one answer (Σ lengths; 1.2 GB of `f64`).
pub const MAX_SEGMENT_ROWS: usize = 25_000_000;

/// A table of real numbers in row-major order, with the shape it was given in (`[rows,
/// columns]`; `values` holds `rows · columns` of them).
#[derive(Clone, Copy, Debug)]
pub struct Table<'a> {
    /// The values, row after row.
    pub values: &'a [f64],
    /// `[rows, columns]`.
    pub shape: [usize; 2],
}

/// The arguments of a segment simulation, as given (checked by [`Segments::check`]).
#[derive(Clone, Copy, Debug)]
pub struct Segments<'a> {
    /// `(S, 6)`: segment `j` starts from `starts[j]` (`[x, y, φ, ẋ, ẏ, φ̇]`, SI units).
    pub starts: Table<'a>,
    /// `(N, 3)`: `inputs[i]` is held over `[times[i], times[i+1])`.
    pub inputs: Table<'a>,
    /// `(N,)`, s, strictly increasing, `N ≥ 1`.
    pub times: &'a [f64],
    /// `(S,)`: segment `j` starts at sample `first[j]`, in `[0, N)`.
    pub first: &'a [i64],
    /// `(S,)`: segment `j` covers `lengths[j]` samples, `≥ 1`, `first[j] + lengths[j] ≤ N`.
    pub lengths: &'a [i64],
    /// RK4 steps per sample interval, 1 to [`MAX_SUBSTEPS`].
    pub substeps: i64,
}

/// Segments that passed [`Segments::check`]: their run cannot be refused but for the buffer.
#[derive(Clone, Copy, Debug)]
pub struct CheckedSegments<'a> {
    segments: Segments<'a>,
    rows: usize,
}

fn refuse(field: impl Into<String>, value: Input, expected: impl Into<String>) -> ParameterError {
    ParameterError::new(field, value, expected)
}

fn shape_of(shape: [usize; 2]) -> Input {
    Input::Unsupported(format!("an array of shape {shape:?}"))
}

/// The first value of `values` that is not finite, named by its index under `field`
/// (`starts[3][2]`, `times[4]`) for a table of `columns` columns (0: a vector).
fn finite(field: &str, values: &[f64], columns: usize) -> Result<(), ParameterError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let index = match (i.checked_div(columns), i.checked_rem(columns)) {
                (Some(row), Some(column)) => format!("[{row}][{column}]"),
                _ => format!("[{i}]"),
            };
            let value = values.get(i).copied().unwrap_or(f64::NAN);
            Err(refuse(
                format!("{field}{index}"),
                Input::Float(value),
                "a finite number",
            ))
        }
    }
}

/// A table whose values fill its shape, every one finite.
fn table(field: &str, t: &Table<'_>, expected: &str) -> Result<(), ParameterError> {
    let [rows, cols] = t.shape;
    if rows.checked_mul(cols) != Some(t.values.len()) {
        return Err(refuse(
            field,
            Input::Unsupported(format!(
                "{} values in a shape of {:?}",
                t.values.len(),
                t.shape
            )),
            expected,
        ));
    }
    finite(field, t.values, cols.max(1))
}

impl<'a> Segments<'a> {
    /// Checks every argument, as `Plant.simulate_segments` documents them, naming the
    /// argument and the entry (`first[2]`, `starts[0][4]`) of the first that is invalid.
    pub fn check(self) -> Result<CheckedSegments<'a>, ParameterError> {
        let n = self.times.len();
        finite("times", self.times, 0)?;
        if n < 1 {
            return Err(refuse(
                "times",
                Input::Unsupported(String::from("an empty array")),
                "an array of N >= 1 times, s",
            ));
        }
        self.increasing()?;
        let inputs_shape = "an array of shape (N, 3)";
        table("inputs", &self.inputs, inputs_shape)?;
        if self.inputs.shape != [n, 3] {
            return Err(refuse(
                "inputs",
                shape_of(self.inputs.shape),
                format!("an array of shape ({n}, 3): one input per time"),
            ));
        }
        table("starts", &self.starts, "an array of shape (S, 6)")?;
        let [segments, columns] = self.starts.shape;
        if columns != 6 {
            return Err(refuse(
                "starts",
                shape_of(self.starts.shape),
                "an array of shape (S, 6): one start state per segment",
            ));
        }
        for (name, v) in [("first", self.first), ("lengths", self.lengths)] {
            if v.len() != segments {
                return Err(refuse(
                    name,
                    Input::Unsupported(format!("an array of shape ({},)", v.len())),
                    format!("an integer array of shape ({segments},): one per segment"),
                ));
            }
        }
        let rows = self.spans(n)?;
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(refuse(
                "substeps",
                Input::Int(self.substeps.into()),
                "a whole number in [1, 10000]",
            ));
        }
        if rows > MAX_SEGMENT_ROWS {
            return Err(refuse(
                "lengths",
                Input::Int(rows as i128),
                format!("at most {MAX_SEGMENT_ROWS} states in all"),
            ));
        }
        Ok(CheckedSegments {
            segments: self,
            rows,
        })
    }

    /// The first time that does not follow the one before it.
    fn increasing(&self) -> Result<(), ParameterError> {
        let pairs = self.times.windows(2).enumerate();
        match pairs
            .map(|(i, w)| (i, w.first(), w.get(1)))
            .find(|(_, a, b)| b <= a)
        {
            None => Ok(()),
            Some((i, a, b)) => Err(refuse(
                format!("times[{}]", i + 1),
                Input::Float(b.copied().unwrap_or(f64::NAN)),
                format!(
                    "a time after times[{i}] = {} (strictly increasing)",
                    a.copied().unwrap_or(f64::NAN)
                ),
            )),
        }
    }

    /// Each segment within the `n` samples; the states in all (Σ lengths, saturating).
    fn spans(&self, n: usize) -> Result<usize, ParameterError> {
        let mut rows = 0usize;
        for (j, (&f, &l)) in self.first.iter().zip(self.lengths).enumerate() {
            if f < 0 || f as u64 >= n as u64 {
                return Err(refuse(
                    format!("first[{j}]"),
                    Input::Int(f.into()),
                    format!("a sample index in [0, {n})"),
                ));
            }
            if l < 1 || (f as u64).saturating_add(l as u64) > n as u64 {
                return Err(refuse(
                    format!("lengths[{j}]"),
                    Input::Int(l.into()),
                    format!(
                        "a whole number in [1, {}] (the segment must end within the {n} samples)",
                        n as i64 - f
                    ),
                ));
            }
            rows = rows.saturating_add(l as usize);
        }
        Ok(rows)
    }
}

impl CheckedSegments<'_> {
    /// The states in the answer: Σ lengths.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// RK4 steps in all (Σ lengths × substeps): the work, for progress.
    pub fn work(&self) -> u64 {
        (self.rows as u64).saturating_mul(self.segments.substeps as u64)
    }

    /// The states at every segment's samples, segment after segment, into `out` (`6 ·
    /// rows()` values, row-major `(rows(), 6)`; a segment's first row is its start). Each
    /// sample interval `[t0, t1)` takes `substeps` RK4 steps of `(t1 − t0) / substeps` with
    /// the input held and no disturbance. Allocates nothing. `control` is asked to stop every
    /// 64 segments ([`Error::Interrupted`], its `step` the RK4 steps done) and told the steps
    /// done segment by segment. A buffer of another length is refused as `out`.
    pub fn simulate_into(
        &self,
        plant: &Plant<f64>,
        out: &mut [f64],
        control: &RunControl,
    ) -> Result<(), Error> {
        if out.len() != 6usize.saturating_mul(self.rows) {
            return Err(Error::InvalidParameter {
                field: "out",
                value: out.len() as f64,
                expected: Expected::Within("a buffer of 6 values per state, 6 x rows()"),
            });
        }
        let s = &self.segments;
        let substeps = s.substeps.max(1) as usize;
        let zero = Vector3::zeros();
        let mut rows = out.chunks_exact_mut(6);
        let mut done = 0u64;
        let segments = s
            .first
            .iter()
            .zip(s.lengths)
            .zip(s.starts.values.chunks_exact(6));
        for (j, ((&f, &l), start)) in segments.enumerate() {
            let (f, l) = (f as usize, l as usize);
            let mut x = State::from_column_slice(start);
            let mut put = |x: &State<f64>| {
                if let Some(row) = rows.next() {
                    row.copy_from_slice(x.as_slice());
                }
            };
            put(&x);
            let span = s.times.get(f..f + l).unwrap_or_default();
            let held = s
                .inputs
                .values
                .get(3 * f..3 * (f + l - 1))
                .unwrap_or_default();
            for (w, u) in span.windows(2).zip(held.chunks_exact(3)) {
                let (t0, t1) = (w.first().copied(), w.get(1).copied());
                let (t0, t1) = (t0.unwrap_or(0.0), t1.unwrap_or(0.0));
                let u = Vector3::from_column_slice(u);
                let h = (t1 - t0) / substeps as f64;
                for k in 0..substeps {
                    x = plant.rk4_step(t0 + h * k as f64, &x, &Heading::of(&x), &u, h, |_, _| zero);
                }
                put(&x);
            }
            let work = (l as u64).saturating_mul(substeps as u64);
            done = done.saturating_add(work);
            control.add_steps(work);
            if j % 64 == 63 && control.stopped() {
                return Err(Error::Interrupted {
                    step: done,
                    time: span.first().copied().unwrap_or(0.0),
                });
            }
        }
        Ok(())
    }
}
