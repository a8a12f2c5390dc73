//! A trace written in place, into room allocated before the run: the caller's buffers
//! ([`ValidScenario::run_into`](super::ValidScenario::run_into), e.g. numpy arrays, or
//! buffers reused from run to run) or a zeroed [`Trace`](super::Trace). The pages of a long
//! one are touched on a helper thread ahead of the writer, so that their first-touch faults
//! (slow in a VM: docs/benchmarks.md, "One closed loop") leave the run's thread. Below the
//! runs: [`ValidScenario::run_into`](super::ValidScenario::run_into) writes through it.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver};
use std::sync::Mutex;

use super::trace::{Rows, COLUMNS, TRACE_FIELDS};
use crate::error::{Error, Expected};
use crate::metrics::Metrics;
use crate::sim::{Recorder, Sample};

/// Traces of at least this many bytes have their pages touched on a helper thread.
pub(super) const PREFAULT_BYTES: u64 = 1 << 20;

/// About how many bytes of rows the helper hands the writer at a time: small, so that the
/// writer waits only for the first (the helper's start and 64 page faults).
const CHUNK_BYTES: usize = 256 << 10;

/// How many chunks the helper may touch ahead of the writer (4 MB): an interrupted run has
/// not mapped much more than it wrote.
const LEAD_CHUNKS: usize = 16;

/// What a run recorded into buffers gives back
/// ([`ValidScenario::run_into`](super::ValidScenario::run_into)).
#[derive(Clone, Debug, PartialEq)]
pub struct Recorded {
    /// Metrics over every step run.
    pub metrics: Metrics,
    /// The trace rows written: the first `rows` of each buffer (a run that stops early writes
    /// fewer than [`ValidScenario::trace_rows`](super::ValidScenario::trace_rows); the rest of
    /// the buffers is left as it was, but for a value per page).
    pub rows: usize,
    /// Why the run stopped early, if it did.
    pub error: Option<Error>,
}

/// The first `rows` rows of each of `buffers` (one per field of [`TRACE_FIELDS`], in that
/// order, an adaptation state of `width` values a row), or the error naming the first too short
/// ([`Expected::TraceRoom`]).
pub(super) fn room(
    buffers: [&mut [f64]; COLUMNS],
    rows: usize,
    width: usize,
) -> Result<Rows<'_>, Error> {
    let mut columns: [(&mut [f64], usize); COLUMNS] = Default::default();
    for ((slot, (name, m)), buffer) in columns.iter_mut().zip(TRACE_FIELDS).zip(buffers) {
        let m = m.unwrap_or(width);
        let len = buffer.len();
        let Some(room) = buffer.get_mut(..rows.saturating_mul(m)) else {
            return Err(Error::InvalidParameter {
                field: name,
                value: len as f64,
                expected: Expected::TraceRoom,
            });
        };
        *slot = (room, m);
    }
    Ok(Rows::new(columns))
}

/// Runs `run` with a writer of trace rows into `rows`; returns its result and the rows
/// written. A long trace ([`PREFAULT_BYTES`]) is handed to the writer chunk by chunk by a
/// helper thread that first touches each chunk's pages, at most [`LEAD_CHUNKS`] ahead.
pub(super) fn write_rows<R>(
    rows: Rows<'_>,
    run: impl FnOnce(&mut RowWriter<'_>) -> R,
) -> (R, usize) {
    write_rows_counted(rows, &AtomicUsize::new(0), run)
}

/// [`write_rows`], counting in `touched` the chunks whose pages the helper has touched (the
/// bound on its lead is tested through it).
fn write_rows_counted<R>(
    rows: Rows<'_>,
    touched: &AtomicUsize,
    run: impl FnOnce(&mut RowWriter<'_>) -> R,
) -> (R, usize) {
    if (rows.bytes() as u64) < PREFAULT_BYTES {
        let mut writer = RowWriter::new(rows, None);
        let out = run(&mut writer);
        return (out, writer.written);
    }
    let per_chunk = (CHUNK_BYTES / rows.row_bytes().max(1)).max(1);
    // The rows go to the helper through this slot, so that they come back if no thread can be
    // had (a thread or memory limit): the writer then takes the page faults itself.
    let slot = Mutex::new(Some(rows));
    let take = || slot.lock().ok().and_then(|mut s| s.take());
    std::thread::scope(|scope| {
        let (tx, rx) = sync_channel(LEAD_CHUNKS);
        let helper = std::thread::Builder::new().spawn_scoped(scope, move || {
            let Some(mut rest) = take() else {
                return;
            };
            while !rest.is_empty() {
                let mut chunk = rest.split_front(per_chunk);
                chunk.touch();
                touched.fetch_add(1, Ordering::Relaxed);
                if tx.send(chunk).is_err() {
                    return; // the run has ended
                }
            }
        });
        let mut writer = match helper {
            Ok(_) => RowWriter::new(Rows::default(), Some(rx)),
            Err(_) => RowWriter::new(take().unwrap_or_default(), None),
        };
        let out = run(&mut writer);
        (out, writer.written)
    })
}

/// Writes trace rows one after the other into its rows, then into those it receives.
pub(super) struct RowWriter<'a> {
    current: Rows<'a>,
    row: usize,
    written: usize,
    more: Option<Receiver<Rows<'a>>>,
}

impl<'a> RowWriter<'a> {
    fn new(current: Rows<'a>, more: Option<Receiver<Rows<'a>>>) -> Self {
        Self {
            current,
            row: 0,
            written: 0,
            more,
        }
    }

    /// Writes `s` as the next row; past the last row it writes nothing.
    #[inline]
    fn push(&mut self, s: &Sample<'_, f64>) {
        while !self.current.write(self.row, s) {
            if !self.next_chunk() {
                return;
            }
        }
        self.row += 1;
        self.written += 1;
    }

    /// Takes the next chunk from the helper (waiting for it); `false` when there is none.
    #[cold]
    #[inline(never)]
    fn next_chunk(&mut self) -> bool {
        match self.more.as_ref().and_then(|rx| rx.recv().ok()) {
            Some(chunk) => {
                self.current = chunk;
                self.row = 0;
                true
            }
            None => false,
        }
    }
}

/// The writer records the rows it is given, one after the other.
impl Recorder<f64> for &mut RowWriter<'_> {
    #[inline(always)]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.push(sample);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Diagnostics;
    use crate::plant::State;
    use crate::trajectory::Reference;
    use nalgebra::Vector3;
    use std::vec::Vec;

    /// The rows of `rows` whose values are untouched (NaN) from row `from` on: the helper
    /// wrote a zero into every page it touched.
    fn first_touched_after(columns: &[Vec<f64>], widths: &[usize], from: usize) -> Option<usize> {
        columns
            .iter()
            .zip(widths)
            .filter(|(_, &m)| m > 0)
            .filter_map(|(c, &m)| {
                c.iter()
                    .enumerate()
                    .skip(from * m)
                    .rev()
                    .find(|(_, v)| **v == 0.0)
                    .map(|(i, _)| i / m)
            })
            .max()
    }

    /// The page-touching helper runs at most `LEAD_CHUNKS` chunks (and the one it is handing
    /// over) ahead of the rows the writer has taken, however fast it is: a run stopped early
    /// has mapped little more than it wrote. The writer waits until the helper has reached that
    /// lead, so that the bound is met at its tightest on any host, loaded or idle.
    #[test]
    fn the_helper_touches_at_most_its_lead_ahead_of_the_writer() {
        let widths: Vec<usize> = TRACE_FIELDS.iter().map(|(_, m)| m.unwrap_or(0)).collect();
        let row_bytes: usize = widths.iter().map(|m| m * 8).sum();
        let per_chunk = (CHUNK_BYTES / row_bytes).max(1);
        let total_chunks = 3 * LEAD_CHUNKS + 8;
        let rows = total_chunks * per_chunk;
        let mut columns: Vec<Vec<f64>> = widths
            .iter()
            .map(|m| std::vec![f64::NAN; rows * m])
            .collect();
        let used_chunks = 3; // the writer takes 3 chunks, then stops (as an interrupted run)
        let written_rows = (used_chunks - 1) * per_chunk + 1;
        let touched = AtomicUsize::new(0);
        let lead = LEAD_CHUNKS + 1;
        let (reached, written) = {
            let mut it = columns.iter_mut().zip(&widths);
            let cols: [(&mut [f64], usize); COLUMNS] = core::array::from_fn(|_| {
                let (c, m) = it.next().expect("a column per field");
                (c.as_mut_slice(), *m)
            });
            write_rows_counted(Rows::new(cols), &touched, |writer| {
                let state = State::from([0.5; 6]);
                let reference = Reference::at_rest(Vector3::new(0.25, 0.25, 0.25));
                let diagnostics = Diagnostics::default();
                for step in 0..written_rows as u64 {
                    writer.push(&Sample {
                        step,
                        t: 1.0 + step as f64,
                        state: &state,
                        measured: &state,
                        reference: &reference,
                        diagnostics: &diagnostics,
                        adaptation: &[],
                        control_sample: true,
                    });
                }
                // Wait (without a clock) for the helper to run as far ahead as it may: it then
                // blocks, the channel full. A minute is only a guard against a hang.
                let start = std::time::Instant::now();
                while touched.load(Ordering::Relaxed) < used_chunks + lead
                    && start.elapsed() < std::time::Duration::from_secs(60)
                {
                    std::thread::yield_now();
                }
                touched.load(Ordering::Relaxed)
            })
        };
        assert_eq!(written, written_rows);
        assert_eq!(
            reached,
            used_chunks + lead,
            "the helper never reached its lead"
        );
        let after = touched.load(Ordering::Relaxed);
        assert!(
            after <= used_chunks + lead,
            "the helper touched {after} chunks, {used_chunks} taken by the writer"
        );
        // And in memory: no page beyond the lead was touched, nor any row left unwritten.
        let last = first_touched_after(&columns, &widths, written_rows).unwrap_or(0);
        assert!(
            last < (used_chunks + lead) * per_chunk,
            "row {last} touched, {written_rows} written, {per_chunk} a chunk"
        );
        assert!(columns[0][written_rows..]
            .iter()
            .all(|v| v.is_nan() || *v == 0.0));
        assert_eq!(columns[0][written_rows - 1], written_rows as f64);
    }
}
