//! `harness merge`: the pieces of a sharded sweep put back together into exactly the results
//! an unsharded run would have (its timings and machines aside, which stay in the per-shard
//! sections). `merge` checks that the shards agree on their manifests, that every run of the
//! list is finished in some shard (else it names the missing ones), and that a run found in two
//! shards has the same result in both; then it reloads the scenarios (their hashes must not
//! have changed), expands the run list again, copies the series and run files, and returns the
//! results for `crate::report` to write. Does not: write tables.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::execute::{Finished, RunResult};
use super::manifest::{Manifest, Provenance};
use super::plan::{Filter, RunPlan, expand, series_name};
use super::shard::Shard;
use super::store::{self, HARNESS_VERSION, StoredRun, write_atomic};
use super::summary_file::{ShardSection, shard_section};
use crate::run::series_file::SeriesFormat;
use crate::scenario::Scenario;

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

/// A merged sweep: its results for the report, and what the merge did.
#[derive(Debug)]
pub struct Merged {
    /// The runs, scenarios and per-shard sections, as a sweep would have them.
    pub sweep: Finished,
    /// Counts for the command line.
    pub outcome: MergeOutcome,
}

/// The bytes of `plan`'s series in the shard folder `dir`; a missing file says so, and names the
/// file of the other format when the shard has that.
fn read_shard_series(dir: &Path, plan: &RunPlan) -> anyhow::Result<Vec<u8>> {
    let from = dir.join("series").join(series_name(plan));
    robot::files::read_bounded(&from, robot::files::MESH_LIMIT).map_err(|e| e.into_io()).with_context(|| {
        let other = SeriesFormat::ALL
            .into_iter()
            .filter(|f| *f != plan.series_format)
            .map(|f| from.with_extension(f.extension()))
            .find(|p| p.is_file());
        let hint = if let Some(other) = other {
            format!(
                " (the shard has {}: swept by an older harness, or with another --series)",
                other.display()
            )
        } else {
            String::new()
        };
        format!("run {}: cannot read {}{hint}", plan.id, from.display())
    })
}

/// Refuses shards whose runs' series are in different formats: each shard's `--series` over
/// the scenarios' `[sweep] series`, run by run (a shard given `--series parquet` and one given
/// nothing agree when the scenarios ask for Parquet).
fn same_series_formats(plans: &[RunPlan], inputs: &[PathBuf], manifests: &[Manifest]) -> anyhow::Result<()> {
    let formats = |m: &Manifest| -> Vec<SeriesFormat> {
        plans.iter().map(|p| m.series.unwrap_or(p.series_format)).collect()
    };
    let wanted = formats(&manifests[0]);
    if let Some((dir, _)) = inputs.iter().zip(manifests).find(|(_, m)| formats(m) != wanted) {
        bail!(
            "{} and {} wrote their runs' series in different formats (--series); sweep the shards with the same",
            inputs[0].display(),
            dir.display()
        );
    }
    Ok(())
}

/// Merges the shard folders `inputs` into `out` (manifest, run files, series); the caller writes
/// the tables from the returned results.
///
/// # Errors
/// Shards of different harness versions, scenario files, run lists or series formats; missing
/// runs (listed); a run with different results in two shards; scenario files changed since;
/// I/O errors.
pub fn merge(inputs: &[PathBuf], out: &Path) -> anyhow::Result<Merged> {
    if inputs.is_empty() {
        bail!("merge needs at least one shard folder");
    }
    let manifests: Vec<Manifest> = inputs.iter().map(|d| Manifest::read(d)).collect::<anyhow::Result<_>>()?;
    let first = &manifests[0];
    same_sweep(inputs, &manifests)?;
    // Every run, from the shard that has it; a run in two shards must agree.
    let (mut found, duplicates) = runs_of_shards(inputs, &manifests)?;
    // The scenarios again, unchanged, and the same run list from them.
    let scenarios = unchanged_scenarios(first)?;
    let filter = match &first.filter {
        Some(f) => Filter::parse(f)?,
        None => Filter::default(),
    };
    let mut plans: Vec<RunPlan> = expand(&scenarios, &filter);
    same_series_formats(&plans, inputs, &manifests)?;
    super::plan::set_series_format(&mut plans, first.series);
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
    super::output_dir::clear(out, None)?;
    std::fs::create_dir_all(out.join("series"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    let results = copy_runs(inputs, out, plans, &mut found)?;
    let shards = shard_sections(inputs, &manifests, &results, &scenarios);
    let results: Vec<RunResult> = results.into_iter().map(|(r, _)| r).collect();
    let merged = Manifest {
        shard: Shard::WHOLE.to_string(),
        shard_run_ids: first.run_ids.clone(),
        provenance: Provenance::here(0),
        ..first.clone()
    };
    merged.write(out)?;
    let failed = results.iter().filter(|r| r.metrics.is_none()).count();
    let outcome = MergeOutcome { runs: results.len(), shards: inputs.len(), duplicates, failed };
    let sweep =
        Finished { results, scenarios, scenario_errors: first.scenario_errors.clone(), shards, lock: None };
    Ok(Merged { sweep, outcome })
}

/// Every run by id, with the index of the shard it came from.
type Found = BTreeMap<String, (usize, StoredRun)>;

/// The shards are of one sweep: one harness version (this one), the same scenario files,
/// filter and run list.
fn same_sweep(inputs: &[PathBuf], manifests: &[Manifest]) -> anyhow::Result<()> {
    let first = &manifests[0];
    let mut count = None;
    for (dir, m) in inputs.iter().zip(manifests) {
        // A shard the manifest names as no shard (5/2, 0/3) or of another split.
        let shard: Shard =
            m.shard.parse().map_err(|e: String| anyhow::anyhow!("{}: manifest.json: {e}", dir.display()))?;
        if *count.get_or_insert(shard.count) != shard.count {
            bail!(
                "{} is shard {} and {} one of {}: merge shards of one split",
                dir.display(),
                m.shard,
                inputs[0].display(),
                count.unwrap_or(0)
            );
        }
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
    Ok(())
}

/// Every run of the sweep from the shard that has it (its index), and how many were found
/// twice; a run in two shards must have the same results, and none may be missing (the
/// missing ones are listed with the shard that should have them).
fn runs_of_shards(inputs: &[PathBuf], manifests: &[Manifest]) -> anyhow::Result<(Found, usize)> {
    let first = &manifests[0];
    let mut found: BTreeMap<String, (usize, StoredRun)> = BTreeMap::new();
    let mut duplicates = 0;
    for (k, dir) in inputs.iter().enumerate() {
        for (id, run) in store::read_all(dir)? {
            if !first.run_ids.contains(&id) {
                continue;
            }
            // A run file another harness wrote (copied in by hand) is not this sweep's result.
            if run.harness_version != first.harness_version {
                bail!(
                    "{}: run {id} ({}) was made by harness {}, the shard by {}; run it again (--resume) rather than merge it",
                    store::run_path(dir, &id).display(),
                    run.key,
                    run.harness_version,
                    first.harness_version
                );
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
    Ok((found, duplicates))
}

/// The sweep's scenario files loaded again, each still of the hash the shards ran.
fn unchanged_scenarios(first: &Manifest) -> anyhow::Result<Vec<Scenario>> {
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
    Ok(scenarios)
}

/// Copies every run's file and series into `out` (each series checked against its run
/// file's checksum), in plan order, with the index of the shard it came from.
fn copy_runs(
    inputs: &[PathBuf],
    out: &Path,
    plans: Vec<RunPlan>,
    found: &mut Found,
) -> anyhow::Result<Vec<(RunResult, usize)>> {
    let mut results = Vec::with_capacity(plans.len());
    for plan in plans {
        let (k, run) = found.remove(&plan.id).expect("checked above");
        let name = series_name(&plan);
        let bytes = read_shard_series(&inputs[k], &plan)?;
        if !run.series_checksum.is_empty() && run.series_checksum != store::series_checksum(&bytes) {
            bail!(
                "{}: the series of {} does not match its run file's checksum (truncated, edited or damaged since the shard wrote it); run the shard again with --resume",
                inputs[k].join("series").join(&name).display(),
                plan.key
            );
        }
        write_atomic(&out.join("series").join(&name), &bytes)?;
        store::store(out, &run)?;
        results.push((RunResult { plan, record: run.record.clone(), metrics: run.metrics.clone() }, k));
    }
    Ok(results)
}

/// The per-shard sections of the merged summary: each shard's provenance and wall time, and
/// the timings of the runs it contributed.
fn shard_sections(
    inputs: &[PathBuf],
    manifests: &[Manifest],
    results: &[(RunResult, usize)],
    scenarios: &[Scenario],
) -> Vec<ShardSection> {
    let mut shards = Vec::new();
    for (k, (dir, m)) in inputs.iter().zip(manifests).enumerate() {
        // A shard that stopped before its summary has no wall time; its runs are all there.
        let summary = super::summary_file::SweepSummary::read(dir).ok();
        let own = summary.as_ref().and_then(super::summary_file::SweepSummary::own_shard);
        let wall = own.and_then(|s| s.wall_time_s);
        let resumed = own.map_or(0, |s| s.resumed);
        let stored: Vec<StoredRun> = results
            .iter()
            .filter(|(_, j)| *j == k)
            .map(|(r, _)| {
                StoredRun::new(&r.plan, scenarios[r.plan.scenario].hash, &r.record, r.metrics.as_ref())
            })
            .collect();
        shards.push(shard_section(m, wall, resumed, &stored.iter().collect::<Vec<_>>()));
    }
    shards
}

/// A one-line description of a merge for the command line.
pub fn describe(o: &MergeOutcome, out: &Path) -> String {
    let dup =
        if o.duplicates > 0 { format!(" ({} runs found twice, equal)", o.duplicates) } else { String::new() };
    let failed = if o.failed > 0 { format!("; {} runs failed", o.failed) } else { String::new() };
    format!("merged {} runs from {} shards{dup} into {}{failed}", o.runs, o.shards, out.display())
}
