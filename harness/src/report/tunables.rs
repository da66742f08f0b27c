//! What each `[method]` list changed: a tunable whose values give the same results is
//! reported as having no effect, so that no table, summary or tuner reads a tie broken by row
//! order as a best setting.
//!
//! For every key given as a list and every method of the sweep that reads it
//! (`planner::methods::MethodKind::tunables`), the method's completed runs are grouped by
//! everything but that key (layout, step period, plant, the other tunables); the effect is the
//! largest spread, over the groups, of the largest error, the largest error after the start,
//! the mean error and the smallest clearance. Below [`NO_EFFECT_MM`] (the resolution of
//! Table 5) the key has no effect on that method.

use std::collections::BTreeMap;

use crate::sweep::summary_file::EffectEntry;

use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;

/// Spread below which the values of a tunable count as giving the same result [mm].
pub const NO_EFFECT_MM: f64 = 0.001;

/// The effect of one tunable on one method of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Effect {
    /// Scenario name.
    pub scenario: String,
    /// Method name.
    pub method: String,
    /// The `[method]` key.
    pub key: String,
    /// Its values, as labelled.
    pub values: Vec<String>,
    /// Groups of runs compared (runs differing only in this key).
    pub groups: usize,
    /// Largest spread over the groups and metrics [mm].
    pub spread_mm: f64,
}

impl Effect {
    /// Whether the values gave the same results (within [`NO_EFFECT_MM`]).
    pub fn none(&self) -> bool {
        self.groups > 0 && self.spread_mm < NO_EFFECT_MM
    }

    /// Whether no two completed runs differed only in this key (every run failed, say): the
    /// effect is unknown.
    pub fn unjudged(&self) -> bool {
        self.groups == 0
    }

    /// One sentence: "`compensation_gain` (0.5, 1, 1.5) has no effect on cp-opt (every run
    /// within 0.001 mm)" or "... changes cp by up to 0.46 mm", or that it could not be judged.
    pub fn describe(&self) -> String {
        let values = if self.values.is_empty() { "its values".to_string() } else { self.values.join(", ") };
        let what = format!("`{}` ({values})", self.key);
        if self.unjudged() {
            format!(
                "{what} could not be judged on {} in {}: no two completed runs differ only in it (failed runs have no results)",
                self.method, self.scenario
            )
        } else if self.none() {
            format!(
                "{what} has no effect on {} in {} (all {} comparisons within {NO_EFFECT_MM} mm): not a choice",
                self.method, self.scenario, self.groups
            )
        } else {
            format!("{what} changes {} in {} by up to {:.3} mm", self.method, self.scenario, self.spread_mm)
        }
    }

    /// As `summary.json` gives it.
    pub fn entry(&self) -> EffectEntry {
        let effect = if self.unjudged() {
            EffectEntry::UNKNOWN
        } else if self.none() {
            EffectEntry::NONE
        } else {
            EffectEntry::CHANGES
        };
        EffectEntry {
            scenario: self.scenario.clone(),
            method: self.method.clone(),
            key: self.key.clone(),
            values: self.values.clone(),
            groups: self.groups,
            spread_mm: self.spread_mm,
            effect: effect.to_string(),
        }
    }
}

/// The effect of every `[method]` list on every method of the sweep that reads it.
pub fn effects(results: &[RunResult], scenarios: &[Scenario]) -> Vec<Effect> {
    let mut out = Vec::new();
    for (si, sc) in scenarios.iter().enumerate() {
        for (key, n) in sc.file.method.given() {
            if n < 2 {
                continue;
            }
            for method in sc.methods().into_iter().filter(|m| m.reads(key)) {
                let mut groups: BTreeMap<String, Vec<[Option<f64>; 4]>> = BTreeMap::new();
                let mut values: Vec<String> = Vec::new();
                for r in results.iter().filter(|r| r.plan.scenario == si && r.plan.method == method) {
                    let Some(m) = &r.metrics else { continue };
                    let Some(value) = r.plan.variant.get(key).map(str::to_string) else { continue };
                    let rest = r.plan.variant.without(key).label();
                    if !values.contains(&value) {
                        values.push(value);
                    }
                    let group =
                        format!("{}/{:?}/{}/{rest}", r.plan.layout, r.plan.step_period_s, r.plan.plant);
                    groups.entry(group).or_default().push([
                        Some(m.whole.err_max_mm),
                        Some(m.whole.err_max_after_start_mm),
                        Some(m.whole.err_mean_mm),
                        m.whole.min_clearance_mm,
                    ]);
                }
                let compared: Vec<&Vec<[Option<f64>; 4]>> = groups.values().filter(|g| g.len() > 1).collect();
                let spread_mm = compared
                    .iter()
                    .flat_map(|g| {
                        (0..4).map(move |c| {
                            let v: Vec<f64> = g.iter().filter_map(|x| x[c]).collect();
                            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                            if v.len() > 1 { hi - lo } else { 0.0 }
                        })
                    })
                    .fold(0.0, f64::max);
                out.push(Effect {
                    scenario: sc.name.clone(),
                    method: method.name().to_string(),
                    key: key.to_string(),
                    values,
                    groups: compared.len(),
                    spread_mm,
                });
            }
        }
    }
    out
}
