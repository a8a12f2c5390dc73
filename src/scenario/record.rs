//! What a run records and how a caller stops it: the trace, the recorder, the run control.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::vec::Vec;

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

/// The number of trace columns (fields), in the order of [`Trace::columns`].
const COLUMNS: usize = 9;

impl Trace {
    /// Every field with its values per row (`width`: the adaptation state's), in one order:
    /// t, state, reference, measured, error, control, sliding, estimate, adaptation.
    fn columns(&mut self, width: usize) -> [(&mut Vec<f64>, usize); COLUMNS] {
        [
            (&mut self.t, 1),
            (&mut self.state, 6),
            (&mut self.reference, 3),
            (&mut self.measured, 3),
            (&mut self.error, 3),
            (&mut self.control, 3),
            (&mut self.sliding, 3),
            (&mut self.estimate, 3),
            (&mut self.adaptation, width),
        ]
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
    fn try_zeroed(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        for (v, m) in t.columns(width) {
            *v = bytemuck::allocation::try_zeroed_vec::<f64>(n.saturating_mul(m))
                .map_err(|()| Self::out_of_memory(n, width))?;
        }
        Ok(t)
    }

    /// The rows in chunks of `rows` rows each, every column's slice of them.
    fn chunks(&mut self, rows: usize, width: usize) -> Vec<Rows<'_>> {
        let r = rows.max(1);
        let mut columns = self
            .columns(width)
            .map(|(v, m)| (v.chunks_mut((r * m).max(1)), m));
        let mut out = Vec::new();
        loop {
            let mut chunk: [(&mut [f64], usize); COLUMNS] = Default::default();
            for ((slot, m), (it, width)) in chunk.iter_mut().zip(columns.iter_mut()) {
                // A column of width 0 (no adaptation state) has no chunks: an empty slice.
                *slot = if *width == 0 {
                    &mut []
                } else {
                    match it.next() {
                        Some(c) => c,
                        None => return out,
                    }
                };
                *m = *width;
            }
            out.push(Rows(chunk));
        }
    }

    /// Keeps the first `n` rows.
    fn truncate(&mut self, n: usize, width: usize) {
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
                v.extend_from_slice(x);
            }
        });
    }
}

/// Calls `f` with the values of one trace row of `s`, column by column (see
/// [`Trace::columns`]).
fn row<R>(s: &Sample<'_, f64>, f: impl FnOnce([&[f64]; COLUMNS]) -> R) -> R {
    let d = &s.diagnostics;
    let e = s.error();
    f([
        core::slice::from_ref(&s.t),
        s.state.as_slice(),
        s.reference.position.as_slice(),
        s.measured.fixed_rows::<3>(0).as_slice(),
        e.as_slice(),
        d.u.as_slice(),
        d.sliding.as_slice(),
        d.estimate.as_slice(),
        s.adaptation,
    ])
}

/// A chunk of a trace's rows: every column's slice of them, with its values per row.
struct Rows<'a>([(&'a mut [f64], usize); COLUMNS]);

impl Rows<'_> {
    /// Writes `s` as row `r` of this chunk; `false` when the chunk has no row `r`.
    fn write(&mut self, r: usize, s: &Sample<'_, f64>) -> bool {
        if self.0.first().is_none_or(|(t, _)| t.len() <= r) {
            return false;
        }
        row(s, |values| {
            for ((dst, m), x) in self.0.iter_mut().zip(values) {
                if let Some(d) = dst.get_mut(r * *m..(r + 1) * *m) {
                    d.copy_from_slice(x);
                }
            }
        });
        true
    }

    /// Writes a zero in every page of the chunk: the page faults happen here, on the thread
    /// that calls this.
    fn touch(&mut self) {
        const PAGE: usize = 512; // f64 in a 4 KiB page
        for (v, _) in self.0.iter_mut() {
            for x in v.iter_mut().step_by(PAGE) {
                *x = 0.0;
            }
        }
    }
}

/// Traces of at least this many bytes are prefaulted on a helper thread ([`prefaulted`]).
pub(super) const PREFAULT_BYTES: u64 = 4 << 20;

/// Runs `run` with a trace of `rows` rows (`width` adaptation values a row) whose pages a
/// helper thread touches ahead of the writer, chunk by chunk, so that the first-touch page
/// faults of a long trace (several µs each in a VM) are taken on another core while the run
/// steps. `run` gets the recorder; the trace comes back cut to the rows written.
pub(super) fn prefaulted<'c, R>(
    rows: usize,
    width: usize,
    recorder: RunRecorder<'c>,
    run: impl FnOnce(&mut RunRecorder<'c>, &mut dyn FnMut(&Sample<'_, f64>)) -> R,
) -> Result<(R, RunRecorder<'c>), Error> {
    let mut trace = Trace::try_zeroed(rows, width)?;
    let mut recorder = recorder;
    let mut written = 0usize;
    let out = std::thread::scope(|scope| {
        // 16 chunks: the writer faults in the first only.
        let chunks = trace.chunks(rows.div_ceil(16).max(1), width);
        let (tx, rx) = std::sync::mpsc::channel::<Rows<'_>>();
        scope.spawn(move || {
            for mut c in chunks {
                c.touch();
                if tx.send(c).is_err() {
                    return; // the run stopped early
                }
            }
        });
        let mut current: Option<Rows<'_>> = None;
        let mut row = 0usize;
        let mut push = |s: &Sample<'_, f64>| loop {
            if let Some(c) = current.as_mut() {
                if c.write(row, s) {
                    row += 1;
                    written += 1;
                    return;
                }
            }
            match rx.recv() {
                Ok(c) => {
                    current = Some(c);
                    row = 0;
                }
                Err(_) => return, // every row is written
            }
        };
        run(&mut recorder, &mut push)
    });
    trace.truncate(written, width);
    recorder.trace = trace;
    Ok((out, recorder))
}

/// The recorder of a prefaulted run: metrics into the run's recorder, trace rows to `push`.
pub(super) struct PrefaultedRecorder<'r, 'c, 'p> {
    pub(super) rec: &'r mut RunRecorder<'c>,
    pub(super) push: &'p mut dyn FnMut(&Sample<'_, f64>),
}

impl Recorder<f64> for PrefaultedRecorder<'_, '_, '_> {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.rec.metrics.record(sample);
        if self.rec.due(sample.step) {
            (self.push)(sample);
        }
    }

    #[inline]
    fn should_stop(&mut self) -> bool {
        self.rec.should_stop()
    }

    #[inline]
    fn check_interval(&self) -> u64 {
        self.rec.check_interval()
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
