//! `cycles.csv`: every run's error cycle by cycle of its step period (the paper's Fig. 15,
//! where "there are large deviations in some individual cycle" in which the joint angle
//! changes abruptly to avoid the obstacle), with the psi change, the joint-speed amplitude
//! and whether obstacle avoidance moved psi in it (`crate::run::metrics::CycleStats`).
//! Table 5's per-segment maximum hides which cycles hold the error; this file shows them.

use std::path::Path;

use anyhow::Context;

use super::tables::{method_label, source};
use crate::run::cycles::{CYCLE_COLUMNS, cycle_cells};
use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;
use crate::sweep::plan::fmt_period;

/// Writes `cycles.csv`: one row per completed run and cycle (a failed run has none).
///
/// # Errors
/// I/O errors.
pub fn write_cycles_csv(path: &Path, results: &[RunResult], scenarios: &[Scenario]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(CYCLE_COLUMNS)?;
    for r in results {
        let Some(m) = &r.metrics else { continue };
        let head = [
            r.plan.id.clone(),
            scenarios[r.plan.scenario].name.clone(),
            r.plan.layout.clone(),
            method_label(r),
            source(r).name().to_string(),
            r.plan.plant.clone(),
            r.plan.step_period_s.map_or_else(String::new, fmt_period),
            fmt_period(r.record.cycle_s),
        ];
        for c in &m.cycles {
            w.write_record(head.iter().cloned().chain(cycle_cells(c)))?;
        }
    }
    w.flush()?;
    Ok(())
}
