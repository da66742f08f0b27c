//! A planner that lives in the harness's own process (a Python object handed to the `cpharness`
//! package, a Rust closure in a test): given the protocol's messages as values, with no child
//! process and no JSON text, and answering with the protocol's messages. Everything else is the
//! external planner's: the same `hello`, `state` and `end`, the same checks of every answer, the
//! same failed row naming the planner when it faults.
//!
//! What it cannot have that a process has: a deadline that cuts a call off (a call into the
//! caller's code cannot be interrupted; an answer later than `timeout_s` fails the run once it
//! comes, and Ctrl-C still ends the run between ticks), a stderr tail and an exit status.
//! Does not: decide what is asked or check the answers (`super::session`).

use super::protocol::{FromPlanner, ToPlanner};

/// A planner in the harness's process, answering the protocol's messages in order.
pub trait InProcessPlanner: Send + std::fmt::Debug {
    /// Who it is, in messages (`` in-process planner `Zero` (a Python object) ``).
    fn describe(&self) -> String;

    /// Answers one message: `hello` with `ready` (and, in plan mode, the `trajectory` after
    /// it), `state` with a `command`, `end` with nothing. An `error` message or an `Err` is the
    /// planner's fault, reported as `Err`'s one line (`raised ValueError: ...`).
    ///
    /// # Errors
    /// The planner failed to answer; the text says how, in one line.
    fn answer(&mut self, message: &ToPlanner<'_>) -> Result<Vec<FromPlanner>, String>;
}
