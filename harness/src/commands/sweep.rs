//! `harness sweep`: the sweep (`crate::sweep::runner`), its tables (`crate::report`), the
//! figures with `--plot`, and the exit status (1 when a run failed, unless
//! `--allow-failures`, when a run carries a mark of `--fail-on`, or the sweep was
//! interrupted; 2 when a scenario file was refused).

use anyhow::anyhow;

use super::Failure;
/// The `--series` argument's type.
pub use crate::run::series_file::SeriesFormat;
use crate::sweep::runner::{self, SweepArgs};

/// `--list`: the run ids (of the shard) and their count.
///
/// # Errors
/// Exit 2: no scenario files, a bad filter, a plan without runs.
pub fn list(args: &SweepArgs) -> Result<String, Failure> {
    runner::list(args).map_err(|e| (2, e))
}

/// Runs the sweep, writes its tables (and figures with `plot`), and returns the final line.
///
/// # Errors
/// Exit 2 for bad input or refused scenario files, 1 for failed runs (without
/// `allow_failures`) or an interruption; every output is written first.
pub fn sweep(
    args: &SweepArgs,
    plot: bool,
    svg: bool,
    allow_failures: bool,
    fail_on: &[super::fail_on::FailOn],
) -> Result<String, Failure> {
    let input = |e: anyhow::Error| (2, e);
    let (o, finished) = runner::sweep(args).map_err(input)?;
    crate::report::write_outputs(&args.out, &finished).map_err(input)?;
    let figures = if plot || svg {
        let n = crate::report::figures::plot(&args.out, svg).map_err(input)?;
        format!("; {n} figure files and {}", args.out.join("index.html").display())
    } else {
        String::new()
    };
    let resumed = if o.resumed > 0 { format!(" ({} resumed)", o.resumed) } else { String::new() };
    let text = format!(
        "{} runs{resumed}, {} failed, {} scenario files skipped{} in {:.1} s with {} jobs; tables in {}{figures}",
        o.runs,
        o.failed_runs,
        o.failed_scenarios,
        if o.interrupted { " (interrupted)" } else { "" },
        o.wall_time_s,
        args.jobs,
        args.out.join("table5.md").display(),
    );
    if o.failed_scenarios > 0 {
        return Err((2, anyhow!("{text}; scenario files were refused (see above)")));
    }
    if o.interrupted {
        return Err((1, anyhow!("{text}; interrupted: resume with --resume")));
    }
    if o.failed_runs > 0 && !allow_failures {
        return Err((1, anyhow!("{text}; runs failed (their rows say why; --allow-failures exits 0)")));
    }
    if let Some(why) = super::fail_on::offending(&finished.results, fail_on) {
        return Err((1, anyhow!("{text}; {why}")));
    }
    Ok(text)
}
