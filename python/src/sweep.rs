//! `sweep` and `tune`: `harness sweep` and `harness tune` into a folder, their files written
//! there exactly as the CLI writes them (the Python side reads them back as DataFrames:
//! `cpharness.sweep`, `cpharness.tune`).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use harness::run::series_file::SeriesFormat;
use harness::sweep::execute::OnRun;
use harness::sweep::runner::{self, SweepArgs};
use pyo3::prelude::*;

use crate::errors::to_py;
use crate::interrupt::interruptible;

/// `progress(done, total, failed)` called after every finished run, with the GIL; an exception
/// it raises is printed once and the sweep goes on (a display must not end a sweep).
fn on_run(progress: Option<Py<PyAny>>) -> Option<OnRun> {
    let callback = Arc::new(progress?);
    Some(OnRun(Arc::new(move |done, total, failed| {
        Python::attach(|py| {
            if let Err(e) = callback.bind(py).call1((done, total, failed)) {
                e.print(py);
            }
        });
    })))
}

/// Runs the sweep of `target` (a scenario file or a folder of them) into `out` with `jobs`
/// worker threads (default: every core), `filter` as `harness sweep --filter`, figures (PNG)
/// and index.html with `plot`, SVG beside them with `svg`, the series as `series` (`parquet`
/// or `csv`; default the scenarios'); `progress(done, total, failed)` is called after every run (the
/// CLI's bar on stderr with `bar`). Returns the outcome (runs, failed runs, refused scenario
/// files, wall time). Failed runs do not raise: their rows say why. Ctrl-C stops it as the
/// CLI's does (the runs in progress finish, everything finished is written) and raises
/// KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (target, out, *, jobs = None, filter = None, plot = false, svg = false, series = None, progress = None, bar = false))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_into<'py>(
    py: Python<'py>,
    target: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    filter: Option<String>,
    plot: bool,
    svg: bool,
    series: Option<String>,
    progress: Option<Py<PyAny>>,
    bar: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let series = match series.as_deref() {
        None => None,
        Some(name) => Some(SeriesFormat::named(name).ok_or_else(|| {
            crate::errors::harness_error(format!("series: \"parquet\" or \"csv\", not {name:?}"))
        })?),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let jobs = harness::commands::jobs_or_cores(jobs).max(1);
    let args = SweepArgs {
        filter,
        progress: bar,
        stop: Some(Arc::clone(&stop)),
        on_run: on_run(progress),
        series,
        ..SweepArgs::new(target, out, jobs)
    };
    let done = interruptible(py, &stop, || -> anyhow::Result<serde_json::Value> {
        let (o, finished) = runner::sweep(&args)?;
        harness::report::write_outputs(&args.out, &finished)?;
        let figures = if plot || svg { harness::report::figures::plot(&args.out, svg)? } else { 0 };
        Ok(serde_json::json!({
            "runs": o.runs,
            "resumed": o.resumed,
            "failed_runs": o.failed_runs,
            "failed_scenarios": o.failed_scenarios,
            "scenario_errors": finished.scenario_errors,
            "interrupted": o.interrupted,
            "wall_time_s": o.wall_time_s,
            "jobs": jobs,
            "figures": figures,
            "out": args.out.display().to_string(),
        }))
    })?;
    let outcome = done.map_err(|e| to_py(&e))?;
    Ok(pythonize::pythonize(py, &outcome)?)
}

/// Runs `harness tune FILE --out OUT` (`trials` overriding the file's, `jobs` threads,
/// `resume` continuing the journal in `out`); returns the outcome (`status`: `done`,
/// `no_feasible`, `left_to_others` or `interrupted`, and its message). Ctrl-C stops it after
/// the trials in progress and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (file, out, *, trials = None, jobs = None, resume = false, progress = false))]
pub fn tune_into<'py>(
    py: Python<'py>,
    file: PathBuf,
    out: PathBuf,
    trials: Option<usize>,
    jobs: Option<usize>,
    resume: bool,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Arc::new(AtomicBool::new(false));
    let args = harness::tune::TuneArgs {
        file,
        out,
        trials,
        resume,
        worker: "python".into(),
        jobs: harness::commands::jobs_or_cores(jobs).max(1),
        progress,
        stop: Some(Arc::clone(&stop)),
    };
    let outcome = interruptible(py, &stop, || harness::tune::tune(&args))?.map_err(|e| to_py(&e))?;
    let (status, message) = match outcome {
        harness::tune::TuneOutcome::Done { message } => ("done", message),
        harness::tune::TuneOutcome::NoFeasible { message } => ("no_feasible", message),
        harness::tune::TuneOutcome::LeftToOthers { message } => ("left_to_others", message),
        harness::tune::TuneOutcome::Interrupted => ("interrupted", "interrupted".to_string()),
    };
    let v = serde_json::json!({"status": status, "message": message, "out": args.out.display().to_string()});
    Ok(pythonize::pythonize(py, &v)?)
}
