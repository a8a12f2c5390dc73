//! What a run records and how a caller stops it: the run's recorder (metrics and trace), the
//! run control.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::trace::Trace;
use crate::metrics::MetricsRecorder;
use crate::sim::{Decimate, Recorder, Sample, CHECK_EVERY};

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

    /// Asks every run using this control to stop ([`Error::Interrupted`](crate::Error::Interrupted)) within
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

/// The recorder of a run: the metrics of every step and, with a trace, its rows (every
/// `record_every`-th step and the last, as [`Decimate`] keeps them) into `W`, a [`Trace`] or a
/// writer of rows in place; the [`RunControl`] asked whether to stop.
pub(super) struct RunRecorder<'a, W = Trace> {
    pub(super) metrics: MetricsRecorder,
    /// The trace's rows (`None`: metrics only).
    rows: Option<Decimate<W>>,
    control: &'a RunControl,
}

impl<'a, W> RunRecorder<'a, W> {
    pub(super) fn new(
        metrics: MetricsRecorder,
        rows: Option<Decimate<W>>,
        control: &'a RunControl,
    ) -> Self {
        Self {
            metrics,
            rows,
            control,
        }
    }

    /// Whether step `step` goes into the trace ([`Decimate::keeps`]: asked once per step, in
    /// order from 0), for a caller that makes the row's sample only then and
    /// [`push`](RunRecorder::push)es it.
    #[inline]
    pub(super) fn due(&mut self, step: u64) -> bool {
        self.rows.as_mut().is_some_and(|rows| rows.keeps(step))
    }

    /// Whether the run is traced.
    pub(super) fn traces(&self) -> bool {
        self.rows.is_some()
    }

    /// Where the trace's rows went (`None`: metrics only).
    pub(super) fn into_rows(self) -> Option<W> {
        self.rows.map(|rows| rows.inner)
    }
}

impl<W: Recorder<f64>> RunRecorder<'_, W> {
    /// Appends one row to the trace (of a step [`due`](RunRecorder::due)).
    #[inline]
    pub(super) fn push(&mut self, sample: &Sample<'_, f64>) {
        if let Some(rows) = &mut self.rows {
            rows.inner.record(sample);
        }
    }
}

impl<W: Recorder<f64>> Recorder<f64> for RunRecorder<'_, W> {
    #[inline]
    fn should_stop(&mut self) -> bool {
        self.control.add_steps(self.control.check_every);
        self.control.stopped()
    }

    #[inline]
    fn check_interval(&self) -> u64 {
        self.control.check_every
    }

    #[inline(always)]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.metrics.record(sample);
        if let Some(rows) = &mut self.rows {
            rows.record(sample);
        }
    }
}
