//! A sweep from start to finish but for its tables: the scenario files loaded (refusals
//! reported), expanded and filtered (an empty plan is an error), the shard selected, the
//! output folder cleared (or, with `--resume`, the finished runs taken from it), the manifest
//! written, the runs executed, and the results handed back for `crate::report` to write;
//! `--list` prints the plan instead.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::bail;

use super::execute::{self, ExecuteOptions, Finished, RunResult};
use super::manifest::{Manifest, Provenance, scenario_entries};
use super::plan::{self, Filter, RunPlan};
use super::shard::{self, Shard};
use super::store::{self, HARNESS_VERSION, StoredRun};
use super::summary_file::shard_section;
use crate::run::series_file::SeriesFormat;
use crate::scenario::Scenario;

/// What `harness sweep` was asked to do.
#[derive(Clone, Debug)]
pub struct SweepArgs {
    /// Scenario file or folder.
    pub target: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Run filter (`key=pattern,...`).
    pub filter: Option<String>,
    /// Show the progress bar.
    pub progress: bool,
    /// The shard to run (`Shard::WHOLE` for all).
    pub shard: Shard,
    /// Skip the runs already complete in `out`.
    pub resume: bool,
    /// Set from outside to stop the sweep as Ctrl-C does (the runs in progress finish, the
    /// rest are not started, everything finished is written). `None`: the sweep installs a
    /// Ctrl-C handler of its own (the CLI); the Python package passes its flag and keeps
    /// SIGINT to Python.
    pub stop: Option<Arc<AtomicBool>>,
    /// Told after every finished run (the Python package's progress display).
    pub on_run: Option<super::execute::OnRun>,
    /// `--series`: the file format of every run's series, over the scenarios' `[sweep] series`.
    pub series: Option<SeriesFormat>,
}

impl SweepArgs {
    /// A whole, fresh sweep of `target` into `out`.
    pub fn new(target: PathBuf, out: PathBuf, jobs: usize) -> Self {
        Self {
            target,
            out,
            jobs,
            filter: None,
            progress: false,
            shard: Shard::WHOLE,
            resume: false,
            stop: None,
            on_run: None,
            series: None,
        }
    }
}

/// The outcome: counts for the exit code and the final message.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// Runs in this shard (done, resumed, failed or interrupted).
    pub runs: usize,
    /// Runs taken from a previous, killed or finished, sweep in the same folder (`--resume`).
    pub resumed: usize,
    /// Runs that failed.
    pub failed_runs: usize,
    /// Scenario files that could not be loaded (their messages were printed).
    pub failed_scenarios: usize,
    /// Whether Ctrl-C stopped the sweep early.
    pub interrupted: bool,
    /// Wall time [s].
    pub wall_time_s: f64,
}

struct Loaded {
    scenarios: Vec<Scenario>,
    scenario_errors: Vec<String>,
    all: Vec<RunPlan>,
}

fn load(args: &SweepArgs, report: bool) -> anyhow::Result<Loaded> {
    let filter = match &args.filter {
        Some(f) => Filter::parse(f)?,
        None => Filter::default(),
    };
    let files = execute::scenario_files(&args.target)?;
    let mut scenarios = Vec::new();
    let mut scenario_errors = Vec::new();
    for f in &files {
        match Scenario::load(f) {
            // A tune file's runs are the trials of `harness tune`; a folder sweep leaves it
            // out (it can still be swept on its own, by name).
            Ok(s) if s.file.tune.is_some() && args.target.is_dir() => {
                if report {
                    eprintln!(
                        "harness: note: {} has a [tune] table; a folder sweep leaves it out (harness tune {0})",
                        f.display()
                    );
                }
            }
            Ok(s) => {
                if report {
                    for w in &s.warnings {
                        eprintln!("harness: warning: {w}");
                    }
                }
                scenarios.push(s);
            }
            Err(e) => {
                let message = crate::scenario::excerpt(&format!("{e:#}"));
                if report {
                    eprintln!("harness: scenario skipped: {message}");
                }
                scenario_errors.push(message);
            }
        }
    }
    let all = plan::expand(&scenarios, &filter);
    if all.is_empty() {
        // Nothing to run is an error, not an empty success, and the folder is left as it was.
        if scenarios.is_empty() {
            if files.len() == 1 {
                bail!("no runs: the scenario file {} was refused (see above)", files[0].display());
            }
            bail!(
                "no runs: none of the {} scenario files in {} loaded (see above)",
                files.len(),
                args.target.display()
            );
        }
        let unfiltered = plan::expand(&scenarios, &Filter::default()).len();
        match &args.filter {
            Some(f) => bail!(
                "--filter {f:?} matches none of the {unfiltered} runs of {}; nothing was run or written",
                args.target.display()
            ),
            None => bail!("the scenarios of {} expand to no runs", args.target.display()),
        }
    }
    Ok(Loaded { scenarios, scenario_errors, all })
}

/// `--list`: the run ids and keys of the sweep (or of its shard) and their count, without
/// running anything.
///
/// # Errors
/// No scenario files or a bad filter.
pub fn list(args: &SweepArgs) -> anyhow::Result<String> {
    let l = load(args, true)?;
    let total = l.all.len();
    let mine = shard::select(l.all, &l.scenarios, args.shard);
    let mut text: String = mine.iter().map(|p| format!("{} {}\n", p.id, p.key)).collect();
    if args.shard == Shard::WHOLE {
        text.push_str(&format!("{total} runs"));
    } else {
        text.push_str(&format!("{} runs in shard {} of {total} runs", mine.len(), args.shard));
    }
    Ok(text)
}

/// Loads, expands, runs (this shard's runs, skipping those complete in `out` with
/// `resume`) and writes `manifest.json` (first), `runs/` and `series/` into `args.out`; returns
/// the outcome and the results, whose tables the caller writes (`crate::report`). A scenario
/// that does not load, and a run that fails, are reported and the rest still runs.
///
/// # Errors
/// No scenario files, a bad filter, or unwritable outputs.
pub fn sweep(args: &SweepArgs) -> anyhow::Result<(SweepOutcome, Finished)> {
    let started = Instant::now();
    // A file-size limit (`ulimit -f`) then fails a write with EFBIG, which the store reports,
    // instead of killing the sweep with SIGXFSZ (blocked here, before the workers start: they
    // inherit the mask).
    let _ = nix::sys::signal::SigSet::from(nix::sys::signal::Signal::SIGXFSZ).thread_block();
    let Loaded { scenarios, scenario_errors, all } = load(args, true)?;
    let run_ids: Vec<String> = all.iter().map(|p| p.id.clone()).collect();
    let mut plans = shard::select(all, &scenarios, args.shard);
    let lock = super::output_dir::lock(&args.out, "harness sweep")?;
    // A resumed sweep keeps the --series its folder was swept with, unless given another.
    let series = match args.series {
        None if args.resume => Manifest::read(&args.out).ok().and_then(|m| m.series),
        given => given,
    };
    plan::set_series_format(&mut plans, series);
    // One sweep per folder: the previous sweep's outputs go (with --resume, but for the run
    // files and series of the runs this sweep reuses).
    if args.resume {
        let ids: std::collections::BTreeSet<String> = plans.iter().map(|p| p.id.clone()).collect();
        let series: std::collections::BTreeSet<String> = plans.iter().map(plan::series_name).collect();
        super::output_dir::clear(&args.out, Some((&ids, &series)))?;
    } else {
        super::output_dir::clear(&args.out, None)?;
    }
    let manifest = Manifest {
        harness_version: HARNESS_VERSION.to_string(),
        target: args.target.clone(),
        filter: args.filter.clone(),
        series,
        scenarios: scenario_entries(&scenarios),
        scenario_errors: scenario_errors.clone(),
        shard: args.shard.to_string(),
        run_ids,
        shard_run_ids: plans.iter().map(|p| p.id.clone()).collect(),
        provenance: Provenance::here(args.jobs),
    };
    manifest.write(&args.out)?;

    // Runs already complete in the folder (same key, scenario hash and harness version).
    let mut done: Vec<Option<RunResult>> = vec![None; plans.len()];
    if args.resume {
        for (slot, plan) in done.iter_mut().zip(&plans) {
            match store::load_complete(&args.out, plan, scenarios[plan.scenario].hash) {
                store::Stored::Complete(run) => {
                    let run = *run;
                    *slot = Some(RunResult { plan: plan.clone(), record: run.record, metrics: run.metrics });
                }
                store::Stored::Altered(path, why) => {
                    eprintln!("harness: resume: {} {why}: running {} again", path.display(), plan.key)
                }
                store::Stored::Missing => {}
            }
        }
    }
    let resumed = done.iter().filter(|d| d.is_some()).count();
    let todo: Vec<RunPlan> =
        plans.iter().zip(&done).filter(|(_, d)| d.is_none()).map(|(p, _)| p.clone()).collect();
    if args.resume && args.progress {
        eprintln!("harness: resuming: {resumed} runs already complete, {} to run", todo.len());
    }

    let stop =
        execute::stop_flag(args.stop.as_ref(), "finishing the runs in progress, then writing what is done");
    let options = ExecuteOptions {
        jobs: args.jobs,
        out: args.out.clone(),
        progress: args.progress,
        stop: Arc::clone(&stop),
        on_run: args.on_run.clone(),
    };
    let fresh = execute::execute(&todo, &scenarios, &options)?;
    let mut results: Vec<RunResult> = done.into_iter().flatten().chain(fresh).collect();
    results.sort_by(|a, b| a.plan.key.cmp(&b.plan.key));
    let wall_time_s = started.elapsed().as_secs_f64();
    let stored: Vec<StoredRun> = results
        .iter()
        .filter(|r| !r.record.interrupted)
        .map(|r| StoredRun::new(&r.plan, scenarios[r.plan.scenario].hash, &r.record, r.metrics.as_ref()))
        .collect();
    let section = shard_section(&manifest, Some(wall_time_s), resumed, &stored.iter().collect::<Vec<_>>());
    let outcome = SweepOutcome {
        runs: results.len(),
        resumed,
        failed_runs: results.iter().filter(|r| r.record.error.is_some()).count(),
        failed_scenarios: scenario_errors.len(),
        interrupted: stop.load(Ordering::Relaxed),
        wall_time_s,
    };
    Ok((outcome, Finished { results, scenarios, scenario_errors, shards: vec![section], lock: Some(lock) }))
}
