//! `[external.NAME]` of a scenario file, resolved: the command and where it runs, its
//! deadlines, the mode and tick it expects, the `[method]` tunables it reads and its own
//! parameters. Every bad key is refused when the scenario loads, as one line naming the file,
//! the line and the key (the caller's `at`); a command that cannot be found is refused there
//! too, naming it. Does not: start anything (`super::process`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use planner::methods::{ExternalName, settings};
use serde::Deserialize;

use super::protocol::PlannerMode;

/// `[external.NAME]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalSection {
    /// The program and its arguments (`["python3", "planners/rrc.py"]`).
    pub command: Vec<String>,
    /// Working directory, relative to the scenario file (default: the scenario's folder).
    #[serde(default)]
    pub cwd: Option<PathBuf>,
    /// Environment variables added to the harness's own.
    #[serde(default)]
    pub env: BTreeMap<String, String>,
    /// Deadline of every answer but the trajectory [s] (default 10).
    #[serde(default)]
    pub timeout_s: Option<f64>,
    /// Deadline of a plan-mode trajectory [s] (default 120).
    #[serde(default)]
    pub plan_timeout_s: Option<f64>,
    /// Wall-clock budget of one whole servo run [s] (default 600): every answer within
    /// `timeout_s` still let a planner answering in 0.9 s of 2 s take 19 minutes a run.
    #[serde(default)]
    pub run_timeout_s: Option<f64>,
    /// `servo` or `plan`: the mode the planner must ask for in `ready` (default: whichever it
    /// asks for).
    #[serde(default)]
    pub mode: Option<PlannerMode>,
    /// `control` (every `control_tick_s`, runs independent of the step period; default) or
    /// `step_period` (every step period T, one run per T of the sweep).
    #[serde(default)]
    pub tick: Option<Tick>,
    /// The `[method]` keys the planner reads, passed in `hello` (lists there are sweep axes);
    /// `control_tick_s` is always one (the harness asks at that tick), and `kp_per_s` with
    /// `mode = "plan"` (the gain a plan is played with).
    #[serde(default)]
    pub tunables: Vec<String>,
    /// Distance within which `state.proximity` lists a capsule-box pair [m] (default 0: no
    /// list; its queries cost about 25 us a tick beside a frame).
    #[serde(default)]
    pub proximity_m: Option<f64>,
    /// Parameters of the planner's own, passed in `hello.params` as written.
    #[serde(default)]
    pub params: Option<toml::Table>,
}

/// When the harness asks for a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tick {
    /// Every `control_tick_s` of `[method]`.
    Control,
    /// Every step period T of the sweep.
    StepPeriod,
}

/// A resolved external planner.
#[derive(Clone, Debug)]
pub struct ExternalSpec {
    /// `ext:NAME`.
    pub name: ExternalName,
    /// Program and arguments.
    pub command: Vec<String>,
    /// Where it runs (absolute).
    pub cwd: PathBuf,
    /// Added environment.
    pub env: BTreeMap<String, String>,
    /// Deadline of an answer [s].
    pub timeout_s: f64,
    /// Deadline of a trajectory [s].
    pub plan_timeout_s: f64,
    /// Wall-clock budget of a whole servo run [s].
    pub run_timeout_s: f64,
    /// The mode the scenario expects, if it says.
    pub mode: Option<PlannerMode>,
    /// When commands are asked for.
    pub tick: Tick,
    /// Distance within which `state.proximity` lists a pair [m].
    pub proximity_m: f64,
    /// `[external.NAME] params` as JSON.
    pub params: serde_json::Value,
}

impl ExternalSpec {
    /// The spec of a planner in the harness's process (`super::in_process`) named `ext:NAME`
    /// that no scenario declares: no command, asked every control tick, in the mode it asks
    /// for, reading `control_tick_s`, with `proximity_m` and `params` as given.
    ///
    /// # Errors
    /// A bad name, a name declared elsewhere with other tunables, a negative `proximity_m`.
    pub fn in_process(short: &str, proximity_m: f64, params: serde_json::Value) -> anyhow::Result<Self> {
        let name =
            ExternalName::declare(short, &["control_tick_s".to_string()]).map_err(|e| anyhow!("{e}"))?;
        let proximity_m = check_proximity(proximity_m).map_err(|e| anyhow!("proximity_m: {e}"))?;
        Ok(ExternalSpec {
            name,
            command: Vec::new(),
            cwd: PathBuf::from("."),
            env: BTreeMap::new(),
            timeout_s: 10.0,
            plan_timeout_s: 120.0,
            run_timeout_s: DEFAULT_RUN_TIMEOUT_S,
            mode: None,
            tick: Tick::Control,
            proximity_m,
            params,
        })
    }

    /// The command as one would type it (for messages).
    pub fn command_line(&self) -> String {
        self.command
            .iter()
            .map(|a| if a.contains(' ') { format!("{a:?}") } else { a.clone() })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A `proximity_m` that can be one: a distance >= 0 m.
///
/// # Errors
/// A negative or non-finite value, worded for the key's place to precede it.
pub fn check_proximity(v: f64) -> Result<f64, String> {
    if v >= 0.0 && v.is_finite() { Ok(v) } else { Err(format!("must be a distance >= 0 m, got {v}")) }
}

/// Where `program` would be found from `cwd`: a path (with a `/`) relative to `cwd`, or a name
/// looked up in `PATH`.
fn find_program(program: &str, cwd: &Path) -> Option<PathBuf> {
    if program.contains('/') {
        let p = cwd.join(program);
        return p.is_file().then_some(p);
    }
    std::env::var_os("PATH")
        .iter()
        .flat_map(std::env::split_paths)
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

/// The longest `timeout_s`, `plan_timeout_s` or `run_timeout_s` a planner may be given [s]:
/// a day.
pub const MAX_DEADLINE_S: f64 = 86_400.0;

/// The wall-clock budget of a whole servo run unless the scenario says [s]: ten minutes, about
/// a hundred times what the bundled planners take for the 62.8 s circle.
pub const DEFAULT_RUN_TIMEOUT_S: f64 = 600.0;

/// Resolves `[external.NAME]` of the scenario in `dir`; `at(key)` locates a key for messages.
///
/// # Errors
/// A bad name, an empty command, a command not found, a deadline that is not positive, a
/// tunable that is not a `[method]` key, or the name declared elsewhere with other tunables.
pub fn resolve(
    short: &str,
    section: &ExternalSection,
    dir: &Path,
    at: &dyn Fn(&str) -> String,
) -> anyhow::Result<ExternalSpec> {
    let name = ExternalName::parse(short).map_err(|e| anyhow!("{}: {e}", at("")))?;
    let Some(program) = section.command.first() else {
        bail!("{}: an empty command starts nothing; write the program and its arguments", at("command"));
    };
    let cwd = dir.join(section.cwd.as_deref().unwrap_or(Path::new(".")));
    let cwd = std::fs::canonicalize(&cwd)
        .map_err(|e| anyhow!("{}: working directory {} ({e})", at("cwd"), cwd.display()))?;
    if find_program(program, &cwd).is_none() {
        bail!(
            "{}: cannot find the program {program:?} of `{}` (not a file relative to {} and not in PATH)",
            at("command"),
            section.command.join(" "),
            cwd.display()
        );
    }
    let deadline = |key: &str, v: Option<f64>, default: f64| -> anyhow::Result<f64> {
        let v = v.unwrap_or(default);
        // A day at most: a deadline of 1e19 s overflowed the clock (a panic).
        if v > 0.0 && v <= MAX_DEADLINE_S {
            Ok(v)
        } else {
            let shown = if v.abs() < 1e6 { format!("{v}") } else { format!("{v:e}") };
            bail!(
                "{}: must be a positive number of seconds, at most {MAX_DEADLINE_S} (a day), got {shown}",
                at(key)
            )
        }
    };
    for key in &section.tunables {
        if settings::kind_of(key).is_none() {
            let known: Vec<&str> = settings::keys().collect();
            bail!("{}: {key:?} is not a [method] key; expected some of {}", at("tunables"), known.join(", "));
        }
    }
    let name = ExternalName::declare(name.short(), &section.tunables)
        .map_err(|e| anyhow!("{}: {e}", at("tunables")))?;
    let params = match &section.params {
        Some(table) => serde_json::to_value(table).map_err(|e| anyhow!("{}: {e}", at("params")))?,
        None => serde_json::Value::Object(serde_json::Map::new()),
    };
    Ok(ExternalSpec {
        name,
        command: section.command.clone(),
        cwd,
        env: section.env.clone(),
        timeout_s: deadline("timeout_s", section.timeout_s, 10.0)?,
        plan_timeout_s: deadline("plan_timeout_s", section.plan_timeout_s, 120.0)?,
        run_timeout_s: deadline("run_timeout_s", section.run_timeout_s, DEFAULT_RUN_TIMEOUT_S)?,
        mode: section.mode,
        tick: section.tick.unwrap_or(Tick::Control),
        proximity_m: check_proximity(section.proximity_m.unwrap_or(0.0))
            .map_err(|e| anyhow!("{}: {e}", at("proximity_m")))?,
        params,
    })
}
