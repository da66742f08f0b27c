//! One module per `harness` subcommand family; each returns a JSON value for stdout.

pub mod kinematics;
pub mod layouts;
pub mod run;
pub mod simcheck;
pub mod sweep;

use std::path::Path;

use anyhow::Context;

/// Loads the robot at `urdf` with the settings file beside it, with the path in the error.
///
/// # Errors
/// Whatever [`planner::load_robot`] reports, prefixed with the URDF path.
pub fn load_robot(urdf: &Path) -> anyhow::Result<planner::Model> {
    planner::load_robot(urdf).with_context(|| format!("loading robot {}", urdf.display()))
}
