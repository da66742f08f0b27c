//! One run, prepared and executed in one place: the sweep, `harness tune`, `harness run`,
//! `harness scene` and the Python package (through `harness run`'s library entry) all call
//! [`prepare`] and [`PreparedRun::execute`], so that a run is the same run wherever it is
//! asked for (the same feasibility map and start, the same external launch, the same metrics).
//! Does not: choose which runs to make (`crate::sweep::plan`, `crate::tune`), store or
//! tabulate them (`crate::sweep::store`, `crate::report`).

use std::sync::atomic::AtomicBool;

use anyhow::anyhow;
use planner::methods::{MethodKind, MethodSettings, Task};

use super::closed_loop::{self, RunRecord, RunSpec};
use super::metrics::Metrics;
use crate::external::Launch;
use crate::scenario::maps::MapHandle;
use crate::scenario::{Mode, Scenario, TaskVariant};

/// What one run of a scenario is: every choice the run depends on, typed.
#[derive(Clone, Debug)]
pub struct RunKey {
    /// The layout's name.
    pub layout: String,
    /// The task's speed, radius scale and teaching points.
    pub task: TaskVariant,
    /// The method.
    pub method: MethodKind,
    /// Its settings (the step period among them).
    pub settings: MethodSettings,
    /// The simulator's parameters (the drive among them).
    pub sim: sim::SimParams,
    /// Physics or kinematic.
    pub mode: Mode,
    /// What moved the arm (`kinematic`, `physics`, `physics-impedance`, ...), which an
    /// external planner is told.
    pub plant: String,
}

/// A run ready to execute: its key, the feasibility map its start and method read (built
/// once per scenario and shared: `Scenario::feasibility`), and the launch of an external
/// planner.
pub struct PreparedRun<'a> {
    scenario: &'a Scenario,
    key: &'a RunKey,
    map: MapHandle,
    external: Option<Launch<'a>>,
}

impl std::fmt::Debug for PreparedRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedRun").field("scenario", &self.scenario.name).field("key", self.key).finish()
    }
}

/// Prepares `key`'s run of `scenario`.
///
/// # Errors
/// An unknown layout, or settings out of range (`setting KEY REASON`).
pub fn prepare<'a>(scenario: &'a Scenario, key: &'a RunKey) -> anyhow::Result<PreparedRun<'a>> {
    key.settings.validate().map_err(|(k, reason)| anyhow!("setting {k} {reason}"))?;
    let map = scenario.feasibility(&key.layout, &key.task, &key.settings)?;
    let external = scenario.launch(key.method, &key.layout, &key.plant);
    Ok(PreparedRun { scenario, key, map, external })
}

impl<'a> PreparedRun<'a> {
    /// The launch of the external planner changed by `change` (`harness run`'s in-process
    /// planner and its stderr echo); the scenario's launch, `None` for a built-in method.
    #[must_use]
    pub fn with_launch(self, change: impl FnOnce(Option<Launch<'a>>) -> Option<Launch<'a>>) -> Self {
        Self { external: change(self.external), ..self }
    }

    /// The run's task, with its feasibility map.
    ///
    /// # Panics
    /// Never: [`prepare`] checked the layout.
    pub fn task(&self) -> Task<'_> {
        let task =
            self.scenario.task_variant(&self.key.layout, &self.key.task).expect("prepare checked the layout");
        Task { map: Some(&self.map), ..task }
    }

    /// Runs it to the end of the path, or until `stop` is set (looked at every 10 ms of
    /// simulated time: the run is then failed with "interrupted"); its record and metrics
    /// (`None` for a failed run).
    pub fn execute(&self, stop: &AtomicBool) -> (RunRecord, Option<Metrics>) {
        let task = self.task();
        let k = self.key;
        let spec = RunSpec::of(self.scenario, task, k.method, k.settings, k.sim, k.mode, self.external);
        let record = closed_loop::run_until(&spec, stop);
        let metrics = Metrics::of(&record, &task);
        (record, metrics)
    }
}
