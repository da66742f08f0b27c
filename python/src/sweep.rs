//! `sweep`: `harness sweep` into a folder, its tables written there exactly as the CLI writes
//! them (the Python side reads them back as DataFrames: `cpharness.sweep`).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use harness::sweep::runner::{self, SweepArgs};
use pyo3::prelude::*;

use crate::errors::to_py;
use crate::interrupt::interruptible;

/// Runs the sweep of `target` (a scenario file or a folder of them) into `out` with `jobs`
/// worker threads (default: every core), `filter` as `harness sweep --filter`, figures and
/// index.html with `plot`; returns the outcome (runs, failed runs, refused scenario files,
/// wall time). Failed runs do not raise: their rows say why. Ctrl-C stops it as the CLI's
/// does (the runs in progress finish, everything finished is written) and raises
/// KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (target, out, *, jobs = None, filter = None, plot = false, progress = false))]
pub fn sweep_into<'py>(
    py: Python<'py>,
    target: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    filter: Option<String>,
    plot: bool,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let stop = Arc::new(AtomicBool::new(false));
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let args =
        SweepArgs { filter, progress, stop: Some(Arc::clone(&stop)), ..SweepArgs::new(target, out, jobs) };
    let done = interruptible(py, &stop, || -> anyhow::Result<serde_json::Value> {
        let (o, finished) = runner::sweep(&args)?;
        harness::report::write_outputs(&args.out, &finished)?;
        let figures = if plot { harness::report::figures::plot(&args.out)? } else { 0 };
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
