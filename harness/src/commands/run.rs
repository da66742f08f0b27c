//! `harness run`: one run of a scenario, with its time series and summary.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use anyhow::anyhow;
use planner::methods::{MethodKind, ViaRule};
use serde_json::{Value, json};

use crate::external::{ExternalSpec, InProcessPlanner};
use crate::run::closed_loop::RunRecord;
use crate::run::metrics::Metrics;
use crate::run::pipeline;
use crate::run::summary as output;
use crate::scenario::Mode;
use crate::scenario::{Scenario, Variant};

/// Parses a mode name.
///
/// # Errors
/// Unknown names.
pub fn parse_mode(mode: &str) -> anyhow::Result<Mode> {
    match mode {
        "physics" => Ok(Mode::Physics),
        "kinematic" => Ok(Mode::Kinematic),
        other => Err(anyhow!("unknown mode {other:?}; expected physics or kinematic")),
    }
}

/// The mode `mode` names, or the scenario's first `[sweep] modes` without one.
///
/// # Errors
/// Unknown names.
pub fn mode_of(sc: &Scenario, mode: Option<&str>) -> anyhow::Result<Mode> {
    mode.map_or_else(|| Ok(sc.modes()[0]), parse_mode)
}

/// Parses a drive name (`ideal`, `impedance`, `velocity_pi`).
///
/// # Errors
/// Unknown names.
pub fn parse_drive(drive: &str) -> anyhow::Result<sim::DriveKind> {
    match drive {
        "ideal" => Ok(sim::DriveKind::Ideal),
        "impedance" => Ok(sim::DriveKind::Impedance),
        "velocity_pi" => Ok(sim::DriveKind::VelocityPi),
        other => Err(anyhow!("unknown drive {other:?}; expected ideal, impedance or velocity_pi")),
    }
}

/// Applies one `--set KEY=VALUE` to `settings`.
///
/// # Errors
/// Not `KEY=VALUE`, an unknown key, one `method` does not read, a value of the wrong kind.
pub fn apply_set(
    method: MethodKind,
    settings: &mut planner::methods::MethodSettings,
    kv: &str,
) -> anyhow::Result<()> {
    use planner::methods::settings::{keys, kind_of};
    let (key, value) = kv.split_once('=').ok_or_else(|| anyhow!("--set {kv:?} is not KEY=VALUE"))?;
    let key = key.trim();
    let Some(kind) = kind_of(key) else {
        return Err(anyhow!(
            "--set {key}: unknown tunable; the tunables are {}",
            keys().collect::<Vec<_>>().join(", ")
        ));
    };
    if !method.reads(key) {
        return Err(anyhow!(
            "--set {key}: {method} does not read it (its tunables: {})",
            method.tunables().join(", ")
        ));
    }
    let v = planner::methods::TunableValue::parse(kind, value).map_err(|e| anyhow!("--set {key}: {e}"))?;
    settings.set(key, &v).map_err(|e| anyhow!("--set {key}: {e}"))
}

/// What `harness run` runs: one (method, layout, step period, plant) of a scenario.
#[derive(Clone, Debug)]
pub struct RunArgs<'a> {
    /// The scenario file.
    pub scenario: &'a Path,
    /// The run.
    pub request: RunRequest<'a>,
    /// Output folder.
    pub out: &'a Path,
}

/// One run of a loaded scenario: the method, the layout, and what overrides the scenario's
/// first values (`harness run`'s flags, the Python package's `Scenario.run` arguments).
#[derive(Clone, Copy, Debug)]
pub struct RunRequest<'a> {
    /// The method.
    pub method: MethodKind,
    /// The layout name.
    pub layout: &'a str,
    /// Step period of cp / cp-opt [s] (default: the scenario's first).
    pub step_period: Option<f64>,
    /// Via rule of `common` (default: the scenario's first).
    pub via: Option<ViaRule>,
    /// `physics` or `kinematic` (default: the scenario's first `[sweep] modes`).
    pub mode: Option<&'a str>,
    /// Drive of the physics mode (default: the scenario's first).
    pub drive: Option<&'a str>,
    /// `KEY=VALUE` tunables set on top of the scenario's `[method]` (`--set`).
    pub set: &'a [String],
    /// A planner in this process for an `ext:NAME` method, and the spec it is run under (the
    /// scenario's `[external.NAME]` or `ExternalSpec::in_process`).
    pub in_process: Option<(&'a ExternalSpec, &'a Mutex<dyn InProcessPlanner>)>,
    /// Copy an external planner's stderr to ours as it writes it.
    pub echo_stderr: bool,
    /// Set from outside to end the run between two physics steps (Ctrl-C in Python).
    pub stop: Option<&'a AtomicBool>,
}

impl<'a> RunRequest<'a> {
    /// `method` on `layout`, everything else the scenario's first.
    pub fn new(method: MethodKind, layout: &'a str) -> Self {
        Self {
            method,
            layout,
            step_period: None,
            via: None,
            mode: None,
            drive: None,
            set: &[],
            in_process: None,
            echo_stderr: false,
            stop: None,
        }
    }
}

/// One run in memory: what `harness run` writes (`summary.json`, the series from `record`).
#[derive(Debug)]
pub struct RunOutput {
    /// Everything recorded.
    pub record: RunRecord,
    /// Its metrics (`None` when it failed).
    pub metrics: Option<Metrics>,
    /// `summary.json`, and where the run started.
    pub summary: output::RunSummary,
    /// What the run took that was not asked for (the first value of a scenario's lists).
    pub notes: Vec<String>,
    /// The run as a sweep would plan it (its scenario index 0): its key, id and the settings
    /// it ran with, for tables of runs made one by one.
    pub plan: crate::sweep::plan::RunPlan,
}

/// What a run of a request is, before it runs: its mode, settings, simulator parameters,
/// plant, its plan as a sweep names it, and the notes of what it took unasked.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Physics or kinematic.
    pub mode: crate::scenario::Mode,
    /// The method's settings (step period and `--set` applied).
    pub settings: planner::methods::MethodSettings,
    /// The simulator's (drive applied).
    pub sim: sim::SimParams,
    /// `kinematic`, `physics`, `physics-impedance`, ...
    pub plant: String,
    /// The run as a sweep would plan it (scenario index 0).
    pub plan: crate::sweep::plan::RunPlan,
    /// What it took that was not asked for, and what it was given.
    pub notes: Vec<String>,
}

/// Checks `request` against `scenario` and works out what the run will be, without running
/// it (the Python package rebuilds an unpickled run's plan with it).
///
/// # Errors
/// As [`execute`].
pub fn prepare(scenario: &Scenario, request: &RunRequest<'_>) -> anyhow::Result<Prepared> {
    let RunRequest { method, layout, step_period, via, mode, drive, set, in_process, .. } = *request;
    let mode = mode_of(scenario, mode)?;
    if let MethodKind::External(name) = method
        && scenario.external_of(method).is_none()
        && in_process.is_none()
    {
        return Err(anyhow!(
            "--method {name}: {} has no [external.{}] section",
            scenario.source.shown(),
            name.short()
        ));
    }
    scenario.task(layout)?;
    let notes = notes_of(scenario, request, mode);
    let step_period = step_period.unwrap_or(scenario.step_periods_s()[0]);
    let (_, mut settings) =
        scenario.method_settings_axis().into_iter().next().expect("at least one combination");
    settings.step_period_s = step_period;
    if let Some(v) = via {
        if !method.reads("via") {
            return Err(anyhow!(
                "--via: {method} does not read it (its tunables: {})",
                method.tunables().join(", ")
            ));
        }
        settings.via = v;
    }
    for kv in set {
        apply_set(method, &mut settings, kv)?;
    }
    settings.validate().map_err(|(k, r)| {
        let flag =
            if set.iter().any(|kv| kv.split('=').next().map(str::trim) == Some(k)) { "--set " } else { "--" };
        anyhow!("{flag}{k}: {r}")
    })?;
    let (_, mut sim) = scenario.sim_axis().into_iter().next().expect("at least one combination");
    if let Some(d) = drive {
        sim.drive = parse_drive(d)?;
        sim::Sim::new(&scenario.model, &[], sim).map_err(|e| anyhow!("--drive {d}: {e}"))?;
    }
    let plant = crate::sweep::plan::plant_name(mode, sim.drive);
    let mut notes = notes;
    let reads_period = !scenario.runs_free_of_step_period(method) && method != MethodKind::DiffIk;
    let period_note = match method {
        _ if reads_period => format!(", step period {step_period} s"),
        MethodKind::DiffIk => format!(", servo tick {} s", settings.control_tick_s),
        _ => String::new(),
    };
    notes.push(format!("this run: {method} on layout {layout}, plant {plant}{period_note}"));
    notes.extend(unread(method, request, mode, reads_period));
    // Named as the sweep names its runs, so that runs made one by one make tables too.
    let period =
        (!scenario.runs_free_of_step_period(method) && method != MethodKind::DiffIk).then_some(step_period);
    let plan = crate::sweep::plan::RunPlan::new(
        scenario,
        0,
        layout,
        (method, period, settings),
        (sim, scenario.first_task(), mode),
        variant_of(scenario, request, mode, &settings),
    );
    Ok(Prepared { mode, settings, sim, plant, plan, notes })
}

/// What the request gave that this run does not read, one note each (a sweep's switch given
/// to one run, a drive to exact integration, a step period to a method at its servo tick).
fn unread(method: MethodKind, request: &RunRequest<'_>, mode: Mode, reads_period: bool) -> Vec<String> {
    let mut notes = Vec::new();
    if request.drive.is_some() && mode == Mode::Kinematic {
        notes.push("drive= is not read by a kinematic run: exact integration has no drive".to_string());
    }
    if request.step_period.is_some() && !reads_period {
        notes.push(format!(
            "step_period_s= is not read by {method}: it commands every servo tick (control_tick_s=T runs it at T)"
        ));
    }
    if request.set.iter().any(|kv| kv.split('=').next().map(str::trim) == Some("diffik_at_step_period")) {
        notes.push("diffik_at_step_period is a sweep's switch (whether it also runs diffik at every step period); one run runs at control_tick_s (control_tick_s=T runs it at T)".to_string());
    }
    notes
}

/// The variant label a sweep gives this run: the first `[method]` combination's keys the
/// method reads with what `--via` and `--set` gave in their place, the task's first
/// combination, and in physics the simulator's (not the drive, which the plant names); so
/// that a run made alone has the key and id of the same run in a sweep.
fn variant_of(
    scenario: &Scenario,
    request: &RunRequest<'_>,
    mode: Mode,
    s: &planner::methods::MethodSettings,
) -> Variant {
    let RunRequest { method, via, set, .. } = *request;
    // The keys of `--set KEY=VALUE` (the user's words; the values are read from `s`).
    let key_of = |kv: &str| kv.split('=').next().unwrap_or_default().trim().to_string();
    let mut parts = scenario.method_settings_axis().swap_remove(0).0;
    let given = via.map(|_| "via".to_string()).into_iter().chain(set.iter().map(|kv| key_of(kv)));
    for key in given.filter(|k| k != "diffik_at_step_period") {
        let value = s.get(&key).map(|v| v.cell()).unwrap_or_default();
        parts = parts.set(&key, value);
    }
    crate::sweep::plan::variant_label(
        method,
        mode,
        &scenario.task_axis().swap_remove(0).0,
        &parts,
        &scenario.sim_axis().swap_remove(0).0,
    )
}

/// Runs one (method, layout, step period) of a loaded scenario, in memory. A run that fails
/// is an `Ok` output with its error in `record.error` and no metrics.
///
/// # Errors
/// Bad input: an unknown mode, drive, layout or tunable, a value out of range, an external
/// method without its section.
pub fn execute(scenario: &Scenario, request: &RunRequest<'_>) -> anyhow::Result<RunOutput> {
    let RunRequest { method, layout, in_process, echo_stderr, stop, .. } = *request;
    let Prepared { mode, settings, plant, plan, notes, .. } = prepare(scenario, request)?;
    let key = plan.run_key();
    let run = pipeline::prepare(scenario, &key)?.with_launch(|launch| {
        match in_process {
            Some((spec, planner)) => Some(crate::external::Launch {
                in_process: Some(planner),
                ..scenario.launch_of(spec, method, layout, &key.plant)
            }),
            None => launch,
        }
        .map(|l| crate::external::Launch { echo_stderr, ..l })
    });
    let never = AtomicBool::new(false);
    let (record, metrics) = run.execute(stop.unwrap_or(&never));
    let identity = output::RunIdentity {
        scenario: scenario.name.clone(),
        robot: scenario.model.name().to_string(),
        layout: layout.to_string(),
        method: method.name().to_string(),
        step_period_s: settings.step_period_s,
        mode: mode.name().to_string(),
        plant: plant.to_string(),
        tunables: tunable_values(method, &settings),
    };
    let mut summary = output::RunSummary::of(identity, &record, metrics.as_ref());
    // Where the run started: the start every method takes (DESIGN 4.6; `harness layouts` prints
    // it per layout without running), or the scenario's pinned `start_psi_rad`.
    summary.start = record.samples.first().map(|first| {
        let mut start = super::fk::configuration(&scenario.model, &first.q);
        start["pinned"] = json!(scenario.file.task.start_psi_rad.is_some());
        start
    });
    Ok(RunOutput { record, metrics, summary, notes, plan })
}

/// What one run of `scenario` for `request` took that was not asked for (the first value of
/// each of the scenario's lists, which `harness sweep` would all run) and what it was given
/// (`--drive`, `--via`, `--set`), one note each.
fn notes_of(scenario: &Scenario, request: &RunRequest<'_>, mode: Mode) -> Vec<String> {
    let RunRequest { method, step_period, via, drive, set, .. } = *request;
    let method_axis = scenario.method_settings_axis();
    let sim_axis = scenario.sim_axis();
    let task_axis = scenario.task_axis();
    let mode_label = Variant::new().with("mode", mode.name().to_string());
    let modes = if request.mode.is_some() { 1 } else { scenario.modes().len() };
    let periods = scenario.step_periods_s();
    let period_label = Variant::new().with("step_period_s", step_period.unwrap_or(periods[0]).to_string());
    let reads_period = !scenario.runs_free_of_step_period(method);
    let period_count = if step_period.is_none() && reads_period { periods.len() } else { 1 };
    // Exact integration has no drive: a `[sim] drive` list is not a choice it took.
    let kinematic = matches!(mode, Mode::Kinematic);
    let sim_label = |l: &Variant| if kinematic { l.without("drive") } else { l.clone() };
    let sim_first = sim_label(&sim_axis[0].0);
    let sim_count =
        sim_axis.iter().map(|(l, _)| sim_label(l)).collect::<std::collections::BTreeSet<_>>().len();
    // What the request gives is not a first value the run took: its keys leave the note.
    let given: Vec<&str> = drive
        .map(|_| "drive")
        .into_iter()
        .chain(via.map(|_| "via"))
        .chain(set.iter().map(|kv| kv.split('=').next().unwrap_or_default().trim()))
        .collect();
    // Of the `[method]` lists, only the keys this method reads are a choice it took.
    let relevant = |l: &Variant| crate::sweep::plan::keep_relevant(method, l);
    let method_first = relevant(&method_axis[0].0);
    let method_count =
        method_axis.iter().map(|(l, _)| relevant(l)).collect::<std::collections::BTreeSet<_>>().len();
    let firsts: Vec<String> = [&method_first, &sim_first, &task_axis[0].0, &mode_label, &period_label]
        .into_iter()
        .zip([method_count, sim_count, task_axis.len(), modes, period_count])
        .filter(|(label, n)| *n > 1 && !label.is_empty())
        .flat_map(|(label, _)| {
            label
                .without_keys(&given)
                .settings()
                .iter()
                .map(|s| format!("{}={}", s.key, s.value))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut notes = Vec::new();
    if !firsts.is_empty() {
        notes.push(format!(
            "{} has lists; this run takes the first value of each ({}); `harness sweep` runs them all",
            scenario.source.shown(),
            firsts.join(", ")
        ));
    }
    if !given.is_empty() {
        notes.push(format!("this run was given {}", given.join(", ")));
    }
    notes
}

/// Runs one (method, layout, step period) of a scenario and writes it to `out`.
/// Returns the summary; exit code 2 for bad input, 1 when the run itself failed.
///
/// # Errors
/// `(exit code, error)`.
pub fn run(args: &RunArgs<'_>) -> Result<Value, (u8, anyhow::Error)> {
    let input = |e: anyhow::Error| (2u8, e);
    let scenario = Scenario::load(args.scenario).map_err(input)?;
    for w in &scenario.warnings {
        eprintln!("harness: warning: {w}");
    }
    // One run is where a planner is debugged: its stderr goes to ours as it writes it.
    let request = RunRequest { echo_stderr: true, ..args.request };
    let o = execute(&scenario, &request).map_err(input)?;
    for n in &o.notes {
        eprintln!("harness: note: {n}");
    }
    let out = args.out;
    output::write_run(out, &o.summary, &o.record, o.metrics.as_ref()).map_err(input)?;
    match &o.record.error {
        Some(e) => Err((1, anyhow!("run failed: {e} (partial results in {})", out.display()))),
        None => Ok(o.summary.to_json()),
    }
}

/// The values of the tunables `method` reads, as this run used them.
pub fn tunable_values(
    method: MethodKind,
    s: &planner::methods::MethodSettings,
) -> serde_json::Map<String, Value> {
    method.tunables().iter().map(|k| (k.to_string(), json!(s.get(k)))).collect()
}

/// Each tunable `method` reads, described: the value these settings give it, its default,
/// its bounds (`min`, `max`, `range` in words) or `choices`, its unit and every method (of
/// the built-in ones) that reads it (the Python package's `Scenario.tunables`).
pub fn tunable_info(method: MethodKind, s: &planner::methods::MethodSettings) -> Value {
    use planner::methods::TunableKind;
    use planner::methods::settings::{bounds_of, kind_of};
    use planner::methods::tunable::unit_of;
    let defaults = planner::methods::MethodSettings::default();
    let info = |k: &str| {
        let kind = kind_of(k);
        let bounds = bounds_of(k);
        json!({
            "value": s.get(k),
            "default": defaults.get(k),
            "kind": match kind {
                Some(TunableKind::Real) => "real",
                Some(TunableKind::Integer) => "integer",
                Some(TunableKind::Bool) => "bool",
                Some(TunableKind::Choice(_)) => "choice",
                None => "unknown",
            },
            "min": bounds.and_then(|b| b.min),
            "min_exclusive": bounds.is_some_and(|b| b.min_exclusive),
            "max": bounds.and_then(|b| b.max),
            "range": match kind {
                Some(TunableKind::Choice(names)) => names.join(", "),
                Some(TunableKind::Bool) => "true, false".to_string(),
                _ => bounds.map_or_else(String::new, |b| b.text.to_string()),
            },
            "choices": match kind {
                Some(TunableKind::Choice(names)) => json!(names),
                _ => Value::Null,
            },
            "unit": unit_of(k),
            "methods": MethodKind::ALL.iter().filter(|m| m.reads(k)).map(|m| m.name()).collect::<Vec<_>>(),
        })
    };
    Value::Object(method.tunables().iter().map(|k| (k.to_string(), info(k))).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tunable_of_every_method_has_its_value_printed() {
        let settings = planner::methods::MethodSettings::default();
        for method in [MethodKind::Common, MethodKind::Cp, MethodKind::CpOpt, MethodKind::DiffIk] {
            let values = tunable_values(method, &settings);
            for key in method.tunables() {
                assert!(!values[*key].is_null(), "{}: {key} has no value in the run summary", method.name());
            }
        }
    }
}
