//! Tables of runs made one by one: `cpharness.table5(runs)` and its kin write the very files a
//! sweep writes (runs.csv, segments.csv, table5.csv, cycles.csv, stats.csv, summary.json) for
//! any list of `Run`s, by the report's own writer; the runs are grouped by their scenario
//! (runs of one scenario's text share it), and named as the sweep names them.

use std::path::PathBuf;

use harness::sweep::execute::Finished;
use pyo3::prelude::*;

use crate::errors::{harness_error, to_py};
use crate::run::Run;

/// Writes the sweep's tables of `runs` into `out`.
#[pyfunction]
pub fn write_tables(py: Python<'_>, runs: Vec<PyRef<'_, Run>>, out: PathBuf) -> PyResult<()> {
    if runs.is_empty() {
        return Err(harness_error("runs: no runs to tabulate"));
    }
    let mut sources: Vec<&crate::scenario_data::SourceState> = Vec::new();
    let mut results = Vec::with_capacity(runs.len());
    for run in &runs {
        let index = match sources.iter().position(|s| *s == run.source()) {
            Some(i) => i,
            None => {
                sources.push(run.source());
                sources.len() - 1
            }
        };
        let mut result = run.result(py)?;
        result.plan.scenario = index;
        // A sweep lists a run that does not depend on the step period (common, diffik at its
        // servo tick) under each of the scenario's; a run made alone is listed once, under the
        // step period it ran with.
        result.plan.step_period_s.get_or_insert(result.plan.settings.step_period_s);
        results.push(result);
    }
    results.sort_by(|a, b| (a.plan.scenario, &a.plan.key).cmp(&(b.plan.scenario, &b.plan.key)));
    // The report reads its scenarios by value: each is loaded again from its text (the runs'
    // own are shared behind their handles).
    let scenarios = sources
        .iter()
        .map(|(text, dir, label, lines)| {
            py.detach(|| harness::scenario::Scenario::from_text(text, dir, label, *lines))
                .map_err(|e| to_py(&e))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let finished =
        Finished { results, scenarios, scenario_errors: Vec::new(), shards: Vec::new(), lock: None };
    py.detach(|| {
        std::fs::create_dir_all(&out)?;
        harness::report::write_outputs(&out, &finished)
    })
    .map_err(|e| to_py(&e))
}
