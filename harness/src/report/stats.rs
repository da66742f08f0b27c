//! Statistics over layout families: `stats.csv`, `stats.md` and the `families` and `stats`
//! sections of `summary.json`.
//!
//! One row per scenario, family, plant, step period and method (with its variant): the layouts
//! of the family, how many were run and how many skipped as infeasible (with the reasons
//! counted), the success rate (completed, collision free, limits respected), `err_max_mm` over
//! the completed runs (median, 90th percentile, largest), a 95% bootstrap interval of the
//! median (2,000 resamples from a stream seeded by the row's key, so the bytes are stable), the
//! paired ratio of each layout's `err_max_mm` to cp-opt's on the same layout, plant and step
//! period (median and 10th percentile; below 1 means the method beat cp-opt there), the 10th
//! percentile of the smallest clearance, and the recorded instants in contact in total.
//! Percentiles interpolate linearly between order statistics (Hyndman and Fan's type 7, numpy's
//! default). Methods without a step period (`common`, `diffik` at its servo tick) appear under
//! every step period, as in Table 5.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::sweep::summary_file::{FamilyEntry, FamilyMember, StatsEntry};
use anyhow::Context;
use planner::methods::MethodKind;
use rand::{Rng, SeedableRng};

use super::tables::method_label;
use crate::run::series::fixed;
use crate::scenario::{Scenario, fnv1a};
use crate::sweep::execute::RunResult;
use crate::sweep::plan::fmt_period;

/// Bootstrap resamples of the median's interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Columns of `stats.csv`.
pub const STATS_COLUMNS: [&str; 22] = [
    "scenario",
    "robot",
    "family",
    "plant",
    "step_period_s",
    "method",
    "layouts",
    "run",
    "infeasible",
    "failed",
    "success_rate",
    "err_max_median_mm",
    "err_max_median_ci_low_mm",
    "err_max_median_ci_high_mm",
    "err_max_p90_mm",
    "err_max_max_mm",
    "ratio_to_cp_opt_median",
    "ratio_to_cp_opt_p10",
    "paired_layouts",
    "min_clearance_p10_mm",
    "contacts",
    "free_blocking_infeasible",
];

/// The `q`-quantile of `sorted` (ascending, non-empty), linear interpolation (type 7).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// 95% percentile-bootstrap interval of the median of `values` (non-empty), from a stream
/// seeded by `seed`.
pub fn bootstrap_median_interval(values: &[f64], seed: u64) -> (f64, f64) {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let n = values.len();
    let mut medians: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let sample: Vec<f64> = (0..n).map(|_| values[rng.random_range(0..n)]).collect();
            quantile(&sorted(sample), 0.5)
        })
        .collect();
    medians.sort_by(f64::total_cmp);
    (quantile(&medians, 0.025), quantile(&medians, 0.975))
}

/// One row of the statistics.
#[derive(Clone, Debug)]
pub struct StatsRow {
    /// Scenario name.
    pub scenario: String,
    /// Robot name.
    pub robot: String,
    /// Family name.
    pub family: String,
    /// Plant.
    pub plant: String,
    /// Step period of the table [s].
    pub step_period_s: f64,
    /// Method label (`cp-opt`, `common [via=path]`).
    pub method: String,
    /// Layouts in the family.
    pub layouts: usize,
    /// Runs of this method over the family.
    pub run: usize,
    /// Layouts classified infeasible (not run).
    pub infeasible: usize,
    /// Runs that failed (error).
    pub failed: usize,
    /// Completed, collision free and within the limits, over the runs.
    pub success_rate: f64,
    /// `err_max_mm` of the completed runs, sorted.
    pub errors: Vec<f64>,
    /// Bootstrap interval of the median.
    pub median_ci: Option<(f64, f64)>,
    /// Paired ratios to cp-opt, sorted.
    pub ratios: Vec<f64>,
    /// Smallest clearances of the completed runs, sorted [mm].
    pub clearances: Vec<f64>,
    /// Instants in contact, summed.
    pub contacts: usize,
    /// `free/blocking/infeasible` counts of the family.
    pub classes: String,
}

/// Completed, collision free, within the limits and on one IK branch.
fn success(r: &RunResult) -> bool {
    r.metrics.as_ref().is_some_and(|m| m.collision_free && m.flags().is_empty())
}

/// The statistics of every family of every scenario.
pub fn compute(results: &[RunResult], scenarios: &[Scenario]) -> Vec<StatsRow> {
    let mut rows = Vec::new();
    for (si, sc) in scenarios.iter().enumerate() {
        for (family, members) in &sc.families {
            let count = |class: &str| {
                members.iter().filter(|m| sc.classes.get(*m).is_some_and(|c| c.name() == class)).count()
            };
            let classes = format!("{}/{}/{}", count("free"), count("blocking"), count("infeasible"));
            let mine: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.plan.scenario == si && sc.family_of(&r.plan.layout) == Some(family.as_str()))
                .collect();
            let periods = sc.step_periods_s();
            // (plant, period, method label) -> runs by layout.
            let mut groups: BTreeMap<(String, String, MethodKind, String), BTreeMap<String, &RunResult>> =
                BTreeMap::new();
            for r in &mine {
                let ps: Vec<f64> = r.plan.step_period_s.map_or_else(|| periods.clone(), |t| vec![t]);
                for t in ps {
                    groups
                        .entry((r.plan.plant.clone(), fmt_period(t), r.plan.method, method_label(r)))
                        .or_default()
                        .insert(r.plan.layout.clone(), r);
                }
            }
            for ((plant, period, _, method), runs) in &groups {
                let reference =
                    groups.get(&(plant.clone(), period.clone(), MethodKind::CpOpt, "cp-opt".to_string()));
                let completed: Vec<&crate::run::metrics::Metrics> =
                    runs.values().filter_map(|r| r.metrics.as_ref()).collect();
                let errors = sorted(completed.iter().map(|m| m.whole.err_max_mm).collect());
                let ratios = sorted(
                    runs.iter()
                        .filter_map(|(layout, r)| {
                            let m = r.metrics.as_ref()?;
                            let c = reference?.get(layout)?.metrics.as_ref()?;
                            (c.whole.err_max_mm > 0.0).then(|| m.whole.err_max_mm / c.whole.err_max_mm)
                        })
                        .collect(),
                );
                let clearances = sorted(completed.iter().filter_map(|m| m.whole.min_clearance_mm).collect());
                let key = format!("{}/{family}/{plant}/{period}/{method}", sc.name);
                let median_ci =
                    (!errors.is_empty()).then(|| bootstrap_median_interval(&errors, fnv1a(key.as_bytes())));
                rows.push(StatsRow {
                    scenario: sc.name.clone(),
                    robot: sc.model.name().to_string(),
                    family: family.clone(),
                    plant: plant.clone(),
                    step_period_s: period.parse().unwrap_or(0.0),
                    method: method.clone(),
                    layouts: members.len(),
                    run: runs.len(),
                    infeasible: count("infeasible"),
                    failed: runs.values().filter(|r| r.metrics.is_none()).count(),
                    success_rate: if runs.is_empty() {
                        0.0
                    } else {
                        runs.values().filter(|r| success(r)).count() as f64 / runs.len() as f64
                    },
                    errors,
                    median_ci,
                    ratios,
                    clearances,
                    contacts: completed.iter().map(|m| m.whole.contacts).sum(),
                    classes: classes.clone(),
                });
            }
        }
    }
    rows
}

fn q_or_empty(v: &[f64], q: f64, decimals: usize) -> String {
    if v.is_empty() { String::new() } else { fixed(quantile(v, q), decimals) }
}

/// Writes `stats.csv` and `stats.md`; returns the rows for `summary.json`.
///
/// # Errors
/// I/O errors.
pub fn write(
    csv_path: &Path,
    md_path: &Path,
    results: &[RunResult],
    scenarios: &[Scenario],
) -> anyhow::Result<Vec<StatsEntry>> {
    let rows = compute(results, scenarios);
    let mut w =
        csv::Writer::from_path(csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?;
    w.write_record(STATS_COLUMNS)?;
    let mut md = String::from("# Statistics over layout families\n\n");
    md.push_str(
        "Per family, plant, step period and method: layouts run (infeasible ones skipped), success rate (completed, collision free, within limits), the largest error per run [mm] over the layouts (median with its 95% bootstrap interval, 90th percentile, largest), the paired ratio to cp-opt on the same layout (median and 10th percentile: below 1 the method beat cp-opt), the 10th percentile of the smallest clearance [mm] and the instants in contact.\n",
    );
    let mut current = String::new();
    let mut json_rows = Vec::new();
    for r in &rows {
        let period = fmt_period(r.step_period_s);
        w.write_record(csv_record(r, &period))?;
        let group = format!("{}/{}/{}/{period}", r.scenario, r.family, r.plant);
        if group != current {
            write_group_heading(&mut md, r, &period);
            current = group;
        }
        write_md_row(&mut md, r);
        json_rows.push(json_entry(r));
    }
    if rows.is_empty() {
        md.push_str("\nNo layout families in this sweep.\n");
    }
    w.flush()?;
    std::fs::write(md_path, md).with_context(|| format!("cannot write {}", md_path.display()))?;
    Ok(json_rows)
}

/// A row's cells of `stats.csv`, in [`STATS_COLUMNS`]' order (`period` printed as the tables
/// print it).
fn csv_record(r: &StatsRow, period: &str) -> [String; 22] {
    let (lo, hi) = r.median_ci.map_or((String::new(), String::new()), |(a, b)| (fixed(a, 6), fixed(b, 6)));
    [
        r.scenario.clone(),
        r.robot.clone(),
        r.family.clone(),
        r.plant.clone(),
        period.to_string(),
        r.method.clone(),
        r.layouts.to_string(),
        r.run.to_string(),
        r.infeasible.to_string(),
        r.failed.to_string(),
        fixed(r.success_rate, 4),
        q_or_empty(&r.errors, 0.5, 6),
        lo,
        hi,
        q_or_empty(&r.errors, 0.9, 6),
        r.errors.last().map_or_else(String::new, |v| fixed(*v, 6)),
        q_or_empty(&r.ratios, 0.5, 4),
        q_or_empty(&r.ratios, 0.1, 4),
        r.ratios.len().to_string(),
        q_or_empty(&r.clearances, 0.1, 3),
        r.contacts.to_string(),
        r.classes.clone(),
    ]
}

/// The heading and column header of a new (scenario, family, plant, step period) table in
/// `stats.md`, with the family's class counts.
fn write_group_heading(md: &mut String, r: &StatsRow, period: &str) {
    let _ = writeln!(
        md,
        "\n## {} ({}), family `{}`, {}, T = {period} s\n\n{} layouts: {} free, {} blocking, {} infeasible (not run).\n",
        r.scenario,
        r.robot,
        r.family,
        r.plant,
        r.layouts,
        r.classes.split('/').next().unwrap_or(""),
        r.classes.split('/').nth(1).unwrap_or(""),
        r.classes.split('/').nth(2).unwrap_or("")
    );
    md.push_str("| method | run | success | median [95% CI] | p90 | max | ratio to cp-opt, median (p10) | clearance p10 | contacts |\n");
    md.push_str("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
}

/// A row's line of `stats.md`: its numbers rounded for reading, `-` where there are none.
fn write_md_row(md: &mut String, r: &StatsRow) {
    let q3 =
        |v: &[f64], q: f64| if v.is_empty() { "-".to_string() } else { format!("{:.3}", quantile(v, q)) };
    let ci = r.median_ci.map_or_else(String::new, |(a, b)| format!(" [{a:.3}, {b:.3}]"));
    let ratio = if r.ratios.is_empty() || r.method == "cp-opt" {
        "-".to_string()
    } else {
        format!("{:.2} ({:.2})", quantile(&r.ratios, 0.5), quantile(&r.ratios, 0.1))
    };
    let clearance = if r.clearances.is_empty() {
        "-".to_string()
    } else {
        format!("{:.1}", quantile(&r.clearances, 0.1))
    };
    let _ = writeln!(
        md,
        "| {} | {} | {:.0}% | {}{ci} | {} | {} | {ratio} | {clearance} | {} |",
        r.method,
        r.run,
        r.success_rate * 100.0,
        q3(&r.errors, 0.5),
        q3(&r.errors, 0.9),
        r.errors.last().map_or_else(|| "-".to_string(), |v| format!("{v:.3}")),
        r.contacts
    );
}

/// A row's entry in `summary.json`'s `stats` section: the same numbers unrounded.
fn json_entry(r: &StatsRow) -> StatsEntry {
    StatsEntry {
        scenario: r.scenario.clone(),
        family: r.family.clone(),
        plant: r.plant.clone(),
        step_period_s: r.step_period_s,
        method: r.method.clone(),
        layouts: r.layouts,
        run: r.run,
        infeasible: r.infeasible,
        failed: r.failed,
        success_rate: r.success_rate,
        err_max_median_mm: (!r.errors.is_empty()).then(|| quantile(&r.errors, 0.5)),
        err_max_median_ci_mm: r.median_ci.map(|(a, b)| [a, b]),
        err_max_p90_mm: (!r.errors.is_empty()).then(|| quantile(&r.errors, 0.9)),
        err_max_max_mm: r.errors.last().copied(),
        ratio_to_cp_opt_median: (!r.ratios.is_empty()).then(|| quantile(&r.ratios, 0.5)),
        ratio_to_cp_opt_p10: (!r.ratios.is_empty()).then(|| quantile(&r.ratios, 0.1)),
        min_clearance_p10_mm: (!r.clearances.is_empty()).then(|| quantile(&r.clearances, 0.1)),
        contacts: r.contacts,
    }
}

/// The `families` section of `summary.json`: every family's class counts and every member's
/// class (with the reason for the infeasible ones).
pub fn families_json(scenarios: &[Scenario]) -> Vec<FamilyEntry> {
    scenarios
        .iter()
        .flat_map(|sc| {
            sc.families.iter().map(move |(name, members)| FamilyEntry {
                scenario: sc.name.clone(),
                family: name.clone(),
                layouts: members.len(),
                members: members
                    .iter()
                    .map(|m| FamilyMember { name: m.clone(), classification: sc.classes.get(m).cloned() })
                    .collect(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert!((quantile(&v, 0.9) - 3.7).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&[5.0], 0.3), 5.0);
    }

    #[test]
    fn bootstrap_interval_holds_the_median_and_is_seeded() {
        let v: Vec<f64> = (1..=41).map(f64::from).collect();
        let (lo, hi) = bootstrap_median_interval(&v, 3);
        assert!(lo < 21.0 && hi > 21.0 && lo >= 1.0 && hi <= 41.0, "[{lo}, {hi}]");
        assert_eq!(bootstrap_median_interval(&v, 3), (lo, hi));
    }
}
