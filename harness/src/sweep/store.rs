//! Crash-safe results: every finished run in a file of its own (`OUT/runs/<id>.json`), written
//! atomically as soon as the run ends, so that a killed sweep keeps every finished run and
//! `--resume` or `harness merge` can rebuild the tables from them.
//!
//! A run file holds the run's identity (id, key, the scenario file's hash, the harness
//! version) and its record (without the samples, which are in `series/`) and metrics. It is
//! written after the run's series, so a run file implies a complete series.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::plan::{RunPlan, series_name};
use crate::run::closed_loop::RunRecord;
use crate::run::metrics::Metrics;

/// Folder of the run files inside an output folder.
pub const RUNS_DIR: &str = "runs";

/// The version written into every run file and manifest; runs from another version are not
/// resumed or merged.
pub const HARNESS_VERSION: &str = env!("CARGO_PKG_VERSION");

/// One finished run as stored.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StoredRun {
    /// Harness version that ran it.
    pub harness_version: String,
    /// Stable run id.
    pub id: String,
    /// Readable key.
    pub key: String,
    /// FNV-1a hash of its scenario file (16 hex digits).
    pub scenario_hash: String,
    /// The record (no samples).
    pub record: RunRecord,
    /// Its metrics (`None` when it failed).
    pub metrics: Option<Metrics>,
}

impl StoredRun {
    /// The stored form of a finished run.
    pub fn new(plan: &RunPlan, scenario_hash: u64, record: &RunRecord, metrics: Option<&Metrics>) -> Self {
        Self {
            harness_version: HARNESS_VERSION.to_string(),
            id: plan.id.clone(),
            key: plan.key.clone(),
            scenario_hash: format!("{scenario_hash:016x}"),
            record: RunRecord { samples: Vec::new(), ..record.clone() },
            metrics: metrics.cloned(),
        }
    }

    /// The part that must agree between two copies of the same run (everything but the
    /// timings), as JSON text.
    pub fn result_fingerprint(&self) -> String {
        let mut record = self.record.clone();
        record.wall_time_s = 0.0;
        record.plan_time_s = 0.0;
        serde_json::to_string(&(&self.id, &self.key, &self.scenario_hash, &record, &self.metrics))
            .unwrap_or_default()
    }
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it,
/// so that a reader (or a killed writer) never sees half a file.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let name = path.file_name().map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.write_all(bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all().with_context(|| format!("cannot write {}", tmp.display()))?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} to {}", tmp.display(), path.display()))
}

/// Path of a run's file in `out`.
pub fn run_path(out: &Path, id: &str) -> PathBuf {
    out.join(RUNS_DIR).join(format!("{id}.json"))
}

/// Stores a finished run in `out`.
///
/// # Errors
/// I/O errors.
pub fn store(out: &Path, run: &StoredRun) -> anyhow::Result<()> {
    let dir = out.join(RUNS_DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let text = serde_json::to_string_pretty(run)? + "\n";
    write_atomic(&run_path(out, &run.id), text.as_bytes())
}

/// The finished run of `plan` stored in `out`, if it is complete there: a readable run file
/// of this harness version, for the same key and scenario hash, and its series file.
pub fn load_complete(out: &Path, plan: &RunPlan, scenario_hash: u64) -> Option<StoredRun> {
    let text = std::fs::read_to_string(run_path(out, &plan.id)).ok()?;
    let run: StoredRun = serde_json::from_str(&text).ok()?;
    let complete = run.harness_version == HARNESS_VERSION
        && run.key == plan.key
        && run.scenario_hash == format!("{scenario_hash:016x}")
        && out.join("series").join(series_name(plan)).is_file();
    complete.then_some(run)
}

/// Every readable run file in `out/runs`, by id.
///
/// # Errors
/// An unreadable folder, or a run file that does not parse (named).
pub fn read_all(out: &Path) -> anyhow::Result<BTreeMap<String, StoredRun>> {
    let dir = out.join(RUNS_DIR);
    let mut runs = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir(&dir) else { return Ok(runs) };
    for entry in entries {
        let path = entry.with_context(|| format!("cannot read {}", dir.display()))?.path();
        let is_run = path.extension().is_some_and(|e| e == "json")
            && !path.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if !is_run {
            continue;
        }
        let text =
            std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let run: StoredRun =
            serde_json::from_str(&text).with_context(|| format!("{}: not a run file", path.display()))?;
        runs.insert(run.id.clone(), run);
    }
    Ok(runs)
}
