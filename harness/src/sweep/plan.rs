//! The plan of a sweep: every scenario expanded into its runs (the cartesian product of its
//! axes, deduplicated by what matters to each method), `--filter`, the run keys and ids, and
//! the names the runs' files get. Does not: run anything (`super::execute`).

use anyhow::{anyhow, bail};
use planner::methods::{MethodKind, MethodSettings};

use crate::run::series_file::SeriesFormat;
use crate::scenario::{Mode, Scenario, Variant, fnv1a};

/// One run to do.
#[derive(Clone, Debug)]
pub struct RunPlan {
    /// Index of its scenario.
    pub scenario: usize,
    /// Layout name.
    pub layout: String,
    /// Method.
    pub method: MethodKind,
    /// Step period [s] (`None` for `common` and external planners asked every control tick,
    /// whose runs do not depend on it).
    pub step_period_s: Option<f64>,
    /// Method settings (step period included).
    pub settings: MethodSettings,
    /// Simulator parameters.
    pub sim: sim::SimParams,
    /// Speed and teaching points of the task.
    pub task: crate::scenario::TaskVariant,
    /// Physics or kinematic.
    pub mode: Mode,
    /// What moved the arm: `kinematic`, `physics` (the ideal drive) or `physics-<drive>`
    /// (`physics-impedance`, `physics-velocity_pi`); one column of Table 5.
    pub plant: String,
    /// The settings that vary and matter for this method (its label `key=value,...` may be
    /// empty).
    pub variant: Variant,
    /// Readable unique key: scenario/layout/method/T/variant/mode; the sort order.
    pub key: String,
    /// Stable id: FNV-1a of the scenario file and the key, 16 hex digits.
    pub id: String,
    /// The file format of its time series (the scenario's `[sweep] series`, or the sweep's
    /// `--series`); not part of the key: the same run in either file.
    pub series_format: SeriesFormat,
}

impl RunPlan {
    /// What the run is, as the run pipeline takes it (`crate::run::pipeline`).
    pub fn run_key(&self) -> crate::run::pipeline::RunKey {
        crate::run::pipeline::RunKey {
            layout: self.layout.clone(),
            task: self.task,
            method: self.method,
            settings: self.settings,
            sim: self.sim,
            mode: self.mode,
            plant: self.plant.clone(),
        }
    }
}

/// The settings of a `[method]` combination's variant that `method` reads.
pub fn keep_relevant(method: MethodKind, settings: &Variant) -> Variant {
    settings.only(|k| method.reads(k))
}

/// A run's variant from its task, `[method]` and `[sim]` combinations' variants: the task's
/// first (its axes matter to every method), the `[method]` keys `method` reads, and in
/// physics the simulator's keys but the drive (which the plant names).
pub fn variant_label(
    method: MethodKind,
    mode: Mode,
    task: &Variant,
    settings: &Variant,
    sim: &Variant,
) -> Variant {
    let variant = task.clone().then(&keep_relevant(method, settings));
    if mode == Mode::Physics { variant.then(&sim.without("drive")) } else { variant }
}

/// A `--filter` expression: comma-separated `key=pattern` terms that must all match, where
/// a pattern may use `*`. Keys: scenario, robot, layout, method, step_period_s, variant, mode,
/// plant.
#[derive(Clone, Debug, Default)]
pub struct Filter {
    terms: Vec<(String, String)>,
}

fn glob(pattern: &str, text: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == text;
    }
    let mut rest = text;
    for (i, part) in parts.iter().enumerate() {
        if i == 0 {
            let Some(r) = rest.strip_prefix(part) else { return false };
            rest = r;
        } else if i == parts.len() - 1 {
            return rest.ends_with(part);
        } else {
            let Some(pos) = rest.find(part) else { return false };
            rest = &rest[pos + part.len()..];
        }
    }
    true
}

impl Filter {
    /// Parses `key=pattern,...`.
    ///
    /// # Errors
    /// Terms without `=` or with unknown keys.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        const KEYS: [&str; 8] =
            ["scenario", "robot", "layout", "method", "step_period_s", "variant", "mode", "plant"];
        let mut terms = Vec::new();
        for term in text.split(',').filter(|t| !t.trim().is_empty()) {
            let (k, v) =
                term.split_once('=').ok_or_else(|| anyhow!("--filter term {term:?} is not key=pattern"))?;
            let k = k.trim();
            if !KEYS.contains(&k) {
                bail!("--filter key {k:?} unknown; expected one of {}", KEYS.join(", "));
            }
            terms.push((k.to_string(), v.trim().to_string()));
        }
        Ok(Self { terms })
    }

    fn accepts(&self, fields: &[(&str, String)]) -> bool {
        self.terms.iter().all(|(k, pattern)| fields.iter().any(|(fk, fv)| fk == k && glob(pattern, fv)))
    }
}

/// The plant of a run: `kinematic`, `physics` (the ideal drive, the reference) or
/// `physics-<drive>`.
pub fn plant_name(mode: Mode, drive: sim::DriveKind) -> String {
    match (mode, drive) {
        (Mode::Kinematic, _) => "kinematic".into(),
        (Mode::Physics, sim::DriveKind::Ideal) => "physics".into(),
        (Mode::Physics, d) => format!("physics-{}", d.name()),
    }
}

/// Formats a step period for keys and tables (`0.75`).
pub fn fmt_period(t: f64) -> String {
    let s = format!("{t:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl RunPlan {
    /// The run of `method` (at `period`, `None` for a run that does not depend on one, with
    /// `settings`) on `layout` of scenario `sc` (index `si` of the sweep's), with simulator
    /// parameters, task variant and mode, labelled `variant`: its plant, key and id as the
    /// sweep names them (`harness run` and the Python package's runs are named the same way).
    pub fn new(
        sc: &Scenario,
        si: usize,
        layout: &str,
        (method, period, settings): (MethodKind, Option<f64>, MethodSettings),
        (sim, task, mode): (sim::SimParams, crate::scenario::TaskVariant, Mode),
        variant: Variant,
    ) -> Self {
        let plant = plant_name(mode, sim.drive);
        let t = period.map_or_else(|| "-".to_string(), fmt_period);
        let key = format!(
            "{}/{layout}/{}/{t}/{}/{}",
            sc.name,
            method.name(),
            if variant.is_empty() { "default".to_string() } else { variant.label() },
            plant
        );
        let id = format!("{:016x}", fnv1a(format!("{:016x}/{key}", sc.hash).as_bytes()));
        RunPlan {
            scenario: si,
            layout: layout.to_string(),
            method,
            step_period_s: period,
            settings,
            sim,
            task,
            mode,
            plant,
            variant,
            key,
            id,
            series_format: sc.series_format(),
        }
    }
}

/// Expands the scenarios into their runs, deduplicated and sorted by key.
pub fn expand(scenarios: &[Scenario], filter: &Filter) -> Vec<RunPlan> {
    let mut plans: Vec<RunPlan> = Vec::new();
    // The keys planned so far: a run that differs only in what its method does not read is
    // planned once (a set, so that a long list plans in linear time).
    let mut keys = std::collections::HashSet::new();
    for (si, sc) in scenarios.iter().enumerate() {
        for layout in sc.layout_names() {
            // Generated layouts classified infeasible are not run (they are counted in the
            // statistics with their reason).
            if sc.is_infeasible(&layout) {
                continue;
            }
            for method in sc.methods() {
                // common and external planners asked every control tick run once whatever T;
                // diffik at the servo tick and, when asked, also with its tick at every step
                // period (`control_tick_s=T`).
                let periods: Vec<Option<f64>> = match method {
                    _ if sc.runs_free_of_step_period(method) => vec![None],
                    MethodKind::DiffIk => {
                        std::iter::once(None).chain(sc.step_periods_s().into_iter().map(Some)).collect()
                    }
                    _ => sc.step_periods_s().into_iter().map(Some).collect(),
                };
                for period in periods {
                    for (mlabel, mut settings) in sc.method_settings_axis() {
                        let mut mlabel = mlabel;
                        if let Some(t) = period {
                            settings.step_period_s = t;
                            if method == MethodKind::DiffIk {
                                if !settings.diffik_at_step_period {
                                    continue;
                                }
                                settings.control_tick_s = t;
                                mlabel = Variant::new()
                                    .with("control_tick_s", fmt_period(t))
                                    .then(&mlabel.without("control_tick_s"));
                            }
                        }
                        for (tlabel, task) in sc.task_axis() {
                            for (slabel, simp) in sc.sim_axis() {
                                for mode in sc.modes() {
                                    let variant = variant_label(method, mode, &tlabel, &mlabel, &slabel);
                                    let plan = RunPlan::new(
                                        sc,
                                        si,
                                        &layout,
                                        (method, period, settings),
                                        (simp, task, mode),
                                        variant,
                                    );
                                    let t = period.map_or_else(|| "-".to_string(), fmt_period);
                                    let fields = [
                                        ("scenario", sc.name.clone()),
                                        ("robot", sc.model.name().to_string()),
                                        ("layout", layout.clone()),
                                        ("method", method.name().to_string()),
                                        ("step_period_s", t),
                                        ("variant", plan.variant.label()),
                                        ("mode", mode.name().to_string()),
                                        ("plant", plan.plant.clone()),
                                    ];
                                    if !filter.accepts(&fields) || !keys.insert(plan.key.clone()) {
                                        continue;
                                    }
                                    plans.push(plan);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    plans.sort_by(|a, b| a.key.cmp(&b.key));
    plans
}

/// Gives every plan the series format `over` (a sweep's `--series`), if given, over its
/// scenario's.
pub fn set_series_format(plans: &mut [RunPlan], over: Option<SeriesFormat>) {
    if let Some(format) = over {
        plans.iter_mut().for_each(|p| p.series_format = format);
    }
}

/// A run's time series relative to the output folder (`series/` + [`series_name`]), as
/// runs.csv and summary.json name it.
pub fn series_path(plan: &RunPlan) -> String {
    format!("series/{}", series_name(plan))
}

/// File name of a run's time series (from its key; `.parquet` or `.csv` by its format).
pub fn series_name(plan: &RunPlan) -> String {
    let safe: String = plan
        .key
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '=' { c } else { '_' })
        .collect();
    format!("{safe}.{}", plan.series_format.extension())
}
