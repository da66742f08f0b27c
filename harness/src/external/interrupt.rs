//! Whether the harness was asked to stop (Ctrl-C, SIGTERM, SIGHUP): a signal is sent to the
//! whole process, so the request is the process's, one flag for every run in it. A wait for
//! a planner (its answer, or room in its stdin) looks at it between slices of
//! [`SLICE`] and gives up at once when it is set, instead of holding a stopping sweep for
//! the planner's whole `timeout_s`; the run is then interrupted, not failed, and a resume
//! runs it again.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// How long a wait for a planner runs before it looks at the request again.
pub const SLICE: Duration = Duration::from_millis(50);

/// Asks every wait for a planner in this process to give up (the signal handler's).
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
