//! Manifests and `harness merge`: the pieces of a sharded sweep put back together into exactly
//! the tables, series and `summary.json` an unsharded run would have written (its timings and
//! machines aside, which stay in the per-shard section of `summary.json`).
//!
//! Every sweep writes `manifest.json` before its first run: the harness version, the scenario
//! files with their hashes, the filter, the whole run list and its own shard's part, and its
//! provenance. `merge` checks that the shards agree on all of that, that every run of the list
//! is finished in some shard (else it names the missing ones), and that a run found in two
//! shards has the same result in both; then it reloads the scenarios (their hashes must not
//! have changed), expands the run list again, and writes the outputs with the sweep's writers.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::run_store::{self, HARNESS_VERSION, StoredRun, write_atomic};
use crate::scenario::Scenario;
use crate::shard::Shard;
use crate::sweep::{self, Filter, RunPlan, RunResult, series_name};

/// Name of the manifest file in an output folder.
pub const MANIFEST: &str = "manifest.json";

/// A scenario file of the sweep as the manifest records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioEntry {
    /// Scenario name.
    pub name: String,
    /// Canonical path of the file.
    pub path: PathBuf,
    /// FNV-1a hash of its bytes (16 hex digits).
    pub hash: String,
}

/// Where and how a shard ran (not part of the deterministic outputs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the working directory, or `unknown`.
    pub git_revision: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// Host name, OS, architecture, logical CPUs.
    pub machine: Value,
    /// Worker threads.
    pub jobs: usize,
    /// When the shard started, UTC (`2026-12-14T03:20:00Z`).
    #[serde(default)]
    pub started_utc: String,
}

/// `secs` since the Unix epoch as an ISO 8601 UTC time (civil-from-days, Hinnant's algorithm).
pub fn utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

impl Provenance {
    /// This process's provenance.
    pub fn here(jobs: usize) -> Self {
        let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .map(|s| s.trim().to_string())
            .or_else(|_| std::env::var("HOSTNAME"))
            .unwrap_or_else(|_| "unknown".into());
        Self {
            git_revision: crate::tables::git_revision(),
            command_line: std::env::args().collect(),
            machine: json!({
                "hostname": hostname,
                "os": std::env::consts::OS,
                "arch": std::env::consts::ARCH,
                "cpus": std::thread::available_parallelism().map_or(1, |n| n.get()),
            }),
            jobs,
            started_utc: utc(std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())),
        }
    }
}

/// What a sweep (or one shard of it) was asked to do.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Harness version.
    pub harness_version: String,
    /// The scenario target as given.
    pub target: PathBuf,
    /// The `--filter` expression.
    pub filter: Option<String>,
    /// The scenario files that loaded, in load order.
    pub scenarios: Vec<ScenarioEntry>,
    /// Messages of the scenario files that did not load.
    pub scenario_errors: Vec<String>,
    /// This shard (`K/N`; `1/1` for an unsharded sweep).
    pub shard: String,
    /// Ids of every run of the whole sweep, in key order.
    pub run_ids: Vec<String>,
    /// Ids of this shard's runs.
    pub shard_run_ids: Vec<String>,
    /// Where it ran.
    pub provenance: Provenance,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    ///
    /// # Errors
    /// A missing or unreadable manifest, named.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("{} has no {MANIFEST}: not a sweep output folder", dir.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a manifest", path.display()))
    }

    /// Writes it to `dir/manifest.json`.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        write_atomic(&dir.join(MANIFEST), (serde_json::to_string_pretty(self)? + "\n").as_bytes())
    }
}

/// The scenario entries of loaded scenarios.
pub fn scenario_entries(scenarios: &[Scenario]) -> Vec<ScenarioEntry> {
    scenarios
        .iter()
        .map(|s| ScenarioEntry {
            name: s.name.clone(),
            path: std::fs::canonicalize(&s.path).unwrap_or_else(|_| s.path.clone()),
            hash: format!("{:016x}", s.hash),
        })
        .collect()
}

/// The per-shard section of `summary.json` for one shard: its provenance, wall time, run
/// counts and the timings of its runs.
pub fn shard_section(
    manifest: &Manifest,
    wall_time_s: Option<f64>,
    resumed: usize,
    runs: &[&StoredRun],
) -> Value {
    let timings: BTreeMap<&str, Value> = runs
        .iter()
        .map(|r| {
            (
                r.id.as_str(),
                json!({ "wall_time_s": r.record.wall_time_s, "plan_time_us": r.record.plan_time_s * 1e6 }),
            )
        })
        .collect();
    json!({
        "shard": manifest.shard,
        "git_revision": manifest.provenance.git_revision,
        "command_line": manifest.provenance.command_line,
        "machine": manifest.provenance.machine,
        "jobs": manifest.provenance.jobs,
        "started_utc": manifest.provenance.started_utc,
        "wall_time_s": wall_time_s,
        "runs": manifest.shard_run_ids.len(),
        "resumed": resumed,
        "timings": timings,
    })
}

/// What `merge` did.
#[derive(Clone, Debug)]
pub struct MergeOutcome {
    /// Runs in the merged sweep.
    pub runs: usize,
    /// Shards merged.
    pub shards: usize,
    /// Runs found in more than one shard (with equal results).
    pub duplicates: usize,
    /// Runs that failed (rows with their errors).
    pub failed: usize,
}

/// Merges the shard folders `inputs` into `out`.
///
/// # Errors
/// Shards of different harness versions, scenario files or run lists; missing runs (listed);
/// a run with different results in two shards; scenario files changed since; I/O errors.
pub fn merge(inputs: &[PathBuf], out: &Path) -> anyhow::Result<MergeOutcome> {
    if inputs.is_empty() {
        bail!("merge needs at least one shard folder");
    }
    let manifests: Vec<Manifest> = inputs.iter().map(|d| Manifest::read(d)).collect::<anyhow::Result<_>>()?;
    let first = &manifests[0];
    for (dir, m) in inputs.iter().zip(&manifests) {
        if m.harness_version != first.harness_version {
            bail!(
                "{} was made by harness {} and {} by harness {}; merge shards of one version",
                inputs[0].display(),
                first.harness_version,
                dir.display(),
                m.harness_version
            );
        }
        if m.scenarios != first.scenarios || m.filter != first.filter || m.run_ids != first.run_ids {
            bail!(
                "{} and {} were made from different scenario files, filters or run lists (scenario hashes {:?} against {:?})",
                inputs[0].display(),
                dir.display(),
                first.scenarios.iter().map(|s| &s.hash).collect::<Vec<_>>(),
                m.scenarios.iter().map(|s| &s.hash).collect::<Vec<_>>()
            );
        }
    }
    if first.harness_version != HARNESS_VERSION {
        bail!("the shards were made by harness {}, this is {HARNESS_VERSION}", first.harness_version);
    }
    // Every run, from the shard that has it; a run in two shards must agree.
    let mut found: BTreeMap<String, (usize, StoredRun)> = BTreeMap::new();
    let mut duplicates = 0;
    for (k, dir) in inputs.iter().enumerate() {
        for (id, run) in run_store::read_all(dir)? {
            if !first.run_ids.contains(&id) {
                continue;
            }
            match found.get(&id) {
                Some((j, other)) => {
                    if other.result_fingerprint() != run.result_fingerprint() {
                        bail!(
                            "run {id} ({}) has different results in {} and {}",
                            run.key,
                            inputs[*j].display(),
                            dir.display()
                        );
                    }
                    duplicates += 1;
                }
                None => {
                    found.insert(id, (k, run));
                }
            }
        }
    }
    let missing: Vec<&String> = first.run_ids.iter().filter(|id| !found.contains_key(*id)).collect();
    if !missing.is_empty() {
        let owner = |id: &String| {
            manifests.iter().zip(inputs).find(|(m, _)| m.shard_run_ids.contains(id)).map_or_else(
                || "a shard not given".to_string(),
                |(m, d)| format!("shard {} in {}", m.shard, d.display()),
            )
        };
        let list: Vec<String> = missing.iter().take(20).map(|id| format!("{id} ({})", owner(id))).collect();
        bail!(
            "{} of {} runs are missing: {}{}",
            missing.len(),
            first.run_ids.len(),
            list.join(", "),
            if missing.len() > 20 { ", ..." } else { "" }
        );
    }
    // The scenarios again, unchanged, and the same run list from them.
    let mut scenarios = Vec::new();
    for entry in &first.scenarios {
        let sc = Scenario::load(&entry.path)
            .with_context(|| format!("reloading scenario {} for the merge", entry.path.display()))?;
        if format!("{:016x}", sc.hash) != entry.hash {
            bail!(
                "{} changed since the shards ran (hash {:016x}, the shards used {})",
                entry.path.display(),
                sc.hash,
                entry.hash
            );
        }
        scenarios.push(sc);
    }
    let filter = match &first.filter {
        Some(f) => Filter::parse(f)?,
        None => Filter::default(),
    };
    let plans: Vec<RunPlan> = sweep::expand(&scenarios, &filter);
    let ids: Vec<&String> = plans.iter().map(|p| &p.id).collect();
    if ids != first.run_ids.iter().collect::<Vec<_>>() {
        bail!("the scenarios expand to another run list than the shards'; were they made by another build?");
    }
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(dir) = inputs.iter().find(|d| same(d, out)) {
        bail!("--out {} is one of the shards' folders; merge into another folder", dir.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    crate::output_dir::clear(out, None)?;
    std::fs::create_dir_all(out.join("series"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    let mut results = Vec::with_capacity(plans.len());
    for plan in plans {
        let (k, run) = found.remove(&plan.id).expect("checked above");
        let name = series_name(&plan);
        let from = inputs[k].join("series").join(&name);
        let bytes = std::fs::read(&from)
            .with_context(|| format!("run {}: cannot read {}", plan.id, from.display()))?;
        write_atomic(&out.join("series").join(&name), &bytes)?;
        run_store::store(out, &run)?;
        results.push((RunResult { plan, record: run.record.clone(), metrics: run.metrics.clone() }, k));
    }
    // The per-shard section: each shard's provenance and wall time, and the timings of the runs
    // it contributed.
    let mut shards = Vec::new();
    for (k, (dir, m)) in inputs.iter().zip(&manifests).enumerate() {
        let summary: Option<Value> = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let own = summary.as_ref().and_then(|s| s["shards"].as_array()).and_then(|a| a.first()).cloned();
        let wall = own.as_ref().and_then(|s| s["wall_time_s"].as_f64());
        let resumed = own.as_ref().and_then(|s| s["resumed"].as_u64()).unwrap_or(0) as usize;
        let stored: Vec<StoredRun> = results
            .iter()
            .filter(|(_, j)| *j == k)
            .map(|(r, _)| {
                StoredRun::new(&r.plan, scenarios[r.plan.scenario].hash, &r.record, r.metrics.as_ref())
            })
            .collect();
        shards.push(shard_section(m, wall, resumed, &stored.iter().collect::<Vec<_>>()));
    }
    let results: Vec<RunResult> = results.into_iter().map(|(r, _)| r).collect();
    let merged = Manifest {
        shard: Shard::WHOLE.to_string(),
        shard_run_ids: first.run_ids.clone(),
        provenance: Provenance::here(0),
        ..first.clone()
    };
    merged.write(out)?;
    crate::commands::sweep::write_outputs(out, &results, &scenarios, &first.scenario_errors, &shards)?;
    let failed = results.iter().filter(|r| r.metrics.is_none()).count();
    Ok(MergeOutcome { runs: results.len(), shards: inputs.len(), duplicates, failed })
}

/// A one-line description of a merge for the command line.
pub fn describe(o: &MergeOutcome, out: &Path) -> String {
    let dup =
        if o.duplicates > 0 { format!(" ({} runs found twice, equal)", o.duplicates) } else { String::new() };
    let failed = if o.failed > 0 { format!("; {} runs failed", o.failed) } else { String::new() };
    format!("merged {} runs from {} shards{dup} into {}{failed}", o.runs, o.shards, out.display())
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates_are_civil() {
        assert_eq!(super::utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc(1_797_206_399), "2026-12-13T23:59:59Z");
    }
}
