//! How a session reaches its planner: a child process over JSON lines (`super::process`) or a
//! planner in the harness's own process (`super::in_process`), behind one send / receive /
//! fault interface so that the conversation (`super::session`) is the same for both. The
//! parsing of a process's answer lines, and every message about a malformed one, is here.
//! Does not: know what a message means or decide what to ask (`super::session`).

use std::collections::VecDeque;
use std::path::Path;
use std::sync::Mutex;
use std::time::Duration;

use super::in_process::InProcessPlanner;
use super::process::{Process, quote};
use super::protocol::{FromPlanner, ToPlanner};
use super::spec::ExternalSpec;

/// What a run tells its external planner besides the task.
#[derive(Clone, Copy, Debug)]
pub struct Launch<'a> {
    /// The planner.
    pub spec: &'a ExternalSpec,
    /// The URDF the harness loaded.
    pub urdf: &'a Path,
    /// The run's layout.
    pub layout: &'a str,
    /// The run's plant (`physics-impedance`, ...).
    pub plant: &'a str,
    /// The run's seed.
    pub seed: u64,
    /// Copy the planner's stderr to the harness's, line by line (`harness run`).
    pub echo_stderr: bool,
    /// A planner in this process that takes the place of `spec`'s command (the Python
    /// package's `planner=`); `spec` still gives its name, tick, tunables, params and mode.
    pub in_process: Option<&'a Mutex<dyn InProcessPlanner>>,
    /// The robot's collision geometry, which `state.proximity` measures (`None`: the capsule
    /// model's link capsules).
    pub geometry: Option<&'a robot::geometry::RobotGeometry>,
}

/// The planner's end of a run: a process, or an object in this process.
#[derive(Debug)]
pub enum Channel<'a> {
    /// A child process over JSON lines.
    Pipe(Box<Process>),
    /// A planner in this process; its answers wait in `answers` until received.
    InProcess {
        /// The planner (locked for each message).
        planner: &'a Mutex<dyn InProcessPlanner>,
        /// Answers given and not yet received.
        answers: VecDeque<FromPlanner>,
        /// Whether it faulted (nothing more is sent to it).
        faulted: bool,
        /// How long it took to answer the last message (a call cannot be cut off; a late
        /// answer is a fault once it comes, as a process's would be).
        took: Duration,
    },
}

fn fault(what: String) -> planner::Error {
    planner::Error::External { what }
}

impl<'a> Channel<'a> {
    /// Starts the planner of `launch`: its process, or the in-process planner it carries.
    ///
    /// # Errors
    /// The process cannot be started (one line naming the planner and its command).
    pub fn open(launch: &Launch<'a>) -> Result<Self, String> {
        match launch.in_process {
            Some(planner) => Ok(Channel::InProcess {
                planner,
                answers: VecDeque::new(),
                faulted: false,
                took: Duration::ZERO,
            }),
            None => Ok(Channel::Pipe(Box::new(Process::start(launch.spec, launch.echo_stderr)?))),
        }
    }

    /// Sends one message (an in-process planner answers it at once; its answers wait).
    ///
    /// # Errors
    /// The fault, worded by [`Channel::fault`].
    pub fn send(&mut self, message: &ToPlanner<'_>) -> Result<(), String> {
        match self {
            Channel::Pipe(p) => p.send(message),
            Channel::InProcess { planner, answers, took, .. } => {
                let asked = std::time::Instant::now();
                let answered = planner.lock().unwrap_or_else(|e| e.into_inner()).answer(message);
                *took = asked.elapsed();
                match answered {
                    Ok(a) => {
                        answers.extend(a);
                        Ok(())
                    }
                    Err(e) => Err(self.fault(&format!("{e} (answering `{}`)", message.kind()))),
                }
            }
        }
    }

    /// The planner's next message, parsed; an `error` message is its fault.
    ///
    /// # Errors
    /// No answer within `timeout` (a process), none given (in process), a line that is not a
    /// message of the protocol, or the planner's `error`.
    pub fn receive(&mut self, waiting_for: &str, timeout: Duration) -> planner::Result<FromPlanner> {
        let msg = match self {
            Channel::Pipe(p) => receive_line(p, waiting_for, timeout)?,
            Channel::InProcess { answers, took, .. } => {
                if *took > timeout {
                    let what = format!(
                        "took {:.3} s to answer `{waiting_for}`, more than its timeout of {} s (timeout_s; a call in this process cannot be cut off, so the run ends when it returns)",
                        took.as_secs_f64(),
                        timeout.as_secs_f64()
                    );
                    return Err(fault(self.fault(&what)));
                }
                match answers.pop_front() {
                    Some(m) => m,
                    None => return Err(fault(self.fault(&format!("gave no answer to `{waiting_for}`")))),
                }
            }
        };
        match msg {
            // Quoted (cut at 2000 characters, control characters escaped): a planner's 10 MB
            // message went whole into runs.csv, summary.json and the run file.
            FromPlanner::Error { message } => Err(fault(self.fault(&format!(
                "reported an error instead of answering `{waiting_for}`: {}",
                super::process::quote_long(&message)
            )))),
            msg => Ok(msg),
        }
    }

    /// `what` went wrong, as one line naming the planner (a process is killed and reaped first,
    /// and its stderr's last lines end the line).
    pub fn fault(&mut self, what: &str) -> String {
        match self {
            Channel::Pipe(p) => p.fault(what),
            Channel::InProcess { planner, faulted, .. } => {
                *faulted = true;
                let who = planner.lock().unwrap_or_else(|e| e.into_inner()).describe();
                format!("{who}: {what}")
            }
        }
    }

    /// Whether the planner can still be sent `end`.
    pub fn is_running(&self) -> bool {
        match self {
            Channel::Pipe(p) => p.is_running(),
            Channel::InProcess { faulted, .. } => !faulted,
        }
    }

    /// After `end`: how a process ended when not cleanly (an in-process planner has no exit).
    pub fn finish(&mut self) -> Option<String> {
        match self {
            Channel::Pipe(p) => p.finish(),
            Channel::InProcess { .. } => None,
        }
    }

    /// What a process left behind and was killed (nothing, in process).
    pub fn take_left_behind(&mut self) -> Vec<String> {
        match self {
            Channel::Pipe(p) => p.take_left_behind(),
            Channel::InProcess { .. } => Vec::new(),
        }
    }
}

/// The next line of a process, parsed.
fn receive_line(process: &mut Process, waiting_for: &str, timeout: Duration) -> planner::Result<FromPlanner> {
    let line = process.receive_line(waiting_for, timeout).map_err(fault)?;
    parse_answer(&line, waiting_for).map_err(|what| fault(process.fault(&what)))
}

/// One answer line of a planner (to `waiting_for`) as a message, or what is wrong with it in
/// words (a line that is not JSON, a message the protocol does not have, NaN or a JavaScript
/// `null` where a number belongs), quoting the line at most 160 characters, control
/// characters escaped. Pure: the protocol reader's fuzzed entry point.
///
/// # Errors
/// The words of the fault.
pub fn parse_answer(line: &str, waiting_for: &str) -> Result<FromPlanner, String> {
    match serde_json::from_str::<FromPlanner>(line) {
        Ok(msg) => Ok(msg),
        Err(e) => {
            let value = serde_json::from_str::<serde_json::Value>(line).ok();
            Err(if let Some(key) = value.as_ref().and_then(null_number) {
                format!(
                    "answered `{waiting_for}` with null in {key} where a number belongs (JavaScript's JSON.stringify writes NaN and Infinity as null; every value must be a finite number): `{}`",
                    quote(line)
                )
            } else if value.is_some() {
                format!(
                    "answered `{waiting_for}` with a message the protocol does not have ({}): `{}`",
                    quote(&e.to_string()),
                    quote(line)
                )
            } else if ["NaN", "Infinity"].iter().any(|w| line.contains(w)) {
                format!(
                    "answered `{waiting_for}` with NaN or Infinity, which JSON cannot carry (every value must be finite): `{}`",
                    quote(line)
                )
            } else {
                format!(
                    "answered `{waiting_for}` with a line that is not JSON ({}): `{}`",
                    quote(&e.to_string()),
                    quote(line)
                )
            })
        }
    }
}

/// The key of the first number array holding a `null` (`qdot_rad_s`, `q_rad`, `t_s`), where
/// a JavaScript planner's NaN arrives.
fn null_number(v: &serde_json::Value) -> Option<&'static str> {
    fn has_null(v: &serde_json::Value) -> bool {
        match v {
            serde_json::Value::Null => true,
            serde_json::Value::Array(a) => a.iter().any(has_null),
            _ => false,
        }
    }
    ["qdot_rad_s", "q_rad", "t_s"].into_iter().find(|k| v.get(k).is_some_and(|x| x.is_array() && has_null(x)))
}
