//! What `harness run` writes for one run (`series.csv`, `summary.json`), and a run's status
//! and counters as every output states them.

use std::path::Path;

use anyhow::Context;
use serde_json::Value;

use super::metrics::Metrics;
use super::record::RunRecord;
use super::series::write_series;

/// A run's status, spelled one way wherever it shows (runs.csv, table5.csv, summary.json, the
/// report page, `--fail-on`, Python): `ok`, `marked` (completed, with something a reader must
/// know: inside the safety distance, clamped commands, a planner's process that ended badly:
/// `RunMarks::marks`), `flagged` (completed, but it touched an obstacle, left the joint limits
/// or jumped IK branches: [`Metrics::flags`]: not a plain result of the method) or `failed` (no
/// metrics).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// A plain result.
    Ok,
    /// A result with something to know.
    Marked,
    /// Not a plain result of the method.
    Flagged,
    /// No result.
    Failed,
}

impl RunStatus {
    /// Every status, from the best.
    pub const ALL: [RunStatus; 4] = [RunStatus::Ok, RunStatus::Marked, RunStatus::Flagged, RunStatus::Failed];

    /// The status of a run with `metrics` (`None`: it failed).
    pub fn of(metrics: Option<&Metrics>) -> Self {
        match metrics {
            None => Self::Failed,
            Some(m) if !m.flags().is_empty() => Self::Flagged,
            Some(m) if !m.marks.marks().is_empty() => Self::Marked,
            Some(_) => Self::Ok,
        }
    }

    /// Its one spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Marked => "marked",
            Self::Flagged => "flagged",
            Self::Failed => "failed",
        }
    }

    /// The status a status cell of runs.csv or table5.csv states (`flagged: contact 3` is
    /// flagged; a failed row's cell holds its error after `failed: `); `FAILED` is how
    /// table5.csv spelled it before (golden files); `None` for an empty or unknown cell.
    pub fn of_cell(cell: &str) -> Option<Self> {
        let word = cell.split(':').next().unwrap_or_default().trim();
        if word == "FAILED" {
            return Some(Self::Failed);
        }
        Self::ALL.into_iter().find(|s| s.name() == word)
    }

    /// Whether the run has a result a reader may take as the method's (`ok` or `marked`).
    pub fn is_result(self) -> bool {
        matches!(self, Self::Ok | Self::Marked)
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The marks (not flags) of a run, one phrase each (empty for a failed run).
pub fn marks(metrics: Option<&Metrics>) -> Vec<String> {
    metrics.map(|m| m.marks.marks()).unwrap_or_default()
}

/// A run's counters, `None` each for a failed run, whose counts cover only the part that ran.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Counters {
    /// Changes of psi beyond the jump threshold.
    pub psi_jumps: Option<usize>,
    /// Commands near a singularity.
    pub singular_commands: Option<usize>,
    /// Commands clamped to the joints' speeds.
    pub clamped_commands: Option<u64>,
    /// Largest torque over the effort limit, as a ratio.
    pub max_torque_ratio: Option<f64>,
    /// Ticks with a torque at its limit.
    pub torque_saturations: Option<u64>,
    /// Commands beyond the interface's acceleration limits.
    pub accel_limit_violations: Option<u64>,
    /// Commands beyond the interface's jerk limits.
    pub jerk_limit_violations: Option<u64>,
}

/// The run's counters (psi jumps, clamps, torques, interface violations), or `None` each for a
/// failed run, whose counts cover only the part that ran.
pub fn counters(record: &RunRecord, metrics: Option<&Metrics>) -> Counters {
    if metrics.is_none() {
        return Counters::default();
    }
    Counters {
        psi_jumps: Some(record.psi_jumps),
        singular_commands: Some(record.singular_commands),
        clamped_commands: Some(record.clamped_commands),
        max_torque_ratio: record.max_torque_ratio,
        torque_saturations: Some(record.torque_saturations),
        accel_limit_violations: Some(record.accel_limit_violations),
        jerk_limit_violations: Some(record.jerk_limit_violations),
    }
}

/// A run's metrics as the summaries give them: everything but the cycles, which are
/// `cycles.csv`'s (84 rows a turn at 0.75 s), `null` for a failed run.
pub fn metrics_json(metrics: Option<&Metrics>) -> Value {
    let Some(m) = metrics else { return Value::Null };
    let mut v = serde_json::to_value(m).expect("metrics serialise");
    if let Some(map) = v.as_object_mut() {
        map.remove("cycles");
    }
    v
}

/// Who a run is: the identity `harness run`'s summary.json and the Python package's `Run.run`
/// give (the fields in the file's order, alphabetical).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunIdentity {
    /// The layout's name.
    pub layout: String,
    /// The method's name.
    pub method: String,
    /// `kinematic` or `physics`.
    pub mode: String,
    /// The plant (`kinematic`, `physics-impedance`, ...).
    pub plant: String,
    /// The robot's name.
    pub robot: String,
    /// The scenario's name.
    pub scenario: String,
    /// The step period [s].
    pub step_period_s: f64,
    /// The values of the tunables the method reads, as the run used them.
    pub tunables: serde_json::Map<String, Value>,
}

/// The summary of one run (`harness run`'s summary.json): its identity, status, metrics
/// (`null` when it failed), flags, counters, timings and error. Written through a JSON value,
/// whose maps are ordered by key, so that nested tables keep the file's alphabetical order.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSummary {
    /// Whether the run went round the whole path.
    pub completed: bool,
    /// Its counters (`None` each for a failed run).
    pub counters: Counters,
    /// Why it failed.
    pub error: Option<String>,
    /// What flags it (`contact 12`, `limits 3`, `branch 1`).
    pub flags: Vec<String>,
    /// Its marks (the safety distance, clamped commands, the planner's labels).
    pub marks: Vec<String>,
    /// Its metrics without the cycles ([`metrics_json`]), `null` when it failed.
    pub metrics: Value,
    /// Planning time [us].
    pub plan_time_us: f64,
    /// The last recorded instant [s].
    pub recorded_until_s: Option<f64>,
    /// Who the run is.
    pub run: RunIdentity,
    /// Where it started (`harness run`'s printed summary; not in the file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Value>,
    /// The start's transient [s] (a completed run's).
    pub start_transient_s: Option<f64>,
    /// Its status.
    pub status: RunStatus,
    /// Its warnings.
    pub warnings: Vec<String>,
    /// Wall time of the run [s].
    pub wall_time_s: f64,
}

impl RunSummary {
    /// The summary of the run `identity` that gave `record` and `metrics`.
    pub fn of(identity: RunIdentity, record: &RunRecord, metrics: Option<&Metrics>) -> Self {
        RunSummary {
            completed: record.completed,
            counters: counters(record, metrics),
            error: record.error.clone(),
            flags: metrics.map(Metrics::flags).unwrap_or_default(),
            marks: marks(metrics),
            metrics: metrics_json(metrics),
            plan_time_us: record.plan_time_s * 1e6,
            recorded_until_s: record.samples.last().map(|s| s.t_s),
            run: identity,
            start: None,
            start_transient_s: metrics.map(|_| record.start_transient_s),
            status: RunStatus::of(metrics),
            warnings: record.warnings.clone(),
            wall_time_s: record.wall_time_s,
        }
    }

    /// As JSON, its tables ordered by key as the file has them.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a run summary serialises")
    }

    /// As `summary.json` has it: without the start, which only the printed summary gives.
    pub fn file_json(&self) -> Value {
        RunSummary { start: None, ..self.clone() }.to_json()
    }
}

/// Writes `series.csv`, `cycles.csv` (a completed run's) and `summary.json` (`summary` without
/// its start, which only the printed summary gives) of one run into `dir`.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_run(
    dir: &Path,
    summary: &RunSummary,
    record: &RunRecord,
    metrics: Option<&Metrics>,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let series = dir.join("series.csv");
    let file =
        std::fs::File::create(&series).with_context(|| format!("cannot write {}", series.display()))?;
    write_series(record, std::io::BufWriter::new(file))?;
    if let Some(m) = metrics {
        super::cycles::write_run_cycles_csv(&dir.join("cycles.csv"), &m.cycles)?;
    }
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary.file_json())?;
    std::fs::write(&path, text + "\n").with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::RunStatus;

    #[test]
    fn a_status_has_one_spelling_in_display_serde_and_cells() {
        for s in RunStatus::ALL {
            assert_eq!(serde_json::to_value(s).unwrap(), serde_json::json!(s.to_string()));
            assert_eq!(serde_json::from_value::<RunStatus>(serde_json::json!(s.name())).unwrap(), s);
            assert_eq!(RunStatus::of_cell(&format!("{s}: why")), Some(s));
            assert_eq!(RunStatus::of_cell(s.name()), Some(s));
        }
        assert_eq!(RunStatus::of_cell("FAILED: planner exited"), Some(RunStatus::Failed));
        assert_eq!(RunStatus::of_cell(""), None);
        assert_eq!(RunStatus::of_cell("fine"), None);
    }
}
