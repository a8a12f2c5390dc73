//! What a run records and how a caller stops it: the trace, the recorder, the run control.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::vec::Vec;

use super::buffers::{row, Rows, Width};
use crate::error::Error;
use crate::metrics::MetricsRecorder;
use crate::sim::{Recorder, Sample, CHECK_EVERY};

/// The most rows a recorded trace may have (about 3 GB at 37 `f64` a row).
pub const MAX_TRACE_ROWS: u64 = 10_000_000;

/// What a caller sees of runs under way and how it stops them: shared between threads (the
/// Python binding's Ctrl-C watcher sets `stop`; runs add their steps to `steps`).
#[derive(Debug)]
pub struct RunControl {
    stop: AtomicBool,
    steps: AtomicU64,
    check_every: u64,
}

impl Default for RunControl {
    fn default() -> Self {
        Self {
            stop: AtomicBool::new(false),
            steps: AtomicU64::new(0),
            check_every: CHECK_EVERY,
        }
    }
}

impl RunControl {
    /// A control its runs read at every step: for runs whose callbacks may ask to stop (a
    /// user's Python code), so that nothing runs past the request.
    pub fn every_step() -> Self {
        Self {
            check_every: 1,
            ..Self::default()
        }
    }

    /// Asks every run using this control to stop ([`Error::Interrupted`]) within
    /// [`CHECK_EVERY`] steps.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether [`RunControl::stop`] was called.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Integration steps done so far by the runs using this control (counted in blocks of
    /// [`CHECK_EVERY`]).
    pub fn steps_done(&self) -> u64 {
        self.steps.load(Ordering::Relaxed)
    }

    /// Counts `n` more steps done.
    pub fn add_steps(&self, n: u64) {
        self.steps.fetch_add(n, Ordering::Relaxed);
    }
}

/// A recorded run, row-major: row `k` of a field with `m` columns is `[k·m, (k+1)·m)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time, s (N).
    pub t: Vec<f64>,
    /// True state `[x, y, φ, ẋ, ẏ, φ̇]` (N × 6).
    pub state: Vec<f64>,
    /// Reference `β_d` (N × 3).
    pub reference: Vec<f64>,
    /// The pose the controller measured at its latest sample (N × 3; the true pose without
    /// noise).
    pub measured: Vec<f64>,
    /// True tracking error `β − β_d` (N × 3).
    pub error: Vec<f64>,
    /// Input in force (N × 3).
    pub control: Vec<f64>,
    /// Sliding variable at the latest control sample (N × 3).
    pub sliding: Vec<f64>,
    /// Model estimate `[f1, f2, f3]` (N × 3).
    pub estimate: Vec<f64>,
    /// The controller's adaptation state (N × its length; for ASMC-RBF the weights W, V, Z
    /// one after the other, 5 each; nothing for SMC).
    pub adaptation: Vec<f64>,
}

/// The trace's fields in order (that of [`Trace::into_columns`]), each with its values per row
/// (`None`: the controller's adaptation state, [`ValidScenario::adaptation_shape`]).
///
/// [`ValidScenario::adaptation_shape`]: super::ValidScenario::adaptation_shape
pub const TRACE_FIELDS: [(&str, Option<usize>); COLUMNS] = [
    ("t", Some(1)),
    ("state", Some(6)),
    ("reference", Some(3)),
    ("measured", Some(3)),
    ("error", Some(3)),
    ("control", Some(3)),
    ("sliding", Some(3)),
    ("estimate", Some(3)),
    ("adaptation", None),
];

/// The number of trace columns (fields).
pub(super) const COLUMNS: usize = 9;

impl Trace {
    /// Every field with its values per row (`width`: the adaptation state's), in the order of
    /// [`TRACE_FIELDS`].
    fn columns(&mut self, width: usize) -> [(&mut Vec<f64>, usize); COLUMNS] {
        let mut widths = TRACE_FIELDS.iter().map(|(_, m)| m.unwrap_or(width));
        [
            &mut self.t,
            &mut self.state,
            &mut self.reference,
            &mut self.measured,
            &mut self.error,
            &mut self.control,
            &mut self.sliding,
            &mut self.estimate,
            &mut self.adaptation,
        ]
        .map(|v| (v, widths.next().unwrap_or(width)))
    }

    /// The fields' values, in the order of [`TRACE_FIELDS`].
    pub fn into_columns(mut self) -> [Vec<f64>; COLUMNS] {
        self.columns(0).map(|(v, _)| core::mem::take(v))
    }

    /// Bytes of `n` rows with an adaptation state of `width` values.
    pub(super) fn bytes(n: u64, width: usize) -> u64 {
        n.saturating_mul(22u64.saturating_add(width as u64))
            .saturating_mul(8)
    }

    /// The error for `n` rows that cannot be allocated: their whole size.
    fn out_of_memory(n: usize, width: usize) -> Error {
        Error::OutOfMemory {
            bytes: Self::bytes(n as u64, width),
        }
    }

    /// Room for `n` rows, or [`Error::OutOfMemory`] with the whole size (never an abort).
    pub(super) fn try_with_capacity(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        for (v, m) in t.columns(width) {
            v.try_reserve_exact(n.saturating_mul(m))
                .map_err(|_| Self::out_of_memory(n, width))?;
        }
        Ok(t)
    }

    /// `n` rows of zeros whose pages the system maps only when first written (calloc: no page
    /// is touched here), or [`Error::OutOfMemory`].
    pub(super) fn try_zeroed(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        for (v, m) in t.columns(width) {
            *v = bytemuck::allocation::try_zeroed_vec::<f64>(n.saturating_mul(m))
                .map_err(|()| Self::out_of_memory(n, width))?;
        }
        Ok(t)
    }

    /// Every row, for writing in place.
    pub(super) fn rows_mut(&mut self, width: usize) -> Rows<'_> {
        Rows::new(self.columns(width).map(|(v, m)| (v.as_mut_slice(), m)))
    }

    /// Keeps the first `n` rows.
    pub(super) fn truncate(&mut self, n: usize, width: usize) {
        for (v, m) in self.columns(width) {
            v.truncate(n * m);
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn push(&mut self, s: &Sample<'_, f64>) {
        let width = s.adaptation.len();
        row(s, |values| {
            for ((v, _), x) in self.columns(width).into_iter().zip(values) {
                match Width::of(x) {
                    Width::One(&[a]) => v.push(a),
                    Width::Three(x) => v.extend(*x),
                    Width::Six(x) => v.extend(*x),
                    Width::Any(x) => v.extend_from_slice(x),
                }
            }
        });
    }
}

pub(super) struct RunRecorder<'a> {
    pub(super) metrics: MetricsRecorder,
    pub(super) trace: Trace,
    pub(super) every: u64,
    pub(super) to_record: u64,
    pub(super) last: u64,
    pub(super) control: &'a RunControl,
}

impl Recorder<f64> for RunRecorder<'_> {
    #[inline]
    fn should_stop(&mut self) -> bool {
        self.control.add_steps(self.control.check_every);
        self.control.stopped()
    }

    #[inline]
    fn check_interval(&self) -> u64 {
        self.control.check_every
    }

    #[inline]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.metrics.record(sample);
        if self.due(sample.step) {
            self.trace.push(sample);
        }
    }
}

impl RunRecorder<'_> {
    /// Whether step `step` goes into the trace (every `every`-th step from 0, and the last).
    /// Steps must arrive in order from 0: a countdown instead of a division per step.
    #[inline]
    pub(super) fn due(&mut self, step: u64) -> bool {
        if self.every == 0 {
            return false;
        }
        let due = self.to_record == 0 || step == self.last;
        self.to_record = if self.to_record == 0 {
            self.every.saturating_sub(1)
        } else {
            self.to_record.saturating_sub(1)
        };
        due
    }

    /// Appends one row to the trace (room was reserved for every row).
    #[inline]
    pub(super) fn push(&mut self, sample: &Sample<'_, f64>) {
        self.trace.push(sample);
    }
}
