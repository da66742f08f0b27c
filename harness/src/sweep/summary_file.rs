//! `summary.json` of a sweep as one serde type, [`SweepSummary`]: what the sweep (and a merge
//! of its shards) writes, and what the report page, the figures and the merge read back, field
//! by field, instead of looking keys up in untyped JSON. A field added here is added to every
//! reader at once; a golden test pins the schema (`harness/tests/summary_schema.rs`).
//!
//! The file's keys are in alphabetical order at every level (it was first written through
//! `serde_json`'s ordered map, and the bytes of a sweep are kept): [`SweepSummary::to_json`]
//! writes it that way whatever the order of the fields here.
//!
//! Does not: decide what a run's status, marks or counters are (`crate::run::summary`), or
//! build the statistics and the tunables' effects it carries (`crate::report`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::manifest::{Manifest, ScenarioEntry};
use super::store::StoredRun;
use crate::run::metrics::Metrics;
pub use crate::run::summary::Counters;
use crate::run::summary::RunStatus;
use crate::scenario::Variant;

/// A sweep's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Version of the harness that wrote it.
    pub harness_version: String,
    /// Version of rapier3d-f64 it was built with.
    pub rapier3d_f64: String,
    /// Runs in the sweep.
    pub runs_total: usize,
    /// Runs without metrics.
    pub runs_failed: usize,
    /// Runs with a flag.
    pub runs_flagged: usize,
    /// Runs with a mark (and no flag).
    pub runs_marked: usize,
    /// Completed runs with a contact.
    pub runs_with_contacts: usize,
    /// The scenario files that loaded.
    pub scenarios: Vec<ScenarioEntry>,
    /// Messages of those that did not.
    pub scenario_errors: Vec<String>,
    /// The loaded scenarios' warnings, each naming its file by its canonical path.
    pub scenario_warnings: Vec<String>,
    /// Every run, in key order.
    pub runs: Vec<RunEntry>,
    /// One section per shard that ran it (the first is this folder's own).
    pub shards: Vec<ShardSection>,
    /// Every layout family's members and classes.
    #[serde(default)]
    pub families: Vec<FamilyEntry>,
    /// The families' statistics (stats.csv's rows).
    #[serde(default)]
    pub stats: Vec<StatsEntry>,
    /// What each `[method]` list changed.
    #[serde(default)]
    pub tunables: Vec<EffectEntry>,
}

/// One run of a sweep as `summary.json` gives it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunEntry {
    /// Stable run id.
    pub id: String,
    /// Readable key.
    pub key: String,
    /// Scenario name.
    pub scenario: String,
    /// Layout name.
    pub layout: String,
    /// Method name.
    pub method: String,
    /// The settings that vary, written as the label (`via=rest,kp_per_s=2`).
    pub variant: Variant,
    /// Table 5's label (what of it is ours included).
    #[serde(default)]
    pub label: String,
    /// Whose method it is (`paper`, `ours`, `external`).
    #[serde(default)]
    pub source: String,
    /// `physics` or `kinematic`.
    pub mode: String,
    /// The plant's label (`physics`, `impedance`, ...).
    #[serde(default)]
    pub plant: String,
    /// The step period [s] (`None` for diffik's own tick).
    pub step_period_s: Option<f64>,
    /// Its series file, relative to the folder.
    pub series: String,
    /// Its status.
    pub status: RunStatus,
    /// Its metrics without the cycles (`None` when it failed).
    #[serde(with = "metrics_without_cycles")]
    pub metrics: Option<Metrics>,
    /// Its flags (empty for a failed run).
    pub flags: Vec<String>,
    /// Its marks (empty for a failed run).
    pub marks: Vec<String>,
    /// Its counters (each `None` for a failed run).
    pub counters: Counters,
    /// Where its start transient ends [s] (`None` for a failed run).
    pub start_transient_s: Option<f64>,
    /// Its warnings.
    pub warnings: Vec<String>,
    /// Why it failed.
    pub error: Option<String>,
}

impl RunEntry {
    /// The value of a setting of its variant that varies and is a number (`drive_gain_scale`).
    pub fn varied_number(&self, key: &str) -> Option<f64> {
        self.variant.get(key).and_then(|v| v.parse().ok())
    }
}

/// One shard's provenance, wall time and run timings (not deterministic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardSection {
    /// `K/N`.
    pub shard: String,
    /// `git rev-parse HEAD`, or `unknown`.
    pub git_revision: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// The machine it ran on.
    pub machine: super::manifest::Machine,
    /// Worker threads.
    pub jobs: usize,
    /// When it started, UTC.
    #[serde(default)]
    pub started_utc: String,
    /// Its wall time [s] (`None` while it runs).
    pub wall_time_s: Option<f64>,
    /// Its runs.
    pub runs: usize,
    /// Of them, reused from an earlier attempt.
    pub resumed: usize,
    /// Each run's wall and planning time, by id.
    pub timings: BTreeMap<String, Timing>,
}

/// A run's times.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time of the run [s].
    pub wall_time_s: f64,
    /// Time spent planning [us].
    pub plan_time_us: f64,
}

/// A layout family's members with their classes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FamilyEntry {
    /// Scenario name.
    pub scenario: String,
    /// Family name.
    pub family: String,
    /// Members.
    pub layouts: usize,
    /// Each member and its class.
    pub members: Vec<FamilyMember>,
}

/// A family member and how it stands before any run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FamilyMember {
    /// Layout name.
    pub name: String,
    /// Its class (`None` when it was not classified).
    pub classification: Option<crate::scenario::classify::Class>,
}

/// One row of the families' statistics (stats.csv).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatsEntry {
    /// Scenario name.
    pub scenario: String,
    /// Family name.
    pub family: String,
    /// Plant label.
    pub plant: String,
    /// Step period [s].
    pub step_period_s: f64,
    /// Method label.
    pub method: String,
    /// Members.
    pub layouts: usize,
    /// Members run.
    pub run: usize,
    /// Members classified infeasible.
    pub infeasible: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Share of the members with a result.
    pub success_rate: f64,
    /// Median of the largest errors [mm].
    pub err_max_median_mm: Option<f64>,
    /// Its bootstrap interval [mm].
    pub err_max_median_ci_mm: Option<[f64; 2]>,
    /// 90th percentile of the largest errors [mm].
    pub err_max_p90_mm: Option<f64>,
    /// The largest of them [mm].
    pub err_max_max_mm: Option<f64>,
    /// Median ratio to cp-opt on the same member.
    pub ratio_to_cp_opt_median: Option<f64>,
    /// 10th percentile of that ratio.
    pub ratio_to_cp_opt_p10: Option<f64>,
    /// 10th percentile of the smallest clearances [mm].
    pub min_clearance_p10_mm: Option<f64>,
    /// Runs with a contact.
    pub contacts: usize,
}

/// What one `[method]` list changed on one method (`crate::report::tunables::Effect`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EffectEntry {
    /// Scenario name.
    pub scenario: String,
    /// Method name.
    pub method: String,
    /// The `[method]` key.
    pub key: String,
    /// Its values, as labelled.
    pub values: Vec<String>,
    /// Groups of runs compared.
    pub groups: usize,
    /// Largest spread [mm].
    pub spread_mm: f64,
    /// `none`, `changes results` or `unknown`.
    pub effect: String,
}

impl EffectEntry {
    /// The values gave the same results.
    pub const NONE: &'static str = "none";
    /// They did not.
    pub const CHANGES: &'static str = "changes results";
    /// No two completed runs differed only in the key.
    pub const UNKNOWN: &'static str = "unknown";
}

impl SweepSummary {
    /// Reads `dir/summary.json`.
    ///
    /// # Errors
    /// A missing file, or one that is not a sweep's summary, named.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join("summary.json");
        let text = robot::files::read_text(&path, robot::files::TEXT_LIMIT).map_err(|e| {
            anyhow::anyhow!("{} cannot be read ({e}): run `harness sweep` first", path.display())
        })?;
        serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: not a sweep's summary: {e}", path.display()))
    }

    /// The file's text: keys in alphabetical order at every level, two-space indents, a final
    /// newline.
    ///
    /// # Errors
    /// A value serde cannot write (none today).
    pub fn to_json(&self) -> anyhow::Result<String> {
        Ok(serde_json::to_string_pretty(&serde_json::to_value(self)?)? + "\n")
    }

    /// This folder's own shard section (the first).
    pub fn own_shard(&self) -> Option<&ShardSection> {
        self.shards.first()
    }
}

/// The per-shard section of `summary.json` for one shard: its provenance, wall time, run
/// counts and the timings of its runs.
pub fn shard_section(
    manifest: &Manifest,
    wall_time_s: Option<f64>,
    resumed: usize,
    runs: &[&StoredRun],
) -> ShardSection {
    let timings = runs
        .iter()
        .map(|r| {
            let t = Timing { wall_time_s: r.record.wall_time_s, plan_time_us: r.record.plan_time_s * 1e6 };
            (r.id.clone(), t)
        })
        .collect();
    ShardSection {
        shard: manifest.shard.clone(),
        git_revision: manifest.provenance.git_revision.clone(),
        command_line: manifest.provenance.command_line.clone(),
        machine: manifest.provenance.machine.clone(),
        jobs: manifest.provenance.jobs,
        started_utc: manifest.provenance.started_utc.clone(),
        wall_time_s,
        runs: manifest.shard_run_ids.len(),
        resumed,
        timings,
    }
}

/// Metrics as the summaries give them: everything but the cycles, which are `cycles.csv`'s.
mod metrics_without_cycles {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::run::metrics::Metrics;

    pub fn serialize<S: Serializer>(m: &Option<Metrics>, s: S) -> Result<S::Ok, S::Error> {
        crate::run::summary::metrics_json(m.as_ref()).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Metrics>, D::Error> {
        let v = serde_json::Value::deserialize(d)?;
        if v.is_null() {
            return Ok(None);
        }
        let mut v = v;
        if let Some(map) = v.as_object_mut() {
            map.entry("cycles").or_insert_with(|| serde_json::Value::Array(Vec::new()));
        }
        serde_json::from_value(v).map(Some).map_err(serde::de::Error::custom)
    }
}
