//! Work run with the GIL released: short work directly, long work on a worker thread while
//! this one runs Python's signal handlers (Ctrl-C) and reports progress; a panic (a bug) becomes
//! a `SimulationError`.

use std::format;
use std::string::{String, ToString};

use pyo3::prelude::*;

use super::errors;
use crate::scenario::RunControl;

/// A panic (a bug) as `SimulationError`, not pyo3's `PanicException`.
fn panicked(py: Python<'_>, payload: std::boxed::Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    errors::simulation(
        py,
        format!("internal error in omnismc (please report it): {what}"),
    )
}

/// Runs `f` with the GIL released (for short work: it cannot be interrupted).
pub fn detached<R: Send>(py: Python<'_>, f: impl FnOnce() -> R + Send) -> PyResult<R> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|payload| panicked(py, payload))
}

/// What no run should ever say: work handed to a thread that came back without it.
const LOST: &str = "internal error in omnismc (please report it): the work was lost";

/// Work below this many steps runs without a watcher: it ends before a Ctrl-C would be felt
/// (its time on a paper run: docs/benchmarks.md, "One closed loop").
const SHORT_RUN: u64 = 100_000;
/// How often the watcher wakes to run Python's signal handlers and report progress.
const WATCH: std::time::Duration = std::time::Duration::from_millis(20);

/// Runs `f` on a worker thread with the GIL released while this thread watches: every 20 ms it
/// runs Python's signal handlers (Ctrl-C, alarms) and calls `progress(steps_done, total)`.
/// An exception from either stops `f` through its [`RunControl`] (at the run's next check,
/// every [`CHECK_EVERY`](crate::CHECK_EVERY) steps) and is raised. Short work runs directly.
pub fn interruptible<R: Send>(
    py: Python<'_>,
    total_steps: u64,
    progress: Option<&Bound<'_, PyAny>>,
    f: impl FnOnce(&RunControl) -> R + Send,
) -> PyResult<R> {
    let control = RunControl::default();
    if total_steps < SHORT_RUN && progress.is_none() {
        return detached(py, || f(&control));
    }
    // The work goes to the worker through this slot, so that it comes back if no thread can be
    // had (a thread or memory limit): it then runs here, not interruptible.
    let job = std::sync::Mutex::new(Some(f));
    let take = || job.lock().ok().and_then(|mut j| j.take());
    std::thread::scope(|scope| {
        let (done, finished) = std::sync::mpsc::channel::<()>();
        // A receiver is not `Sync`; the watcher lends it to its GIL-free waits.
        let finished = std::sync::Mutex::new(finished);
        let control = &control;
        let spawned = std::thread::Builder::new().spawn_scoped(scope, move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                take().map(|f| f(control))
            }));
            let _ = done.send(());
            out
        });
        let Ok(worker) = spawned else {
            return match take() {
                Some(f) => detached(py, || f(control)),
                None => Err(errors::simulation(py, LOST.into())),
            };
        };
        let watch = || -> PyResult<()> {
            loop {
                let timed_out = py.detach(|| {
                    finished.lock().is_ok_and(|r| {
                        matches!(
                            r.recv_timeout(WATCH),
                            Err(std::sync::mpsc::RecvTimeoutError::Timeout)
                        )
                    })
                });
                if !timed_out {
                    return Ok(());
                }
                py.check_signals()?;
                if let Some(p) = progress {
                    p.call1((control.steps_done().min(total_steps), total_steps))?;
                }
            }
        };
        let watched = watch();
        if watched.is_err() {
            control.stop();
        }
        let out = py.detach(|| worker.join());
        watched?;
        match out {
            Ok(Ok(Some(r))) => Ok(r),
            Ok(Ok(None)) => Err(errors::simulation(py, LOST.into())),
            Ok(Err(payload)) | Err(payload) => Err(panicked(py, payload)),
        }
    })
}
