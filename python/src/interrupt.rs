//! Rust work with the GIL released and Ctrl-C still heard: the work runs on a scoped worker
//! thread; the calling thread waits for it with the GIL released and, every 50 ms, takes the
//! GIL to run Python's signal handlers. On `KeyboardInterrupt` it sets `stop` (which the run or
//! the sweep looks at), waits for the work to wind down, and raises.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread lets Python look at its signals.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// `work()` on a worker thread, the GIL released; Ctrl-C sets `stop` and raises
/// `KeyboardInterrupt` once the work has returned.
///
/// # Errors
/// `KeyboardInterrupt` (or whatever a signal handler raised).
pub fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        s.spawn(move || {
            // The worker holds a Python thread state for the whole work and releases the GIL
            // at once: an in-process planner's every call then takes the GIL back on that
            // state instead of making and freeing one per call (a tick's largest cost).
            let done = Python::attach(|py| py.detach(work));
            // The receiver is gone only when the caller has already raised.
            let _ = tx.send(done);
        });
        let mut rx = rx;
        loop {
            let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
            rx = back;
            match got {
                Ok(v) => return Ok(v),
                // The worker panicked: the scope re-raises its panic when it ends.
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "the harness stopped on an internal error",
                    ));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        stop.store(true, Ordering::SeqCst);
                        let _ = py.detach(move || rx.recv());
                        return Err(e);
                    }
                }
            }
        }
    })
}
