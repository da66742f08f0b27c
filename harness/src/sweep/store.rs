//! Crash-safe results: every finished run in a file of its own (`OUT/runs/<id>.json.gz`), written
//! atomically as soon as the run ends, so that a killed sweep keeps every finished run and
//! `--resume` or `harness merge` can rebuild the tables from them.
//!
//! A run file holds the run's identity (id, key, the scenario file's hash, the harness
//! version) and its record (without the samples, which are in `series/`) and metrics. It is
//! written after the run's series, so a run file implies a complete series. It is JSON on one
//! line, gzipped (`zcat runs/ID.json.gz | jq` reads it; the main job's run files were 22.8 MB
//! as text); a folder of plain `runs/<id>.json` files (an earlier harness's) is read as well.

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
    /// FNV-1a of its series file's bytes (16 hex digits; empty in a run file written before
    /// it was kept): `--resume` reuses a run only when its series still matches, so that a
    /// truncated, edited or damaged series runs again.
    #[serde(default)]
    pub series_checksum: String,
    /// FNV-1a of the file's content without this field (16 hex digits): `--resume` reuses a
    /// run file only when it still matches, so that an edited or damaged one runs again.
    #[serde(default)]
    pub checksum: String,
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
            series_checksum: String::new(),
            checksum: String::new(),
        }
    }

    /// This run with the checksum of its series file's `bytes`.
    #[must_use]
    pub fn with_series(self, bytes: &[u8]) -> Self {
        Self { series_checksum: series_checksum(bytes), ..self }
    }

    /// The checksum of this run's content (every field but `checksum`).
    pub fn content_checksum(&self) -> String {
        let unsigned = Self { checksum: String::new(), ..self.clone() };
        format!(
            "{:016x}",
            crate::scenario::fnv1a(serde_json::to_string(&unsigned).unwrap_or_default().as_bytes())
        )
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
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    written.map_err(|e| {
        // No temporary file is left behind (a full disk would keep filling up with them).
        let _ = std::fs::remove_file(&tmp);
        anyhow::Error::new(e).context(format!("cannot write {}", path.display()))
    })
}

/// The checksum a run file keeps of its series file's bytes.
pub fn series_checksum(bytes: &[u8]) -> String {
    format!("{:016x}", crate::scenario::fnv1a(bytes))
}

/// Path of a run's file in `out`.
pub fn run_path(out: &Path, id: &str) -> PathBuf {
    out.join(RUNS_DIR).join(format!("{id}{RUN_FILE_EXT}"))
}

/// How a run file's name ends.
pub const RUN_FILE_EXT: &str = ".json.gz";

/// Path of a run's file as an earlier harness wrote it (plain JSON), still read.
fn plain_run_path(out: &Path, id: &str) -> PathBuf {
    out.join(RUNS_DIR).join(format!("{id}.json"))
}

/// The run id a file name in `runs/` holds (`ID.json.gz`, or an earlier harness's `ID.json`).
pub fn run_id_of(name: &str) -> Option<&str> {
    if name.starts_with('.') {
        return None;
    }
    name.strip_suffix(RUN_FILE_EXT).or_else(|| name.strip_suffix(".json"))
}

/// The text of the run file at `path` (gzipped or not, by its name), bounded: its bytes and
/// its text by [`robot::files::TEXT_LIMIT`] (a small file that inflates without end is
/// refused, not read until memory runs out).
///
/// # Errors
/// The bounded reader's, a damaged gzip stream, text beyond the limit or not UTF-8.
pub fn read_run_file(path: &Path) -> anyhow::Result<String> {
    let limit = robot::files::TEXT_LIMIT;
    if !path.to_string_lossy().ends_with(".gz") {
        return robot::files::read_text(path, limit).map_err(|e| anyhow::anyhow!("{e}"));
    }
    let bytes = robot::files::read_bounded(path, limit).map_err(|e| anyhow::anyhow!("{e}"))?;
    gunzip(&bytes, limit, "run file")
}

/// `text` gzipped at `level` (the header without a time or a name, so that the same text
/// gives the same bytes): the run files and the replay pages' data.
pub fn gzip(text: &str, level: flate2::Compression) -> anyhow::Result<Vec<u8>> {
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), level);
    encoder.write_all(text.as_bytes())?;
    Ok(encoder.finish()?)
}

/// The text `bytes` (a gzipped `what`) inflate to, refused beyond `limit` bytes (a small
/// file that inflates without end is not read until memory runs out).
///
/// # Errors
/// A damaged gzip stream, text that is not UTF-8 or beyond the limit, naming `what`.
pub fn gunzip(bytes: &[u8], limit: u64, what: &str) -> anyhow::Result<String> {
    use std::io::Read as _;
    let mut text = String::new();
    flate2::read::GzDecoder::new(bytes)
        .take(limit + 1)
        .read_to_string(&mut text)
        .map_err(|e| anyhow::anyhow!("not a gzipped {what} ({e})"))?;
    if text.len() as u64 > limit {
        anyhow::bail!("inflates to more than {limit} bytes, which no {what} needs");
    }
    Ok(text)
}

/// Stores a finished run in `out`.
///
/// # Errors
/// I/O errors.
pub fn store(out: &Path, run: &StoredRun) -> anyhow::Result<()> {
    let dir = out.join(RUNS_DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let signed = StoredRun { checksum: run.content_checksum(), ..run.clone() };
    // One line: the store is read back by the sweep, merge and tools (jq pretty-prints it);
    // indented, the bundled sweep's 892 run files were 32 MB, on one line 23 MB.
    let text = serde_json::to_string(&signed)? + "\n";
    write_atomic(&run_path(out, &run.id), &gzip(&text, flate2::Compression::default())?)?;
    // An earlier harness's plain file of the same run would be read beside it.
    let plain = plain_run_path(out, &run.id);
    if plain.exists() {
        std::fs::remove_file(&plain).with_context(|| format!("cannot remove {}", plain.display()))?;
    }
    Ok(())
}

/// Why a file `--resume` finds is not trusted when its checksum disagrees.
const CHANGED: &str = "does not match its checksum (edited, truncated or damaged since it was written)";

/// What `--resume` finds of a run in its folder.
#[derive(Debug)]
pub enum Stored {
    /// A complete run of the same key, scenario and harness version, as written.
    Complete(Box<StoredRun>),
    /// A run file, or its series file, that no longer matches its checksum (edited, damaged,
    /// truncated), or a series without one: run again.
    Altered(PathBuf, String),
    /// None, or one of another version, key or scenario, or without its series.
    Missing,
}

/// The finished run of `plan` stored in `out`: complete when its run file is readable, of
/// this harness version, for the same key and scenario hash, matches its checksum, and its
/// series file is there with the bytes the run file's checksum names.
pub fn load_complete(out: &Path, plan: &RunPlan, scenario_hash: u64) -> Stored {
    let mut path = run_path(out, &plan.id);
    if !path.exists() {
        path = plain_run_path(out, &plan.id);
    }
    if !path.exists() {
        return Stored::Missing;
    }
    let text = match read_run_file(&path) {
        Ok(text) => text,
        Err(e) => return Stored::Altered(path, format!("cannot be read ({e})")),
    };
    let Ok(run) = serde_json::from_str::<StoredRun>(&text) else {
        return Stored::Altered(path, "is not a run file".into());
    };
    let series = out.join("series").join(series_name(plan));
    let same = run.harness_version == HARNESS_VERSION
        && run.key == plan.key
        && run.scenario_hash == format!("{scenario_hash:016x}")
        && series.is_file();
    if !same {
        return Stored::Missing;
    }
    if run.checksum != run.content_checksum() {
        return Stored::Altered(path, CHANGED.into());
    }
    let series_bytes = robot::files::read_bounded(&series, 1 << 32).ok();
    if run.series_checksum.is_empty()
        || series_bytes.map(|b| series_checksum(&b)) != Some(run.series_checksum.clone())
    {
        return Stored::Altered(series, CHANGED.into());
    }
    Stored::Complete(Box::new(run))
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
        let is_run = path.file_name().is_some_and(|n| run_id_of(&n.to_string_lossy()).is_some());
        if !is_run {
            continue;
        }
        let text =
            read_run_file(&path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
        let run: StoredRun =
            serde_json::from_str(&text).with_context(|| format!("{}: not a run file", path.display()))?;
        runs.insert(run.id.clone(), run);
    }
    Ok(runs)
}
