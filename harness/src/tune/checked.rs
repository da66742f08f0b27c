//! A setting checked on the tune's layouts (`Checked`), its paired comparison with the
//! defaults (`Paired`), the tolerance below which two results are the same, and the words and
//! `[method]` blocks both best.toml and validation.md write. Shared by `super::validate` and
//! `super::best`; does not run anything.

use std::fmt::Write as _;

use planner::methods::TunableValue;

use super::evaluate::RunOutcome;
use super::spec::TuneSpec;
use super::trials::TrialResult;
use crate::report::stats::{bootstrap_median_interval, quantile};

/// One setting on one set of layouts.
#[derive(Clone, Debug)]
pub struct Checked {
    /// `defaults` or `trial N`.
    pub label: String,
    /// The trial's values (`None`: the defaults).
    pub params: Option<Vec<TunableValue>>,
    /// Its result on the training layouts.
    pub train: TrialResult,
    /// Its result on the test layouts.
    pub test: TrialResult,
    /// Its test runs.
    pub test_runs: Vec<RunOutcome>,
}

/// The paired comparison of a setting with the defaults on the test runs, for one metric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paired {
    /// Runs where both have a value.
    pub pairs: usize,
    /// Median of setting / defaults over the pairs.
    pub median_ratio: f64,
    /// 95% percentile-bootstrap interval of that median.
    pub interval: (f64, f64),
    /// Pairs where the setting's value is smaller by more than [`NO_EFFECT`].
    pub smaller: usize,
    /// Pairs where it is larger by more than [`NO_EFFECT`].
    pub larger: usize,
}

/// Setting `c` against the defaults `d` on the metric in column `k`.
pub fn paired(d: &[RunOutcome], c: &[RunOutcome], k: usize, seed: u64) -> Option<Paired> {
    let both: Vec<(f64, f64)> = d
        .iter()
        .zip(c)
        .filter_map(|(a, b)| match (a.values[k], b.values[k]) {
            (Some(x), Some(y)) if x.abs() > 1e-12 && x.is_finite() && y.is_finite() => Some((x, y)),
            _ => None,
        })
        .collect();
    let ratios: Vec<f64> = both.iter().map(|(x, y)| y / x).collect();
    if ratios.is_empty() {
        return None;
    }
    let mut sorted = ratios.clone();
    sorted.sort_by(f64::total_cmp);
    Some(Paired {
        pairs: ratios.len(),
        median_ratio: quantile(&sorted, 0.5),
        interval: bootstrap_median_interval(&ratios, seed),
        smaller: both.iter().filter(|(x, y)| *y < x - NO_EFFECT).count(),
        larger: both.iter().filter(|(x, y)| *y > x + NO_EFFECT).count(),
    })
}

pub(super) fn column_values(outcomes: &[RunOutcome], k: usize) -> Vec<f64> {
    let mut v: Vec<f64> = outcomes.iter().filter_map(|o| o.values[k]).filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

pub(super) fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.3}"))
}

/// The `[method]` block of a setting, ready to paste into a scenario.
pub fn method_block(spec: &TuneSpec, params: &[TunableValue]) -> String {
    let mut s = String::from("[method]\n");
    for (p, v) in spec.space.iter().zip(params) {
        let _ = writeln!(s, "{} = {v}", p.key);
    }
    s
}

/// Whether the defaults, feasible on the training runs, are at least as good there on the
/// first objective as the best trial: then they are what to keep.
pub(super) fn defaults_win(spec: &TuneSpec, defaults: &Checked, best: &Checked) -> bool {
    let o = &spec.objectives[0];
    defaults.train.feasible
        && match (defaults.train.objectives[0], best.train.objectives[0]) {
            (Some(d), Some(b)) => o.signed(b) >= o.signed(d) - NO_EFFECT,
            _ => false,
        }
}

/// How much better than the defaults a trial must be, in the metric's unit, to count as better
/// (the sweep's "no effect" tolerance, `crate::report::tunables::NO_EFFECT_MM`): trials that
/// differ from the defaults by rounding are not a recommendation.
pub const NO_EFFECT: f64 = crate::report::tunables::NO_EFFECT_MM;

/// Whether a feasible trial beats `d` beyond the tolerance: no objective worse by more than
/// [`NO_EFFECT`], one better by more.
pub(super) fn beaten(spec: &TuneSpec, d: &TrialResult, results: &[TrialResult]) -> bool {
    results.iter().filter(|t| t.feasible).any(|t| {
        let mut better = false;
        for (k, o) in spec.objectives.iter().enumerate() {
            let (Some(x), Some(y)) = (t.objectives[k], d.objectives[k]) else { return false };
            let (x, y) = (o.signed(x), o.signed(y));
            if x > y + NO_EFFECT {
                return false;
            }
            better |= x < y - NO_EFFECT;
        }
        better
    })
}

/// Whether two trials' objectives agree within [`NO_EFFECT`] (the same point of the front).
pub(super) fn same_point(a: &TrialResult, b: &TrialResult) -> bool {
    a.objectives.iter().zip(&b.objectives).all(|(x, y)| match (x, y) {
        (Some(x), Some(y)) => (x - y).abs() <= NO_EFFECT,
        _ => false,
    })
}

/// Every objective of `c` against the defaults' on the `set` runs (`p90_x 1.2 (defaults 1.3)`).
pub(super) fn objectives_against(spec: &TuneSpec, c: &TrialResult, d: &TrialResult) -> String {
    spec.objectives
        .iter()
        .enumerate()
        .map(|(k, o)| format!("{} {} (defaults {})", o.column(), fmt(c.objectives[k]), fmt(d.objectives[k])))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `block` with every line commented out (`# [method]`).
pub(super) fn commented(block: &str) -> String {
    block.lines().map(|line| format!("# {line}\n")).collect()
}
