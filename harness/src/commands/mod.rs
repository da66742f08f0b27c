//! One thin module per `harness` subcommand, each calling the wings below it (`crate::report`,
//! `crate::tune`, `crate::sweep`, `crate::run`, `crate::scenario`) and returning what the command prints (a
//! JSON value or a line of text) or a [`Failure`] with its exit code. Does not: parse the
//! command line (`main.rs` does, and prints) or hold the logic of a wing.

pub mod args;
pub mod check;
pub mod clear;
pub mod collision;
pub mod distances;
pub mod fail_on;
pub mod fk;
pub mod ik;
pub mod layouts;
pub mod merge;
pub mod plot;
pub mod robot;
pub mod run;
pub mod scene;
pub mod simcheck;
pub mod sweep;
pub mod tune;

use std::path::Path;

use anyhow::Context;

/// A command that did not succeed: the exit code (ripgrep's: 1 the computation found no
/// answer or a check failed, 2 bad input or I/O) and the message.
pub type Failure = (u8, anyhow::Error);

/// Worker threads: `jobs` when given, else one per core.
pub fn jobs_or_cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// A failure's message as `harness` prints it: one line (a check report keeps its lines), no
/// word longer than `crate::scenario::EXCERPT_CHARS`.
pub fn message_of(e: &anyhow::Error) -> String {
    let message = format!("{e:#}");
    if e.downcast_ref::<check::CheckFailed>().is_some() {
        message
    } else {
        crate::scenario::excerpt(&message)
    }
}

/// Loads the robot at `urdf` with the settings file `settings` (`None`: the one beside it),
/// with the paths in the error.
///
/// # Errors
/// An unreadable settings file, or whatever [`planner::load_robot`] reports.
pub fn load_robot_with(urdf: &Path, settings: Option<&Path>) -> anyhow::Result<planner::Model> {
    let Some(s) = settings else { return load_robot(urdf) };
    let settings =
        ::robot::settings::read_settings(s).with_context(|| format!("settings {}", s.display()))?;
    planner::load_robot_with(urdf, &settings).with_context(|| format!("loading robot {}", urdf.display()))
}

/// Loads the robot at `urdf` with the settings file beside it, with the path in the error.
///
/// # Errors
/// Whatever [`planner::load_robot`] reports, prefixed with the URDF path.
pub fn load_robot(urdf: &Path) -> anyhow::Result<planner::Model> {
    planner::load_robot(urdf).with_context(|| format!("loading robot {}", urdf.display()))
}
