//! The end of a tune: trials.csv, pareto.csv and timing.csv; the defaults and the best setting
//! (each point of the front, up to [`MAX_VALIDATED`]) run on the held-out test layouts, with
//! medians, 90th percentiles, the paired ratio to the defaults run for run and its bootstrap
//! interval (validation.md, validation.csv); best.toml; summary.json; and the figures and
//! index.html (`super::figures`). Does not: run trials (`super::evaluate`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use planner::methods::TunableValue;
use serde_json::json;

use super::checked::{
    Checked, Paired, beaten, column_values, defaults_win, fmt, method_block, paired, same_point,
};
use super::evaluate::{TuneRun, evaluate, runs_of, summarise};
use super::outcome::TuneOutcome;
use super::spec::TuneSpec;
use super::trials::{self, TrialResult, ranked_front};
use crate::report::stats::quantile;
use crate::scenario::fnv1a;

/// Points of the front run on the test layouts (the front's best on the first objective
/// first).
pub const MAX_VALIDATED: usize = 8;

/// Why no trial is feasible, constraint by constraint.
fn infeasible_reasons(spec: &TuneSpec, results: &[TrialResult]) -> String {
    let mut parts = Vec::new();
    let with_failures = results.iter().filter(|t| t.failed_runs > 0).count();
    if with_failures > 0 {
        let first = results.iter().find_map(|t| t.note.clone()).unwrap_or_default();
        parts.push(format!("{with_failures} of {} trials had failed runs (first: {first})", results.len()));
    }
    for (k, c) in spec.constraints.iter().enumerate() {
        let broken: Vec<usize> = results.iter().map(|t| t.violations[k]).filter(|v| *v > 0).collect();
        if !broken.is_empty() {
            // The runs that break it, by how many trials they break it in (most first).
            let mut by_run: std::collections::BTreeMap<String, (usize, String)> = Default::default();
            for t in results {
                for item in t.broken.get(k).into_iter().flat_map(|b| b.split("; ")).filter(|s| !s.is_empty())
                {
                    let run = item.split(": ").next().unwrap_or(item).to_string();
                    let e = by_run.entry(run).or_insert((0, item.to_string()));
                    e.0 += 1;
                }
            }
            let mut runs: Vec<(usize, String)> = by_run.into_values().collect();
            runs.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
            let named: Vec<String> =
                runs.iter().take(4).map(|(n, first)| format!("{first} (in {n} trials)")).collect();
            let more =
                if runs.len() > 4 { format!(" and {} more runs", runs.len() - 4) } else { String::new() };
            parts.push(format!(
                "\"{}\" broken in {} of {} trials (by {}..{} of {} runs): {}{more}",
                c.text,
                broken.len(),
                results.len(),
                broken.iter().min().unwrap_or(&0),
                broken.iter().max().unwrap_or(&0),
                results.first().map_or(0, |t| t.runs),
                named.join(", ")
            ));
        }
    }
    if parts.is_empty() {
        parts.push("no objective has a value".into());
    }
    parts.join("; ")
}

/// What [`finish`] wrote and found: how the tune went, the validated settings and the
/// validation's text, for the figures and index.html (`super::figures`).
#[derive(Debug)]
pub struct Finished {
    /// How it went.
    pub outcome: TuneOutcome,
    /// The defaults and the validated front points.
    pub checked: Vec<Checked>,
    /// validation.md.
    pub markdown: String,
}

/// Writes every output of a finished tune into `out` but the figures, and says how it went.
///
/// # Errors
/// I/O errors.
pub fn finish(spec: &TuneSpec, out: &Path, results: &[TrialResult]) -> anyhow::Result<Finished> {
    let all: Vec<&TrialResult> = results.iter().collect();
    trials::write_csv(&out.join("trials.csv"), spec, &all)?;
    trials::write_timing(&out.join("timing.csv"), results)?;
    let front = ranked_front(spec, results);
    trials::write_csv(&out.join("pareto.csv"), spec, &front)?;

    let train_runs = runs_of(spec, &spec.train);
    let test_runs = runs_of(spec, &spec.test);
    // Front points that agree within the tolerance are one point: the first (best) stands for them.
    let mut picked: Vec<&TrialResult> = Vec::new();
    for t in &front {
        if picked.len() < MAX_VALIDATED && !picked.iter().any(|p| same_point(p, t)) {
            picked.push(t);
        }
    }
    let mut configs: Vec<Option<Vec<TunableValue>>> = vec![None];
    configs.extend(picked.iter().map(|t| Some(t.params.clone())));
    let on_test = evaluate(spec, &test_runs, &configs);
    let defaults_train = evaluate(spec, &train_runs, &[None]).remove(0).0;
    let mut checked = Vec::new();
    for (i, (outcomes, _)) in on_test.into_iter().enumerate() {
        let (label, params, train) = if i == 0 {
            (
                "defaults".to_string(),
                None,
                summarise(spec, usize::MAX, Vec::new(), &train_runs, &defaults_train),
            )
        } else {
            let t = picked[i - 1];
            (format!("trial {}", t.trial), Some(t.params.clone()), t.clone())
        };
        let test = summarise(spec, usize::MAX, params.clone().unwrap_or_default(), &test_runs, &outcomes);
        checked.push(Checked { label, params, train, test, test_runs: outcomes });
    }
    write_validation_csv(&out.join("validation.csv"), spec, &test_runs, &checked)?;

    let best_path = out.join("best.toml");
    let defaults = &checked[0];
    let names = spec.metric_names();
    let k0 = names.iter().position(|n| *n == spec.objectives[0].metric).unwrap_or(0);
    let seed = fnv1a(format!("{}/validation", spec.seed).as_bytes());
    let pairs: Vec<Option<Paired>> =
        checked.iter().skip(1).map(|c| paired(&defaults.test_runs, &c.test_runs, k0, seed)).collect();
    let defaults_on_front = defaults.train.feasible && !beaten(spec, &defaults.train, results);

    let outcome = if front.is_empty() {
        if best_path.exists() {
            std::fs::remove_file(&best_path)
                .with_context(|| format!("cannot remove {}", best_path.display()))?;
        }
        TuneOutcome::NoFeasible {
            message: format!("no trial met the constraints: {}", infeasible_reasons(spec, results)),
        }
    } else if defaults_win(spec, defaults, &checked[1]) {
        super::best::keep_defaults(spec, &checked, &best_path)?
    } else {
        super::best::adopt_best(spec, &checked, &pairs, defaults_on_front, &best_path)?
    };
    let md = validation_md(spec, results, &front, &checked, &pairs, defaults_on_front, &outcome);
    std::fs::write(out.join("validation.md"), &md)
        .with_context(|| format!("cannot write {}", out.join("validation.md").display()))?;
    let summary = json!({
        "tune": spec.path.display().to_string(),
        "method": spec.method.name(),
        "sampler": spec.sampler.name(),
        "seed": spec.seed,
        "trials": spec.trials,
        "batch_size": spec.batch_size,
        "feasible_trials": results.iter().filter(|t| t.feasible).count(),
        "front": front.iter().map(|t| t.trial).collect::<Vec<_>>(),
        "train_runs": train_runs.len(),
        "test_runs": test_runs.len(),
        "defaults_on_front": defaults_on_front,
        "outcome": match &outcome {
            TuneOutcome::Done { message } => message.clone(),
            TuneOutcome::NoFeasible { message } => message.clone(),
            _ => String::new(),
        },
    });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)? + "\n")?;
    Ok(Finished { outcome, checked, markdown: md })
}

fn write_validation_csv(
    path: &Path,
    spec: &TuneSpec,
    runs: &[TuneRun],
    checked: &[Checked],
) -> anyhow::Result<()> {
    let names = spec.metric_names();
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut header = vec!["setting".to_string(), "run".to_string()];
    header.extend(names.iter().cloned());
    header.push("error".into());
    w.write_record(&header)?;
    for c in checked {
        for (run, o) in runs.iter().zip(&c.test_runs) {
            let mut row = vec![c.label.clone(), run.key.clone()];
            row.extend(o.values.iter().map(|v| v.map_or_else(String::new, |x| format!("{x:.6}"))));
            row.push(o.error.clone().unwrap_or_default());
            w.write_record(&row)?;
        }
    }
    w.flush()?;
    Ok(())
}

/// "What should I set": the outcome, the best block when it is to be taken, and whether the
/// defaults lie on the front.
fn advice_md(spec: &TuneSpec, checked: &[Checked], defaults_on_front: bool, outcome: &TuneOutcome) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## What should I set\n");
    match outcome {
        TuneOutcome::Done { message } => {
            let _ = writeln!(s, "{message}\n");
            if let Some(best) = checked.get(1)
                && !defaults_win(spec, &checked[0], best)
            {
                let _ = writeln!(
                    s,
                    "```toml\n{}```\n",
                    method_block(spec, best.params.as_deref().unwrap_or_default())
                );
            }
            if defaults_on_front {
                let _ = writeln!(
                    s,
                    "No trial dominates the defaults on the training runs: they already lie on the front.\n"
                );
            }
        }
        TuneOutcome::NoFeasible { message } => {
            let _ = writeln!(s, "**No setting to recommend**: {message}.\n");
        }
        _ => {}
    }
    s
}

/// The defaults and the front's points on the training and test runs: objectives, medians and
/// 90th percentiles, the constraints met and the paired ratio.
fn front_table_md(spec: &TuneSpec, checked: &[Checked], pairs: &[Option<Paired>]) -> String {
    let names = spec.metric_names();
    let mut s = String::new();
    let mut header = vec!["setting".to_string(), "set".into(), "runs".into(), "failed".into()];
    for o in &spec.objectives {
        header.push(o.column());
    }
    for m in spec.objectives.iter().map(|o| &o.metric) {
        header.push(format!("median {m}"));
        header.push(format!("p90 {m}"));
    }
    header.push("constraints met".into());
    header.push(format!("paired ratio {} [95% CI]", spec.objectives[0].metric));
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
    for (i, c) in checked.iter().enumerate() {
        for (set, r, outcomes) in [("train", &c.train, None), ("test", &c.test, Some(&c.test_runs))] {
            let mut row =
                vec![c.label.clone(), set.to_string(), r.runs.to_string(), r.failed_runs.to_string()];
            row.extend(r.objectives.iter().map(|v| fmt(*v)));
            for o in &spec.objectives {
                let k = names.iter().position(|n| *n == o.metric).unwrap_or(0);
                match outcomes {
                    Some(out) => {
                        let v = column_values(out, k);
                        row.push(if v.is_empty() { "-".into() } else { format!("{:.3}", quantile(&v, 0.5)) });
                        row.push(if v.is_empty() { "-".into() } else { format!("{:.3}", quantile(&v, 0.9)) });
                    }
                    None => row.extend(["-".to_string(), "-".to_string()]),
                }
            }
            let met = r.violations.iter().all(|v| *v == 0) && r.failed_runs == 0;
            row.push(if met {
                "yes".into()
            } else {
                let broken: Vec<String> = spec
                    .constraints
                    .iter()
                    .zip(&r.violations)
                    .filter(|(_, v)| **v > 0)
                    .map(|(c, v)| format!("{} broken by {v} runs", c.text))
                    .chain((r.failed_runs > 0).then(|| format!("{} runs failed", r.failed_runs)))
                    .collect();
                format!("no: {}", broken.join("; "))
            });
            row.push(match (set, i) {
                ("test", i) if i > 0 => pairs[i - 1].map_or_else(
                    || "-".into(),
                    |p| {
                        format!(
                            "{:.3} [{:.3}, {:.3}] ({} runs)",
                            p.median_ratio, p.interval.0, p.interval.1, p.pairs
                        )
                    },
                ),
                _ => String::new(),
            });
            let _ = writeln!(s, "| {} |", row.join(" | "));
        }
    }
    s
}

#[allow(clippy::too_many_arguments)]
fn validation_md(
    spec: &TuneSpec,
    results: &[TrialResult],
    front: &[&TrialResult],
    checked: &[Checked],
    pairs: &[Option<Paired>],
    defaults_on_front: bool,
    outcome: &TuneOutcome,
) -> String {
    let mut s = String::new();
    let _ =
        writeln!(s, "# Tune of {} on {}: validation on held-out layouts\n", spec.method, spec.path.display());
    let layouts = |refs: &[super::spec::LayoutRef]| {
        let mut by: Vec<String> = Vec::new();
        for (si, sc) in spec.scenarios.iter().enumerate() {
            let n = refs.iter().filter(|r| r.scenario == si).count();
            if n > 0 {
                by.push(format!("{n} of {} ({})", sc.name, sc.model.name()));
            }
        }
        by.join(", ")
    };
    let _ = writeln!(
        s,
        "{} sampler, seed {}, {} trials in batches of {}; {} feasible. Training layouts: {}; test layouts: {} (never overlapping{}).\n",
        spec.sampler.name(),
        spec.seed,
        spec.trials,
        spec.batch_size,
        results.iter().filter(|t| t.feasible).count(),
        layouts(&spec.train),
        layouts(&spec.test),
        if spec.infeasible_left_out > 0 {
            format!("; {} generated layouts classified infeasible left out", spec.infeasible_left_out)
        } else {
            String::new()
        }
    );
    let constraints: Vec<&str> = spec.constraints.iter().map(|c| c.text.as_str()).collect();
    let _ = writeln!(
        s,
        "Objectives: {}. Constraints on every training run: {} (and every run completes: a trial with a failed run has no objective).\n",
        spec.objectives
            .iter()
            .map(|o| format!("{} {}", if o.maximize { "maximise" } else { "minimise" }, o.column()))
            .collect::<Vec<_>>()
            .join(", "),
        if constraints.is_empty() { "none".to_string() } else { constraints.join(", ") },
    );
    s.push_str(&advice_md(spec, checked, defaults_on_front, outcome));
    let _ = writeln!(s, "## Defaults and the front, on training and test runs\n");
    s.push_str(&front_table_md(spec, checked, pairs));
    let _ = writeln!(
        s,
        "\nOn the training runs the tuner keeps each trial's aggregates only (the medians and 90th percentiles per run are for the test runs, in validation.csv)."
    );
    let _ = writeln!(
        s,
        "\nThe paired ratio is the median over the test runs of the setting's value over the defaults' on the same run (below 1 the setting has the smaller value), with a 95% percentile-bootstrap interval. Trials on the front: {}; every trial in trials.csv, every test run in validation.csv.",
        if front.is_empty() {
            "none".to_string()
        } else {
            front.iter().map(|t| t.trial.to_string()).collect::<Vec<_>>().join(", ")
        }
    );
    s
}
