//! `harness sweep`: every scenario of a folder (or one file), every run, the tables.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::Context;

use crate::scenario::Scenario;
use crate::sweep::{self, ExecuteOptions, Filter};
use crate::tables;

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
}

/// The outcome: counts for the exit code and the final message.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// Runs done.
    pub runs: usize,
    /// Runs that failed.
    pub failed_runs: usize,
    /// Scenario files that could not be loaded (their messages were printed).
    pub failed_scenarios: usize,
    /// Whether Ctrl-C stopped the sweep early.
    pub interrupted: bool,
    /// Wall time [s].
    pub wall_time_s: f64,
}

/// Loads, expands, runs and writes `runs.csv`, `table5.csv`, `table5.md`, `summary.json`
/// and `series/` into `args.out`. A scenario that does not load, and a run that fails, are
/// reported and the rest still runs.
///
/// # Errors
/// No scenario files, a bad filter, or unwritable outputs.
pub fn sweep(args: &SweepArgs) -> anyhow::Result<SweepOutcome> {
    let started = Instant::now();
    let filter = match &args.filter {
        Some(f) => Filter::parse(f)?,
        None => Filter::default(),
    };
    let files = sweep::scenario_files(&args.target)?;
    let mut scenarios = Vec::new();
    let mut scenario_errors = Vec::new();
    for f in &files {
        match Scenario::load(f) {
            Ok(s) => scenarios.push(s),
            Err(e) => {
                let message = format!("{e:#}").replace('\n', " ");
                eprintln!("harness: scenario skipped: {message}");
                scenario_errors.push(message);
            }
        }
    }
    let plans = sweep::expand(&scenarios, &filter);
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        // A second sweep in the same process keeps the first handler; that is fine.
        let _ = ctrlc::set_handler(move || {
            eprintln!("\nharness: interrupted; finishing the runs in progress, then writing what is done");
            stop.store(true, Ordering::Relaxed);
        });
    }
    let options = ExecuteOptions {
        jobs: args.jobs,
        out: args.out.clone(),
        progress: args.progress,
        stop: Arc::clone(&stop),
    };
    let results = sweep::execute(&plans, &scenarios, &options)?;
    write_outputs(
        &args.out,
        &results,
        &scenarios,
        &scenario_errors,
        args.jobs,
        started.elapsed().as_secs_f64(),
    )?;
    Ok(SweepOutcome {
        runs: results.len(),
        failed_runs: results.iter().filter(|r| r.record.error.is_some()).count(),
        failed_scenarios: scenario_errors.len(),
        interrupted: stop.load(Ordering::Relaxed),
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

fn write_outputs(
    out: &Path,
    results: &[sweep::RunResult],
    scenarios: &[Scenario],
    scenario_errors: &[String],
    jobs: usize,
    wall_time_s: f64,
) -> anyhow::Result<()> {
    tables::write_runs_csv(&out.join("runs.csv"), results, scenarios)?;
    tables::write_table5(&out.join("table5.csv"), &out.join("table5.md"), results, scenarios)?;
    let summary = tables::summary(results, scenarios, scenario_errors, jobs, wall_time_s);
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
