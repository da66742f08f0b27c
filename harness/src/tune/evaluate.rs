//! The runs of a trial: every training (or test) layout of every scenario, at every step
//! period, `[sim]` combination (drives), mode and task variant of the scenario, run with the
//! trial's settings; and what a trial's runs add up to (its objectives, the runs breaking each
//! constraint, whether it is feasible). Runs go in parallel over the whole batch; each is
//! single-threaded and deterministic, so a batch's numbers do not depend on the thread count.
//! Does not: choose values (`super::sampler`) or store them (`super::journal`).

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use planner::methods::{MethodKind, TunableValue};
use rayon::prelude::*;

use super::spec::{LayoutRef, TuneSpec};
use super::trials::TrialResult;
use crate::run::metrics::run_metric;
use crate::run::pipeline::{self, RunKey};
use crate::scenario::{Mode, TaskVariant};
use crate::sweep::plan::{fmt_period, plant_name};

/// One run of a trial (its settings come with the trial).
#[derive(Clone, Debug)]
pub struct TuneRun {
    /// Index into [`TuneSpec::scenarios`].
    pub scenario: usize,
    /// Layout name.
    pub layout: String,
    /// Step period [s] (`None` for `common` and `diffik`, which run at their control tick).
    pub period: Option<f64>,
    /// Simulator parameters (one `[sim]` combination).
    pub sim: sim::SimParams,
    /// Physics or kinematic.
    pub mode: Mode,
    /// Speed and teaching points.
    pub task: TaskVariant,
    /// `kinematic`, `physics` or `physics-<drive>`.
    pub plant: String,
    /// `scenario/layout/T/plant[/variant]`: which run, in the validation's table.
    pub key: String,
}

/// The runs of `layouts`: each layout at every step period, `[sim]` combination, mode and task
/// variant of its scenario, in a fixed order.
pub fn runs_of(spec: &TuneSpec, layouts: &[LayoutRef]) -> Vec<TuneRun> {
    let mut out = Vec::new();
    let mut keys = std::collections::HashSet::new();
    for l in layouts {
        let sc = &spec.scenarios[l.scenario];
        let periods: Vec<Option<f64>> = match spec.method {
            MethodKind::DiffIk => vec![None],
            _ if sc.runs_free_of_step_period(spec.method) => vec![None],
            _ => sc.step_periods_s().into_iter().map(Some).collect(),
        };
        for period in &periods {
            for (slabel, simp) in sc.sim_axis() {
                for mode in sc.modes() {
                    for (tlabel, task) in sc.task_axis() {
                        let plant = plant_name(mode, simp.drive);
                        let variant = tlabel.clone().then(&slabel).without("drive");
                        let t = period.map_or_else(|| "-".to_string(), fmt_period);
                        let mut key = format!("{}/{}/{t}/{plant}", sc.name, l.layout);
                        if !variant.is_empty() {
                            key.push('/');
                            key.push_str(&variant.label());
                        }
                        if !keys.insert(key.clone()) {
                            continue;
                        }
                        out.push(TuneRun {
                            scenario: l.scenario,
                            layout: l.layout.clone(),
                            period: *period,
                            sim: simp,
                            mode,
                            task,
                            plant: plant.clone(),
                            key,
                        });
                    }
                }
            }
        }
    }
    out
}

/// What one run gave: the value of each metric of [`TuneSpec::metric_names`] (`None` when
/// not measured or the run failed) and its error.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Per metric of [`TuneSpec::metric_names`].
    pub values: Vec<Option<f64>>,
    /// Why the run failed.
    pub error: Option<String>,
}

/// Runs every run of `runs` for every setting of `configs` (`None`: each scenario's
/// defaults) in parallel on the current rayon pool; per setting, per run, in order. Also
/// returns the wall time spent per setting (the sum over its runs) [s].
pub fn evaluate(
    spec: &TuneSpec,
    runs: &[TuneRun],
    configs: &[Option<Vec<TunableValue>>],
) -> Vec<(Vec<RunOutcome>, f64)> {
    let names = spec.metric_names();
    let jobs: Vec<(usize, usize)> =
        (0..configs.len()).flat_map(|c| (0..runs.len()).map(move |r| (c, r))).collect();
    let done: Vec<(RunOutcome, f64)> = jobs
        .par_iter()
        .map(|&(c, r)| {
            let started = Instant::now();
            let run = &runs[r];
            let sc = &spec.scenarios[run.scenario];
            let mut settings = match &configs[c] {
                Some(values) => spec.settings(run.scenario, values),
                None => spec.defaults[run.scenario],
            };
            if let Some(t) = run.period {
                settings.step_period_s = t;
            }
            let key = RunKey {
                layout: run.layout.clone(),
                task: run.task,
                method: spec.method,
                settings,
                sim: run.sim,
                mode: run.mode,
                plant: run.plant.clone(),
            };
            let outcome = match pipeline::prepare(sc, &key) {
                Err(e) => RunOutcome { values: vec![None; names.len()], error: Some(format!("{e:#}")) },
                Ok(prepared) => {
                    let (record, metrics) = prepared.execute(&AtomicBool::new(false));
                    RunOutcome {
                        values: names.iter().map(|n| run_metric(&record, metrics.as_ref(), n)).collect(),
                        error: record.error.map(|e| e.replace('\n', " ")),
                    }
                }
            };
            (outcome, started.elapsed().as_secs_f64())
        })
        .collect();
    let mut out: Vec<(Vec<RunOutcome>, f64)> = configs.iter().map(|_| (Vec::new(), 0.0)).collect();
    for ((c, _), (outcome, wall)) in jobs.into_iter().zip(done) {
        out[c].0.push(outcome);
        out[c].1 += wall;
    }
    out
}

/// A trial's result from its runs: objectives (none when any run failed: a failed run has no
/// metric, and leaving it out would reward failing on the hard layouts), the runs breaking each
/// constraint, and feasibility.
pub fn summarise(
    spec: &TuneSpec,
    trial: usize,
    params: Vec<TunableValue>,
    runs: &[TuneRun],
    outcomes: &[RunOutcome],
) -> TrialResult {
    let names = spec.metric_names();
    let failed: Vec<(usize, &String)> =
        outcomes.iter().enumerate().filter_map(|(i, o)| o.error.as_ref().map(|e| (i, e))).collect();
    let column =
        |metric: &str| names.iter().position(|n| n == metric).expect("metric_names holds every metric");
    let mut note = failed.first().map(|(i, e)| format!("{}: {e}", runs[*i].key));
    let objectives: Vec<Option<f64>> = spec
        .objectives
        .iter()
        .map(|o| {
            if !failed.is_empty() {
                return None;
            }
            let k = column(&o.metric);
            let values: Option<Vec<f64>> = outcomes.iter().map(|x| x.values[k]).collect();
            let Some(values) = values else {
                note.get_or_insert_with(|| {
                    format!("{} is not measured on every run (the ideal drive has no torques)", o.metric)
                });
                return None;
            };
            let v = o.aggregate.of(&values);
            if !v.is_finite() {
                note.get_or_insert_with(|| {
                    format!(
                        "{} of {} is not finite (layouts without obstacles?)",
                        o.aggregate.name(),
                        o.metric
                    )
                });
                return None;
            }
            Some(v)
        })
        .collect();
    let violations: Vec<usize> = spec
        .constraints
        .iter()
        .map(|c| {
            let k = column(&c.metric);
            outcomes.iter().filter(|x| !c.holds(x.values[k])).count()
        })
        .collect();
    // Which runs break each constraint, with the value they have (scenario, layout and step
    // period are in the run's key).
    let broken: Vec<String> = spec
        .constraints
        .iter()
        .map(|c| {
            let k = column(&c.metric);
            outcomes
                .iter()
                .zip(runs)
                .filter(|(x, _)| !c.holds(x.values[k]))
                .map(|(x, run)| {
                    let value = x.values[k].map_or_else(|| "no value".to_string(), |v| format!("{v}"));
                    format!("{}: {} = {value}", run.key, c.metric)
                })
                .collect::<Vec<_>>()
                .join("; ")
        })
        .collect();
    let feasible =
        failed.is_empty() && objectives.iter().all(Option::is_some) && violations.iter().all(|v| *v == 0);
    TrialResult {
        trial,
        params,
        objectives,
        violations,
        broken,
        runs: outcomes.len(),
        failed_runs: failed.len(),
        note,
        feasible,
        run_time_s: 0.0,
        overhead_s: 0.0,
        worker: String::new(),
    }
}
