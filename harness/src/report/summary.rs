//! `summary.json` of a sweep: the scenarios, every run's identity, status, metrics, flags,
//! counters, warnings and error (all deterministic: the same sweep gives the same bytes,
//! sharded or not), and `shards`, one section per shard with its provenance, wall time and run
//! timings (which are not).

use serde_json::{Value, json};

use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;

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
pub fn summary(
    results: &[RunResult],
    scenarios: &[Scenario],
    scenario_errors: &[String],
    shards: &[Value],
) -> Value {
    let runs: Vec<Value> = results
        .iter()
        .map(|r| {
            json!({
                "id": r.plan.id,
                "key": r.plan.key,
                "scenario": scenarios[r.plan.scenario].name,
                "layout": r.plan.layout,
                "method": r.plan.method.name(),
                "variant": r.plan.variant.label(),
                "label": super::tables::method_label(r),
                "source": super::tables::source(r).name(),
                "mode": r.plan.mode.name(),
                "plant": r.plan.plant,
                "step_period_s": r.plan.step_period_s,
                "series": crate::sweep::plan::series_path(&r.plan),
                "status": crate::run::summary::RunStatus::of(r.metrics.as_ref()),
                "metrics": crate::run::summary::metrics_json(r.metrics.as_ref()),
                "flags": r.metrics.as_ref().map(crate::run::metrics::Metrics::flags).unwrap_or_default(),
                "marks": crate::run::summary::marks(r.metrics.as_ref()),
                "counters": crate::run::summary::counters_json(&r.record, r.metrics.as_ref()),
                "start_transient_s": r.metrics.as_ref().map(|_| r.record.start_transient_s),
                "warnings": r.record.warnings,
                "error": r.record.error,
            })
        })
        .collect();
    json!({
        "harness_version": env!("CARGO_PKG_VERSION"),
        "rapier3d_f64": sim::RAPIER_VERSION,
        "runs_total": results.len(),
        "runs_failed": results.iter().filter(|r| r.metrics.is_none()).count(),
        "runs_flagged": results.iter().filter(|r| crate::run::summary::RunStatus::of(r.metrics.as_ref()) == crate::run::summary::RunStatus::Flagged).count(),
        "runs_marked": results.iter().filter(|r| crate::run::summary::RunStatus::of(r.metrics.as_ref()) == crate::run::summary::RunStatus::Marked).count(),
        "runs_with_contacts": results.iter().filter(|r| r.metrics.as_ref().is_some_and(|m| m.whole.contacts > 0)).count(),
        "scenarios": crate::sweep::manifest::scenario_entries(scenarios),
        "scenario_errors": scenario_errors,
        "scenario_warnings": scenario_warnings(scenarios),
        "runs": runs,
        "shards": shards,
    })
}
