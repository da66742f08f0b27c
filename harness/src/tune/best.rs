//! best.toml and the tune's one-line outcome: the defaults kept when no feasible trial beats
//! them, or the best trial's `[method]` block with its figures on the training and the
//! held-out test runs (and the other points of the front, commented). Does not: choose or run
//! the points (`super::validate`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use planner::methods::TunableValue;

use super::checked::{Checked, NO_EFFECT, Paired, commented, fmt, method_block, objectives_against};
use super::outcome::TuneOutcome;
use super::spec::TuneSpec;

/// No feasible trial beats the defaults on the training runs: best.toml keeps them (the best
/// trial beside them, commented).
///
/// # Errors
/// I/O errors.
pub fn keep_defaults(spec: &TuneSpec, checked: &[Checked], best_path: &Path) -> anyhow::Result<TuneOutcome> {
    let defaults = &checked[0];
    let best = &checked[1];
    let o = &spec.objectives[0];
    let values: Vec<TunableValue> =
        spec.space.iter().map(|p| spec.defaults[0].get(&p.key).expect("space keys are tunables")).collect();
    // The same figures in best.toml and in the message.
    let figures = format!(
        "{}; the best trial, {}: {}; on the held-out test runs {} and {}",
        fmt(defaults.train.objectives[0]),
        best.label,
        fmt(best.train.objectives[0]),
        fmt(defaults.test.objectives[0]),
        fmt(best.test.objectives[0]),
    );
    let mut toml = format!(
        "# harness tune {}: no feasible trial of {} ({} sampler, seed {}) beats the defaults on {} of the training runs\n# (defaults {figures}): keep the defaults.\n# Their values of the searched keys ({}):\n",
        spec.path.display(),
        spec.trials,
        spec.sampler.name(),
        spec.seed,
        o.column(),
        spec.scenarios[0].name,
    );
    toml.push_str(&method_block(spec, &values));
    let _ = write!(toml, "\n# The best trial, {}:\n", best.label);
    toml.push_str(&commented(&method_block(spec, best.params.as_deref().unwrap_or_default())));
    std::fs::write(best_path, toml).with_context(|| format!("cannot write {}", best_path.display()))?;
    Ok(TuneOutcome::Done {
        message: format!(
            "the defaults are the best setting found: no feasible trial of {} beats their {} on the training runs ({figures}); best.toml keeps them",
            spec.trials,
            o.column(),
        ),
    })
}

/// The best trial is what to take: best.toml holds its block and figures.
///
/// # Errors
/// I/O errors.
pub fn adopt_best(
    spec: &TuneSpec,
    checked: &[Checked],
    pairs: &[Option<Paired>],
    defaults_on_front: bool,
    best_path: &Path,
) -> anyhow::Result<TuneOutcome> {
    let defaults = &checked[0];
    let best = &checked[1];
    let o = &spec.objectives[0];
    let mut toml = format!(
        "# harness tune {}: {} of {} ({} sampler, seed {}), the best on {} of the training runs among the feasible trials.\n# On the {} training runs: {} (defaults {}); on the {} held-out test runs: {} (defaults {}).\n",
        spec.path.display(),
        best.label,
        spec.trials,
        spec.sampler.name(),
        spec.seed,
        o.column(),
        best.train.runs,
        fmt(best.train.objectives[0]),
        fmt(defaults.train.objectives[0]),
        best.test.runs,
        fmt(best.test.objectives[0]),
        fmt(defaults.test.objectives[0]),
    );
    if let Some(Some(p)) = pairs.first() {
        let _ = writeln!(
            toml,
            "# Paired on the test runs, {} / defaults: median {:.3}, 95% bootstrap interval [{:.3}, {:.3}] over {} runs ({} smaller, {} larger by more than {}).",
            o.metric, p.median_ratio, p.interval.0, p.interval.1, p.pairs, p.smaller, p.larger, NO_EFFECT
        );
    }
    let edges = super::space::edge_notes(&spec.space, best.params.as_deref().unwrap_or_default());
    for note in &edges {
        let _ = writeln!(toml, "# {note}.");
    }
    toml.push_str(&method_block(spec, best.params.as_deref().unwrap_or_default()));
    for other in checked.iter().skip(2) {
        let _ = write!(toml, "\n# Another point of the Pareto front, {}:\n", other.label);
        toml.push_str(&commented(&method_block(spec, other.params.as_deref().unwrap_or_default())));
    }
    std::fs::write(best_path, toml).with_context(|| format!("cannot write {}", best_path.display()))?;
    let same = |p: &Paired| {
        if p.pairs > 1 && p.interval.0 == p.interval.1 {
            "; every pair gives the same ratio: the test layouts do not tell the settings apart"
        } else {
            ""
        }
    };
    let head = match pairs.first() {
        Some(Some(p)) => format!(
            "{}: on the held-out test runs {}; paired ratio of {} to the defaults {:.3}, 95% interval [{:.3}, {:.3}] over {} runs ({} smaller, {} larger by more than {} in its unit){}",
            best.label,
            objectives_against(spec, &best.test, &defaults.test),
            o.metric,
            p.median_ratio,
            p.interval.0,
            p.interval.1,
            p.pairs,
            p.smaller,
            p.larger,
            NO_EFFECT,
            same(p)
        ),
        _ => format!(
            "{}: on the held-out test runs {}",
            best.label,
            objectives_against(spec, &best.test, &defaults.test)
        ),
    };
    let mut tail = if defaults_on_front {
        "; the defaults already lie on the front of the training runs".to_string()
    } else {
        String::new()
    };
    for note in &edges {
        tail.push_str("; ");
        tail.push_str(note);
    }
    Ok(TuneOutcome::Done { message: format!("{head}{tail}") })
}
