//! Execution: the planned runs in parallel (rayon; each run single-threaded and
//! deterministic), each written to the store as soon as it finishes, with a progress bar and
//! Ctrl-C that stops starting new runs. Does not: choose the runs (`super::plan`) or write
//! tables (`crate::report`).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, bail};
use rayon::prelude::*;

use super::plan::{RunPlan, series_name};
use crate::run::closed_loop::RunRecord;
use crate::run::metrics::Metrics;
use crate::run::pipeline;
use crate::scenario::Scenario;

/// A finished (or failed, or skipped) run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// What was run.
    pub plan: RunPlan,
    /// The record (samples dropped after writing the series).
    pub record: RunRecord,
    /// Its metrics (`None` when it failed: a failed run has none).
    pub metrics: Option<Metrics>,
}

/// A finished sweep (or merge): its runs in key order, the scenarios they come from, the
/// scenario files that were refused, and one provenance section per shard that ran them;
/// everything `crate::report` writes.
#[derive(Debug)]
pub struct Finished {
    /// Every run, in key order.
    pub results: Vec<RunResult>,
    /// The scenarios that loaded.
    pub scenarios: Vec<Scenario>,
    /// Messages of the scenario files that did not load.
    pub scenario_errors: Vec<String>,
    /// The per-shard sections of `summary.json`.
    pub shards: Vec<super::summary_file::ShardSection>,
    /// The hold on the output folder, kept until the tables are written (`None`: the caller
    /// holds it, or nobody writes).
    pub lock: Option<super::output_dir::OutLock>,
}

/// Told after every finished run: how many are done, of how many, and how many failed (the
/// Python package's progress display in a notebook).
#[derive(Clone)]
pub struct OnRun(pub Arc<dyn Fn(usize, usize, usize) + Send + Sync>);

impl std::fmt::Debug for OnRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("OnRun")
    }
}

/// Options of [`execute`].
#[derive(Clone, Debug)]
pub struct ExecuteOptions {
    /// Worker threads.
    pub jobs: usize,
    /// Where `series/` goes.
    pub out: PathBuf,
    /// Show a progress bar.
    pub progress: bool,
    /// Set to stop starting new runs (Ctrl-C).
    pub stop: Arc<AtomicBool>,
    /// Told after every finished run.
    pub on_run: Option<OnRun>,
}

/// The flag that stops a sweep or a tune after the work in progress: the caller's (the Python
/// package keeps Ctrl-C for Python), or one set by a Ctrl-C handler that says `interrupted`
/// (the CLI). A second handler in the same process is refused and the first kept: that is fine.
pub fn stop_flag(given: Option<&Arc<AtomicBool>>, interrupted: &'static str) -> Arc<AtomicBool> {
    if let Some(stop) = given {
        return Arc::clone(stop);
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let _ = ctrlc::set_handler(move || {
        eprintln!("\nharness: interrupted; {interrupted}");
        flag.store(true, Ordering::Relaxed);
        crate::external::interrupt::request();
    });
    stop
}

/// Runs every plan in parallel; each run's series, then its run file (`run_store`), is written
/// atomically as soon as it finishes, so that a killed sweep keeps every finished run. Runs
/// not started because of `stop` come back failed with "interrupted" and are not stored.
///
/// # Errors
/// When the thread pool or the series folder cannot be created.
pub fn execute(
    plans: &[RunPlan],
    scenarios: &[Scenario],
    options: &ExecuteOptions,
) -> anyhow::Result<Vec<RunResult>> {
    let series_dir = options.out.join("series");
    std::fs::create_dir_all(&series_dir)
        .with_context(|| format!("cannot create {}", series_dir.display()))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(options.jobs.max(1)).build()?;
    let bar = if options.progress {
        indicatif::ProgressBar::new(plans.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} runs, {msg}, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message("0 failed");
    let (failed, finished, unstored) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0));
    let first_unstored = std::sync::Mutex::new(None::<String>);
    let results = pool.install(|| {
        plans
            .par_iter()
            .map(|plan| {
                let sc = &scenarios[plan.scenario];
                let key = plan.run_key();
                let (record, metrics) = if options.stop.load(Ordering::Relaxed) {
                    let record = RunRecord {
                        error: Some("interrupted before it started".into()),
                        interrupted: true,
                        ..RunRecord::default()
                    };
                    (record, None)
                } else {
                    // Ctrl-C stops the sweep from starting runs; the runs in progress finish.
                    match pipeline::prepare(sc, &key) {
                        Ok(run) => run.execute(&AtomicBool::new(false)),
                        Err(e) => (RunRecord { error: Some(format!("{e:#}")), ..RunRecord::default() }, None),
                    }
                };
                let mut record = record;
                if !record.interrupted
                    && let Err(e) = store_run(plan, sc, &record, metrics.as_ref(), &options.out)
                {
                    // A full disk (or a file-size limit) keeps failing: no new run starts,
                    // and the sweep ends with the count of runs it could not keep.
                    if unstored.fetch_add(1, Ordering::Relaxed) == 0 {
                        eprintln!("\nharness: {e}; no new runs start (the runs written before are kept)");
                        *first_unstored.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.clone());
                    }
                    options.stop.store(true, Ordering::Relaxed);
                    record.warnings.push(e);
                }
                record.samples = Vec::new();
                if record.error.is_some() {
                    let n = failed.fetch_add(1, Ordering::Relaxed) + 1;
                    bar.set_message(format!("{n} failed"));
                }
                bar.inc(1);
                if let Some(OnRun(tell)) = &options.on_run {
                    let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    tell(n, plans.len(), failed.load(Ordering::Relaxed));
                }
                RunResult { plan: plan.clone(), record, metrics }
            })
            .collect::<Vec<_>>()
    });
    bar.finish();
    let lost = unstored.load(Ordering::Relaxed);
    if lost > 0 {
        let why = first_unstored.into_inner().unwrap_or_else(|p| p.into_inner()).unwrap_or_default();
        let kept = results.iter().filter(|r| !r.record.interrupted).count() - lost;
        bail!(
            "{lost} finished runs could not be written to {} ({why}), {kept} were, and no new run started after the first failure; free space (or move what is in the way) and run again with --resume (it runs what is not kept)",
            options.out.display()
        );
    }
    Ok(results)
}

/// Writes a finished run's series, then its run file (a run file means a complete run).
///
/// # Errors
/// What could not be written, with the path.
fn store_run(
    plan: &RunPlan,
    sc: &Scenario,
    record: &RunRecord,
    metrics: Option<&Metrics>,
    out: &Path,
) -> Result<(), String> {
    let path = out.join("series").join(series_name(plan));
    let tick = if sc.family_of(&plan.layout).is_some() {
        crate::run::series::FAMILY_SERIES_TICK_S
    } else {
        crate::run::series::SERIES_TICK_S
    };
    let bytes = crate::run::series_file::series_bytes(plan.series_format, record, tick)
        .and_then(|bytes| super::store::write_atomic(&path, &bytes).map(|()| bytes))
        .map_err(|e| format!("series not written: {e:#}"))?;
    let stored = super::store::StoredRun::new(plan, sc.hash, record, metrics).with_series(&bytes);
    super::store::store(out, &stored).map_err(|e| format!("run file not written: {e:#}"))
}

/// The scenario files of `target`: the file itself, or every `*.toml` directly in the folder
/// (not its subfolders, which hold robots, obstacles and the CI subset), sorted by name.
///
/// # Errors
/// A missing target or a folder without scenarios.
pub fn scenario_files(target: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if target.is_file() {
        return Ok(vec![target.to_owned()]);
    }
    let entries = std::fs::read_dir(target).with_context(|| format!("cannot read {}", target.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        // Not only regular files: a FIFO or a device named `*.toml` is refused by the load,
        // with its reason, rather than skipped without a word.
        .filter(|p| !p.is_dir() && p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no scenario files (*.toml) in {}", target.display());
    }
    Ok(files)
}
