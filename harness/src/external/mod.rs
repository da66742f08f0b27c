//! External planners: any program, in any language, evaluated like the built-in methods over
//! a small protocol of JSON lines on its stdin and stdout (`docs/PROTOCOL.md`).
//!
//! A scenario declares a planner in `[external.NAME]` (`spec`) and names it `ext:NAME` in
//! `[sweep] methods`; each run starts the program, sends `hello` (robot, task, obstacles,
//! timing, tunables, seed) and drives it in lockstep (`session`): a `state` every servo tick
//! answered by a `command`, or one `trajectory` the harness plays through the drive (`plan`).
//! The messages are `protocol`; the process, its deadlines and its stderr are `process`. A
//! planner can also live in the harness's own process (`in_process`: the Python package's
//! `planner=`), given the same messages as values; `channel` is either. A
//! planner's fault is a failed run with a message that names it; nothing else is lost.
//!
//! This wing sits below `run` (which calls it from the closed loop) and `scenario` (which
//! resolves `[external.NAME]` with `spec`). Does not: call either, simulate, or compute
//! metrics (the closed loop hands it the run's metrics for `end`).

pub mod channel;
mod descendants;
pub mod in_process;
pub mod interrupt;
pub mod plan;
pub mod process;
pub mod protocol;
pub mod session;
pub mod spec;

pub use in_process::InProcessPlanner;
pub use session::{ExternalMethod, Launch};
pub use spec::{ExternalSection, ExternalSpec};
