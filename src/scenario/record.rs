//! What a run records and how a caller stops it: the run's recorder (metrics and trace), the
//! run control.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::trace::Trace;
use crate::metrics::MetricsRecorder;
use crate::sim::{Recorder, Sample, CHECK_EVERY};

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
