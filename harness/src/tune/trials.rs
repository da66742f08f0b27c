//! A finished trial, how it is written (the journal's JSON, trials.csv, pareto.csv) and read
//! back, the Pareto front of the feasible trials and the best trial. Does not: run trials
//! (`super::evaluate`) or lock the journal (`super::journal`).

use std::path::Path;

use anyhow::{Context, anyhow};
use planner::methods::TunableValue;
use serde_json::{Map, Value, json};

use super::journal_line::ResultLine;
use super::space::Param;
use super::spec::TuneSpec;

/// A finished trial.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialResult {
    /// Its index (the sampler's).
    pub trial: usize,
    /// One value per parameter of the space.
    pub params: Vec<TunableValue>,
    /// Per objective, the aggregate over the training runs (`None`: a run failed, or the metric
    /// was not measured).
    pub objectives: Vec<Option<f64>>,
    /// Per constraint, the training runs that break it.
    pub violations: Vec<usize>,
    /// Per constraint, which runs break it and with what value (`paper/rand#1/0.75/kinematic:
    /// limits_respected = 0`), `; `-joined (empty when it holds).
    pub broken: Vec<String>,
    /// Training runs.
    pub runs: usize,
    /// Training runs that failed.
    pub failed_runs: usize,
    /// The first failure (run key and error) or why an objective has no value.
    pub note: Option<String>,
    /// No run failed, every objective has a value, every constraint holds on every run.
    pub feasible: bool,
    /// Wall time of the trial's runs, summed over them [s] (journal and timing.csv only: not
    /// deterministic).
    pub run_time_s: f64,
    /// Wall time the tuner spent on the trial besides its runs: its share of the sampler and
    /// of the journal's locked reads and writes [s].
    pub overhead_s: f64,
    /// The worker that ran it.
    pub worker: String,
}

/// A parameter value read back from JSON, as the kind of `p` wants it.
pub fn value_from_json(p: &Param, v: &Value) -> Option<TunableValue> {
    use planner::methods::TunableKind as K;
    match p.kind {
        K::Real => v.as_f64().map(TunableValue::Real),
        K::Integer => v.as_i64().map(TunableValue::Integer),
        K::Bool => v.as_bool().map(TunableValue::Bool),
        K::Choice(_) => v.as_str().map(|s| TunableValue::Choice(s.to_string())),
    }
}

/// The parameters as a JSON object by key.
pub fn params_json(spec: &TuneSpec, params: &[TunableValue]) -> Map<String, Value> {
    spec.space.iter().zip(params).map(|(p, v)| (p.key.clone(), json!(v))).collect()
}

/// The parameters from a JSON object by key.
///
/// # Errors
/// A key of the space missing or of the wrong kind.
pub fn params_from_json(spec: &TuneSpec, v: &Map<String, Value>) -> anyhow::Result<Vec<TunableValue>> {
    spec.space
        .iter()
        .map(|p| {
            v.get(&p.key)
                .and_then(|x| value_from_json(p, x))
                .ok_or_else(|| anyhow!("parameter {} missing or of the wrong kind", p.key))
        })
        .collect()
}

impl TrialResult {
    /// The journal's line of this result.
    pub fn to_line(&self, spec: &TuneSpec) -> ResultLine {
        ResultLine {
            broken: self.broken.clone(),
            failed_runs: self.failed_runs,
            feasible: self.feasible,
            note: self.note.clone(),
            objectives: self.objectives.clone(),
            overhead_s: self.overhead_s,
            params: params_json(spec, &self.params),
            run_time_s: self.run_time_s,
            runs: self.runs,
            trial: self.trial,
            violations: self.violations.clone(),
            worker: self.worker.clone(),
        }
    }

    /// A journal line read back, its parameters by the space of `spec`.
    ///
    /// # Errors
    /// A parameter of the space missing or of the wrong kind.
    pub fn from_line(spec: &TuneSpec, line: &ResultLine) -> anyhow::Result<Self> {
        Ok(Self {
            trial: line.trial,
            params: params_from_json(spec, &line.params)?,
            objectives: line.objectives.clone(),
            violations: line.violations.clone(),
            broken: line.broken.clone(),
            runs: line.runs,
            failed_runs: line.failed_runs,
            note: line.note.clone(),
            feasible: line.feasible,
            run_time_s: line.run_time_s,
            overhead_s: line.overhead_s,
            worker: line.worker.clone(),
        })
    }
}

/// Whether `a` dominates `b` (no worse in every objective, better in one); both feasible.
fn dominates(spec: &TuneSpec, a: &TrialResult, b: &TrialResult) -> bool {
    let mut better = false;
    for (k, o) in spec.objectives.iter().enumerate() {
        let (x, y) = (
            o.signed(a.objectives[k].unwrap_or(f64::INFINITY)),
            o.signed(b.objectives[k].unwrap_or(f64::INFINITY)),
        );
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// The feasible trials no other feasible trial dominates, by trial index.
pub fn pareto_front<'a>(spec: &TuneSpec, trials: &'a [TrialResult]) -> Vec<&'a TrialResult> {
    let feasible: Vec<&TrialResult> = trials.iter().filter(|t| t.feasible).collect();
    feasible.iter().copied().filter(|t| !feasible.iter().any(|o| dominates(spec, o, t))).collect()
}

/// The front ordered by the first objective (best first; ties by index): its head is the
/// setting `best.toml` proposes.
pub fn ranked_front<'a>(spec: &TuneSpec, trials: &'a [TrialResult]) -> Vec<&'a TrialResult> {
    let mut front = pareto_front(spec, trials);
    let o = &spec.objectives[0];
    front.sort_by(|a, b| {
        o.signed(a.objectives[0].unwrap_or(f64::INFINITY))
            .total_cmp(&o.signed(b.objectives[0].unwrap_or(f64::INFINITY)))
            .then(a.trial.cmp(&b.trial))
    });
    front
}

/// The columns of trials.csv and pareto.csv.
pub fn columns(spec: &TuneSpec) -> Vec<String> {
    let mut c = vec!["trial".to_string()];
    c.extend(spec.space.iter().map(|p| p.key.clone()));
    c.extend(spec.objectives.iter().map(|o| o.column()));
    c.extend(spec.constraints.iter().map(|k| format!("violations[{}]", k.text)));
    c.extend(spec.constraints.iter().map(|k| format!("broken_by[{}]", k.text)));
    c.extend(["feasible", "runs", "failed_runs", "note"].map(String::from));
    c
}

fn cells(spec: &TuneSpec, t: &TrialResult) -> Vec<String> {
    let mut row = vec![t.trial.to_string()];
    row.extend(t.params.iter().map(TunableValue::cell));
    row.extend(t.objectives.iter().map(|v| v.map_or_else(String::new, |x| format!("{x:.6}"))));
    row.extend(t.violations.iter().map(usize::to_string));
    row.extend((0..spec.constraints.len()).map(|k| t.broken.get(k).cloned().unwrap_or_default()));
    let _ = spec;
    row.extend([
        t.feasible.to_string(),
        t.runs.to_string(),
        t.failed_runs.to_string(),
        t.note.clone().unwrap_or_default(),
    ]);
    row
}

/// Writes `rows` (in the order given) with [`columns`].
///
/// # Errors
/// I/O errors.
pub fn write_csv(path: &Path, spec: &TuneSpec, rows: &[&TrialResult]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(columns(spec))?;
    for t in rows {
        w.write_record(cells(spec, t))?;
    }
    w.flush()?;
    Ok(())
}

/// Writes the wall times per trial (run time, tuner overhead, worker): not deterministic, so
/// apart from trials.csv.
///
/// # Errors
/// I/O errors.
pub fn write_timing(path: &Path, rows: &[TrialResult]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(["trial", "runs", "run_time_s", "overhead_s", "overhead_share", "worker"])?;
    for t in rows {
        let share = t.overhead_s / (t.run_time_s + t.overhead_s).max(1e-12);
        w.write_record([
            t.trial.to_string(),
            t.runs.to_string(),
            format!("{:.4}", t.run_time_s),
            format!("{:.6}", t.overhead_s),
            format!("{share:.6}"),
            t.worker.clone(),
        ])?;
    }
    w.flush()?;
    Ok(())
}
