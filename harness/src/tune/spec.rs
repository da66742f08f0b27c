//! The `[tune]` table of a scenario file, read and checked: the method, the search space, the
//! objectives and constraints, the training and test layouts and the sampler. Every refusal
//! names the file, the line and the key. Does not: sample (`super::sampler`) or run
//! (`super::evaluate`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use planner::methods::{MethodKind, MethodSettings, TunableKind, TunableValue, settings};
use serde::Deserialize;

use super::objective::{Aggregate, Constraint, Objective};
use super::space::{Domain, Param};
use crate::run::metrics::{RUN_METRICS, is_run_metric};
use crate::scenario::{Scenario, fnv1a, line_of_key};

#[derive(Deserialize)]
struct TuneFile {
    tune: Option<TuneSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TuneSection {
    method: String,
    #[serde(default)]
    scenarios: Vec<PathBuf>,
    train_layouts: Vec<String>,
    test_layouts: Vec<String>,
    #[serde(default = "default_sampler")]
    sampler: String,
    trials: Option<usize>,
    #[serde(default = "default_batch")]
    batch_size: usize,
    #[serde(default)]
    seed: u64,
    startup_trials: Option<usize>,
    #[serde(default = "default_grid_points")]
    grid_points: usize,
    space: BTreeMap<String, ParamSection>,
    objectives: Vec<ObjectiveSection>,
    #[serde(default)]
    constraints: Vec<String>,
}

fn default_sampler() -> String {
    "tpe".into()
}
fn default_batch() -> usize {
    4
}
fn default_grid_points() -> usize {
    5
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamSection {
    min: Option<toml::Value>,
    max: Option<toml::Value>,
    #[serde(default)]
    log: bool,
    #[serde(default)]
    integer: bool,
    choices: Option<Vec<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveSection {
    metric: String,
    #[serde(default = "default_aggregate")]
    aggregate: String,
    #[serde(default = "default_direction")]
    direction: String,
}
fn default_aggregate() -> String {
    "median".into()
}
fn default_direction() -> String {
    "minimize".into()
}

/// Which sampler proposes the trials.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    /// Every combination of `grid_points` values per parameter, in order.
    Grid,
    /// Independent uniform draws (log-uniform for `log` ranges), one seeded stream per trial.
    Random,
    /// Tree-structured Parzen Estimator after `startup_trials` random ones.
    Tpe,
}

impl SamplerKind {
    /// The name in a tune file.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Grid => "grid",
            SamplerKind::Random => "random",
            SamplerKind::Tpe => "tpe",
        }
    }
}

/// A layout of one scenario.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LayoutRef {
    /// Index into [`TuneSpec::scenarios`].
    pub scenario: usize,
    /// Layout name.
    pub layout: String,
}

/// A checked `[tune]` table with the scenarios it runs on.
#[derive(Debug)]
pub struct TuneSpec {
    /// The tune file.
    pub path: PathBuf,
    /// FNV-1a of the tune file and of every scenario file it names: a journal belongs to one.
    pub hash: u64,
    /// The method tuned.
    pub method: MethodKind,
    /// The tune file's scenario first, then those of `scenarios`.
    pub scenarios: Vec<Scenario>,
    /// The defaults of each scenario's `[method]` (no lists).
    pub defaults: Vec<MethodSettings>,
    /// Training layouts (the objective's runs).
    pub train: Vec<LayoutRef>,
    /// Held-out layouts (the validation's runs).
    pub test: Vec<LayoutRef>,
    /// Generated layouts left out of either set because they are classified infeasible.
    pub infeasible_left_out: usize,
    /// The search space, in key order.
    pub space: Vec<Param>,
    /// The objectives (several: a Pareto front).
    pub objectives: Vec<Objective>,
    /// The constraints.
    pub constraints: Vec<Constraint>,
    /// The sampler.
    pub sampler: SamplerKind,
    /// Trials to run.
    pub trials: usize,
    /// Trials proposed together and run in parallel.
    pub batch_size: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Random trials before the model-based sampler starts.
    pub startup_trials: usize,
    /// Values per parameter of the grid sampler.
    pub grid_points: usize,
}

/// 1-based line of `key` in the `n`-th `[[section]]` table (0-based), or its header.
fn line_of_nth(text: &str, section: &str, n: usize, key: &str) -> usize {
    let header = format!("[[{section}]]");
    let mut seen = 0usize;
    let mut inside = false;
    let mut head = 0;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            inside = false;
            if l.replace(' ', "") == header {
                inside = seen == n;
                if inside {
                    head = i + 1;
                }
                seen += 1;
            }
        } else if inside && l.split('=').next().is_some_and(|k| k.trim() == key) {
            return i + 1;
        }
    }
    if head > 0 { head } else { line_of_key(text, "tune", "objectives") }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

fn value_of(kind: TunableKind, v: &toml::Value) -> Option<TunableValue> {
    match (kind, v) {
        (TunableKind::Real, v) => number(v).map(TunableValue::Real),
        (TunableKind::Integer, toml::Value::Integer(i)) => Some(TunableValue::Integer(*i)),
        (TunableKind::Bool, toml::Value::Boolean(b)) => Some(TunableValue::Bool(*b)),
        (TunableKind::Choice(names), toml::Value::String(s)) if names.contains(&s.as_str()) => {
            Some(TunableValue::Choice(s.clone()))
        }
        _ => None,
    }
}

/// Expands the layout names of one set (`rand#0..59`, a family, a layout) for one scenario.
fn expand_layouts(sc: &Scenario, names: &[String], at: &str) -> anyhow::Result<Vec<String>> {
    let mut out = Vec::new();
    for name in names {
        if let Some((family, range)) = name.split_once('#')
            && let Some((a, b)) = range.split_once("..")
        {
            let members = sc.families.get(family).ok_or_else(|| {
                anyhow!(
                    "{at}: {name:?}: {} has no generated family {family:?} (its families: {})",
                    sc.path.display(),
                    sc.families.keys().cloned().collect::<Vec<_>>().join(", ")
                )
            })?;
            let (a, b): (usize, usize) = match (a.parse(), b.parse()) {
                (Ok(a), Ok(b)) if a <= b => (a, b),
                _ => bail!("{at}: {name:?} is not FAMILY#FIRST..LAST with FIRST <= LAST"),
            };
            if b >= members.len() {
                bail!(
                    "{at}: {name:?}: family {family:?} of {} has {} members (#0..{})",
                    sc.path.display(),
                    members.len(),
                    members.len() - 1
                );
            }
            out.extend(members[a..=b].iter().cloned());
        } else if let Some(members) = sc.families.get(name) {
            out.extend(members.iter().cloned());
        } else if sc.layouts.contains_key(name) {
            out.push(name.clone());
        } else {
            bail!(
                "{at}: {} has no layout or family {name:?} (layouts: {}; families: {})",
                sc.path.display(),
                sc.layouts.keys().filter(|l| !l.contains('#')).cloned().collect::<Vec<_>>().join(", "),
                sc.families.keys().cloned().collect::<Vec<_>>().join(", ")
            );
        }
    }
    Ok(out)
}

/// The search space: every `[tune.space]` entry, a tunable `method` reads (`at` names a key's
/// line).
fn space_of(
    entries: &BTreeMap<String, ParamSection>,
    method: MethodKind,
    defaults: &planner::methods::MethodSettings,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<Vec<Param>> {
    let mut space = Vec::new();
    for (key, p) in entries {
        let where_ = at("tune.space", key);
        let Some(kind) = settings::kind_of(key) else {
            bail!(
                "{where_}: unknown parameter; the tunables are {}",
                settings::keys().collect::<Vec<_>>().join(", ")
            );
        };
        if !method.reads(key) {
            bail!("{where_}: {method} does not read it (its tunables: {})", method.tunables().join(", "));
        }
        space.push(param_of(key, kind, p, method, defaults, &where_)?);
    }
    if space.is_empty() {
        bail!("{}: nothing to search: [tune.space] is empty", at("tune.space", ""));
    }
    Ok(space)
}

/// One `[tune.space]` entry as a search parameter: a range (log, whole numbers) or choices,
/// every end of it a setting `method` accepts on top of `defaults`.
fn param_of(
    key: &str,
    kind: TunableKind,
    p: &ParamSection,
    method: MethodKind,
    defaults: &planner::methods::MethodSettings,
    where_: &str,
) -> anyhow::Result<Param> {
    let domain = match (&p.choices, &p.min, &p.max) {
        (Some(choices), None, None) => {
            if choices.is_empty() {
                bail!("{where_}: choices is empty");
            }
            let values = choices
                .iter()
                .map(|c| value_of(kind, c).ok_or_else(|| anyhow!("{where_}: choice {c} is not {kind}")))
                .collect::<anyhow::Result<Vec<_>>>()?;
            Domain::Choices(values)
        }
        (None, Some(lo), Some(hi)) => {
            let (Some(min), Some(max)) = (number(lo), number(hi)) else {
                bail!("{where_}: min and max must be numbers");
            };
            if matches!(kind, TunableKind::Bool | TunableKind::Choice(_)) {
                bail!("{where_}: takes {kind:?} values; give choices = [...], not a range");
            }
            // Whole numbers only: always for integer keys, on request for real ones
            // (`lookahead_s` in whole seconds, say).
            let integer = p.integer || kind == TunableKind::Integer;
            if integer {
                for (name, v) in [("min", min), ("max", max)] {
                    if v.fract() != 0.0 {
                        bail!("{where_}: {name} {v} is not a whole number (the values are whole numbers)");
                    }
                }
            }
            if !(min < max) {
                bail!("{where_}: min {min} is not below max {max}");
            }
            if p.log && min <= 0.0 {
                bail!("{where_}: log = true needs min > 0, got min = {min}");
            }
            Domain::Range { min, max, log: p.log, integer }
        }
        (None, None, None) if kind == TunableKind::Bool => {
            Domain::Choices(vec![TunableValue::Bool(false), TunableValue::Bool(true)])
        }
        _ => bail!("{where_}: give either min and max (with log, integer) or choices"),
    };
    let param = Param { key: key.to_string(), kind, domain };
    // Every end of the range (every choice) must be a setting the method accepts.
    let ends: Vec<TunableValue> = match &param.domain {
        Domain::Range { .. } => vec![param.at(0.0), param.at(1.0 - 1e-12)],
        Domain::Choices(c) => c.clone(),
    };
    for v in ends {
        let mut s = *defaults;
        s.set(key, &v).map_err(|e| anyhow!("{where_}: {e}"))?;
        if let Err((k, reason)) = s.validate() {
            bail!("{where_}: {v} is outside what {method} accepts: {k} {reason}");
        }
    }
    Ok(param)
}

/// The `[[tune.objectives]]` of the file at `path` (at least one; `at` names the key).
fn objectives_of(
    list: &[ObjectiveSection],
    path: &Path,
    text: &str,
    at: &str,
) -> anyhow::Result<Vec<Objective>> {
    if list.is_empty() {
        bail!("{at}: at least one objective");
    }
    let mut objectives = Vec::new();
    for (k, o) in list.iter().enumerate() {
        let here = |key: &str| {
            format!(
                "{}:{}: [[tune.objectives]] #{} {key}",
                path.display(),
                line_of_nth(text, "tune.objectives", k, key),
                k + 1
            )
        };
        objectives.push(objective_of(o, &here)?);
    }
    Ok(objectives)
}

/// One `[[tune.objectives]]` entry; `here` names its key's line.
fn objective_of(o: &ObjectiveSection, here: &dyn Fn(&str) -> String) -> anyhow::Result<Objective> {
    if !is_run_metric(&o.metric) {
        bail!(
            "{}: unknown metric {:?}; the metrics are {}",
            here("metric"),
            o.metric,
            RUN_METRICS.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", ")
        );
    }
    let aggregate = match o.aggregate.as_str() {
        "median" => Aggregate::Median,
        "p90" => Aggregate::P90,
        "max" => Aggregate::Max,
        "mean" => Aggregate::Mean,
        other => {
            bail!("{}: unknown aggregate {other:?}; expected median, p90, max or mean", here("aggregate"))
        }
    };
    let maximize = match o.direction.as_str() {
        "minimize" => false,
        "maximize" => true,
        other => {
            bail!("{}: unknown direction {other:?}; expected minimize or maximize", here("direction"))
        }
    };
    Ok(Objective { metric: o.metric.clone(), aggregate, maximize })
}

/// The defaults of the tune: each scenario's `[method]`, one value a key.
fn defaults_of(scenarios: &[Scenario]) -> anyhow::Result<Vec<planner::methods::MethodSettings>> {
    // Each scenario's [method] is the defaults: one value per key.
    let mut defaults = Vec::new();
    for sc in scenarios {
        if let Some((key, _)) = sc.file.method.given().into_iter().find(|(_, n)| *n > 1) {
            let sc_text = std::fs::read_to_string(&sc.path).unwrap_or_default();
            bail!(
                "{}:{}: [method] {key}: a tune file's [method] holds the defaults, one value a key; a list is a sweep axis (search ranges go in [tune.space])",
                sc.path.display(),
                line_of_key(&sc_text, "method", key)
            );
        }
        defaults.push(sc.method_settings_axis()[0].1);
    }

    Ok(defaults)
}

/// The layouts `names` name in every scenario (a family by its members), without repeats:
/// those to run, and every one named (the infeasible ones counted into `infeasible` and left
/// out of the first); `at` names the key's line.
fn layout_set(
    scenarios: &[Scenario],
    names: &[String],
    at: &str,
    infeasible: &mut usize,
) -> anyhow::Result<(Vec<LayoutRef>, Vec<LayoutRef>)> {
    let mut out = Vec::new();
    let mut named = Vec::new();
    for (si, sc) in scenarios.iter().enumerate() {
        for layout in expand_layouts(sc, names, at)? {
            let r = LayoutRef { scenario: si, layout };
            if named.contains(&r) {
                continue;
            }
            named.push(r.clone());
            if sc.is_infeasible(&r.layout) {
                *infeasible += 1;
                continue;
            }
            out.push(r);
        }
    }
    if out.is_empty() {
        bail!("{at}: no layout to run (empty, or every layout named is classified infeasible)");
    }
    Ok((out, named))
}

/// The sampler named `name`; `at` names its line.
fn sampler_of(name: &str, at: &str) -> anyhow::Result<SamplerKind> {
    Ok(match name {
        "grid" => SamplerKind::Grid,
        "random" => SamplerKind::Random,
        "tpe" => SamplerKind::Tpe,
        other => {
            bail!("{}: unknown sampler {other:?}; expected grid, random or tpe", at)
        }
    })
}

impl TuneSpec {
    /// Reads the scenario file at `path` with its `[tune]` table, and the scenario files that
    /// table names.
    ///
    /// # Errors
    /// Everything the scenario loader refuses, no `[tune]` table, and one line naming file,
    /// line and key for: an unknown parameter, one the method does not read, min above max,
    /// `log` with min <= 0, a value out of the method's range, an unknown metric or aggregate,
    /// a constraint that does not parse, empty or overlapping training and test sets.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let parsed: TuneFile = toml::from_str(&text).map_err(|e| {
            anyhow!("{}: {}", path.display(), robot::settings::describe_toml_error(&text, &e))
        })?;
        let Some(t) = parsed.tune else {
            bail!(
                "{}: no [tune] table (scenarios/README.md, section \"The `[tune]` table\", says what it holds)",
                path.display()
            );
        };
        let at = |section: &str, key: &str| {
            format!("{}:{}: [{section}] {key}", path.display(), line_of_key(&text, section, key))
        };
        let method: MethodKind = t.method.parse().map_err(|e| anyhow!("{}: {e}", at("tune", "method")))?;
        let mut scenarios = vec![Scenario::load(path)?];
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut hash_bytes = text.clone().into_bytes();
        for other in &t.scenarios {
            let p = dir.join(other);
            let sc = Scenario::load(&p).with_context(|| at("tune", "scenarios"))?;
            hash_bytes.extend(std::fs::read(&p).unwrap_or_default());
            scenarios.push(sc);
        }
        // Each scenario's [method] is the defaults: one value per key.
        let defaults = defaults_of(&scenarios)?;

        let space = space_of(&t.space, method, &defaults[0], &at)?;

        let objectives = objectives_of(&t.objectives, path, &text, &at("tune", "objectives"))?;
        let constraints = t
            .constraints
            .iter()
            .map(|c| Constraint::parse(c).map_err(|e| anyhow!("{}: {e}", at("tune", "constraints"))))
            .collect::<anyhow::Result<Vec<_>>>()?;

        let mut infeasible_left_out = 0;
        let mut set = |names: &[String], key: &str| {
            layout_set(&scenarios, names, &at("tune", key), &mut infeasible_left_out)
        };
        let (train, train_named) = set(&t.train_layouts, "train_layouts")?;
        let (test, test_named) = set(&t.test_layouts, "test_layouts")?;
        if let Some(both) = train_named.iter().find(|r| test_named.contains(r)) {
            bail!(
                "{}: layout {} of {} is also a training layout; training and test layouts must not overlap",
                at("tune", "test_layouts"),
                both.layout,
                scenarios[both.scenario].name
            );
        }

        let sampler = sampler_of(&t.sampler, &at("tune", "sampler"))?;
        if t.batch_size == 0 {
            bail!("{}: must be at least 1", at("tune", "batch_size"));
        }
        if t.grid_points < 2 {
            bail!("{}: must be at least 2", at("tune", "grid_points"));
        }
        let mut spec = Self {
            path: path.to_owned(),
            hash: fnv1a(&hash_bytes),
            method,
            scenarios,
            defaults,
            train,
            test,
            infeasible_left_out,
            space,
            objectives,
            constraints,
            sampler,
            trials: 0,
            batch_size: t.batch_size,
            seed: t.seed,
            startup_trials: 0,
            grid_points: t.grid_points,
        };
        let grid_size = super::space::grid_size(&spec.space, spec.grid_points);
        spec.trials = match (t.trials, sampler) {
            (Some(0), _) => bail!("{}: must be at least 1", at("tune", "trials")),
            (Some(n), SamplerKind::Grid) if n > grid_size => {
                bail!("{}: {n} trials, but the grid has {grid_size} points", at("tune", "trials"))
            }
            (Some(n), _) => n,
            (None, SamplerKind::Grid) => grid_size,
            (None, _) => bail!("{}: how many trials? (trials = N)", at("tune", "")),
        };
        spec.startup_trials = t.startup_trials.unwrap_or(spec.batch_size.max(10).min(spec.trials));
        Ok(spec)
    }

    /// Overrides the number of trials (`--trials`).
    ///
    /// # Errors
    /// Zero, or more than the grid has.
    pub fn set_trials(&mut self, n: usize) -> anyhow::Result<()> {
        if n == 0 {
            bail!("--trials must be at least 1");
        }
        if self.sampler == SamplerKind::Grid && n > super::space::grid_size(&self.space, self.grid_points) {
            bail!(
                "--trials {n}: the grid has {} points",
                super::space::grid_size(&self.space, self.grid_points)
            );
        }
        self.trials = n;
        Ok(())
    }

    /// The settings of scenario `scenario` with `values` (one per [`Self::space`] parameter).
    pub fn settings(&self, scenario: usize, values: &[TunableValue]) -> MethodSettings {
        let mut s = self.defaults[scenario];
        for (p, v) in self.space.iter().zip(values) {
            s.set(&p.key, v).expect("values come from the checked space");
        }
        s
    }
}

impl TuneSpec {
    /// Every metric the objectives and constraints name, once each, in order.
    pub fn metric_names(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for m in self.objectives.iter().map(|o| &o.metric).chain(self.constraints.iter().map(|c| &c.metric)) {
            if !out.contains(m) {
                out.push(m.clone());
            }
        }
        out
    }
}
