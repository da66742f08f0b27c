//! `summary.json` of a sweep: the scenarios, every run's identity, status, metrics, flags,
//! counters, warnings and error (all deterministic: the same sweep gives the same bytes,
//! sharded or not), and `shards`, one section per shard with its provenance, wall time and run
//! timings (which are not).

use crate::run::summary::RunStatus;

use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;
use crate::sweep::summary_file::{RunEntry, ShardSection, SweepSummary};

/// Every scenario's warnings, each naming its file as the `scenarios` entries do (the
/// canonical path), so that a sweep and the merge of its shards, which load the files by
/// different spellings of their paths, write the same bytes.
fn scenario_warnings(scenarios: &[Scenario]) -> Vec<String> {
    scenarios
        .iter()
        .flat_map(|s| {
            let given = s.path.display().to_string();
            let canonical =
                std::fs::canonicalize(&s.path).unwrap_or_else(|_| s.path.clone()).display().to_string();
            s.warnings.iter().map(move |w| match w.strip_prefix(&given) {
                Some(rest) => format!("{canonical}{rest}"),
                None => w.clone(),
            })
        })
        .collect()
}

/// `summary.json`: the scenarios, every run's identity, metrics, counters, warnings and error
/// (all deterministic: the same sweep gives the same bytes, sharded or not), and `shards`, one
/// section per shard that ran it with its provenance, wall time and run timings (which are not).
/// The families, statistics and tunables' effects are the report's to add.
pub fn summary(
    results: &[RunResult],
    scenarios: &[Scenario],
    scenario_errors: &[String],
    shards: &[ShardSection],
) -> SweepSummary {
    let runs: Vec<RunEntry> = results.iter().map(|r| entry(r, scenarios)).collect();
    let count = |s: RunStatus| runs.iter().filter(|r| r.status == s).count();
    SweepSummary {
        harness_version: env!("CARGO_PKG_VERSION").to_string(),
        rapier3d_f64: sim::RAPIER_VERSION.to_string(),
        runs_total: results.len(),
        runs_failed: results.iter().filter(|r| r.metrics.is_none()).count(),
        runs_flagged: count(RunStatus::Flagged),
        runs_marked: count(RunStatus::Marked),
        runs_with_contacts: results
            .iter()
            .filter(|r| r.metrics.as_ref().is_some_and(|m| m.whole.contacts > 0))
            .count(),
        scenarios: crate::sweep::manifest::scenario_entries(scenarios),
        scenario_errors: scenario_errors.to_vec(),
        scenario_warnings: scenario_warnings(scenarios),
        runs,
        shards: shards.to_vec(),
        families: Vec::new(),
        stats: Vec::new(),
        tunables: Vec::new(),
    }
}

/// One run's entry.
fn entry(r: &RunResult, scenarios: &[Scenario]) -> RunEntry {
    let metrics = r.metrics.as_ref();
    RunEntry {
        id: r.plan.id.clone(),
        key: r.plan.key.clone(),
        scenario: scenarios[r.plan.scenario].name.clone(),
        layout: r.plan.layout.clone(),
        method: r.plan.method.name().to_string(),
        variant: r.plan.variant.clone(),
        label: super::tables::method_label(r),
        source: super::tables::source(r).name().to_string(),
        mode: r.plan.mode.name().to_string(),
        plant: r.plan.plant.clone(),
        step_period_s: r.plan.step_period_s,
        series: crate::sweep::plan::series_path(&r.plan),
        status: RunStatus::of(metrics),
        metrics: r.metrics.clone(),
        flags: metrics.map(crate::run::metrics::Metrics::flags).unwrap_or_default(),
        marks: crate::run::summary::marks(metrics),
        counters: crate::run::summary::counters(&r.record, metrics),
        start_transient_s: metrics.map(|_| r.record.start_transient_s),
        warnings: r.record.warnings.clone(),
        error: r.record.error.clone(),
    }
}
