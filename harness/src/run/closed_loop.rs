//! The closed loop: a planning method and the simulator (or exact integration) together for
//! one full circle, recorded at a fixed tick (DESIGN 5).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::external::{ExternalMethod, Launch};
use planner::methods::{self, Method, MethodKind, MethodSettings, Task};
use planner::{JointVector, Kinematics, Pose};
use sim::interface::{CommandMonitor, InterfaceLimits};
use sim::{Sim, SimParams};

pub use super::record::{RunRecord, Sample};
pub use crate::scenario::Mode;

/// Everything one run needs.
#[derive(Clone, Debug)]
pub struct RunSpec<'a> {
    /// Robot, path, obstacles, teaching points.
    pub task: Task<'a>,
    /// The method.
    pub method: MethodKind,
    /// Its settings.
    pub settings: MethodSettings,
    /// Simulator parameters (the physics step is also the integration step of `Kinematic`).
    pub sim: SimParams,
    /// Physics or kinematic.
    pub mode: Mode,
    /// Recording tick [s] (default 0.01).
    pub record_tick_s: f64,
    /// How to start the planner when `method` is external (`ext:NAME`).
    pub external: Option<Launch<'a>>,
    /// The largest plausible tool error [m] (`[task] plausible_error_m`; `None`:
    /// [`super::record::PLAUSIBLE_SHARE_OF_RADIUS`] of the circle's radius).
    pub plausible_error_m: Option<f64>,
    /// The robot's collision geometry the verdict checks (`None`: the capsule model).
    pub geometry: Option<&'a robot::geometry::RobotGeometry>,
    /// Where the verdict's allowed pairs came from, as runs.csv's `acm` column says it
    /// (`crate::scenario::Scenario::acm_shown`; `None` without a collision geometry).
    pub acm: Option<String>,
}

impl<'a> RunSpec<'a> {
    /// The run of `method` on `task` with `settings`, the simulator's `sim` and `mode`, and
    /// what every run of the scenario `sc` shares: its recording tick and plausibility bound
    /// (`[task] plausible_error_m`), and `external`, the launch of an `ext:NAME` method.
    #[allow(clippy::too_many_arguments)] // one run's choices, each a sweep axis
    pub fn of(
        sc: &'a crate::scenario::Scenario,
        task: Task<'a>,
        method: MethodKind,
        settings: MethodSettings,
        sim: SimParams,
        mode: Mode,
        external: Option<Launch<'a>>,
    ) -> Self {
        Self {
            task,
            method,
            settings,
            sim,
            mode,
            record_tick_s: sc.record_tick_s(),
            external,
            plausible_error_m: sc.file.task.plausible_error_m,
            geometry: sc.geometry.as_deref(),
            acm: sc.acm_shown(),
        }
    }
}

enum Plant {
    Physics(Box<Sim>),
    /// Exact integration; the monitor counts the command stream's limit violations at the
    /// drive tick, as the simulator's interface does.
    Kinematic {
        q: JointVector,
        qdot: JointVector,
        monitor: Box<CommandMonitor>,
        ticks: u64,
    },
}

/// Runs `spec` for one full turn of the circle. Failures end the run early and are kept in
/// the record with everything recorded until then.
pub fn run(spec: &RunSpec<'_>) -> RunRecord {
    run_until(spec, &AtomicBool::new(false))
}

/// [`run`], ended early when `stop` is set (looked at every 10 ms of simulated time): the run
/// is then failed with "interrupted" and `record.interrupted` (the Python package's Ctrl-C).
pub fn run_until(spec: &RunSpec<'_>, stop: &AtomicBool) -> RunRecord {
    let wall = Instant::now();
    let mut record = RunRecord::default();
    if let Err(e) = run_into(spec, &mut record, stop) {
        record.error = Some(format!("{e:#}"));
        // A run that fails once the harness was asked to stop (a planner's wait given up,
        // `crate::external::interrupt`) is interrupted, not failed: a resume runs it again.
        record.interrupted |= stop.load(Ordering::Relaxed) || crate::external::interrupt::requested();
    }
    record.wall_time_s = wall.elapsed().as_secs_f64();
    record
}

fn run_into(spec: &RunSpec<'_>, record: &mut RunRecord, stop: &AtomicBool) -> anyhow::Result<()> {
    let task = spec.task;
    let model = task.model;
    let planning = Instant::now();
    record.acm = spec.acm.clone();
    record.plausible_error_m =
        spec.plausible_error_m.unwrap_or_else(|| super::record::default_plausible_error_m(task.path));
    let start = methods::initial_configuration(&task, &spec.settings)?;
    let mut method = match (spec.method, &spec.external) {
        (MethodKind::External(_), Some(launch)) => Planner::External(Box::new(ExternalMethod::start(
            launch,
            task,
            &start,
            &spec.settings,
            spec.sim.dt_s,
        )?)),
        (MethodKind::External(name), None) => {
            anyhow::bail!("{name}: the run was not told how to start it ([external.{}])", name.short())
        }
        (kind, _) => Planner::BuiltIn(methods::build(kind, task, start, spec.settings)?),
    };
    record.plan_time_s += planning.elapsed().as_secs_f64();

    let mut plant = match spec.mode {
        Mode::Physics => {
            let mut sim = Sim::with_geometry(model, task.layout(), spec.sim, spec.geometry)?;
            sim.set_joint_positions(&start.q)?;
            record.warnings.extend(sim.warnings().iter().cloned());
            let (heavy, over) = heavy_start(model, &sim, &start.q);
            record.warnings.extend(heavy);
            record.over_effort = over;
            Plant::Physics(Box::new(sim))
        }
        Mode::Kinematic => Plant::Kinematic {
            q: start.q,
            qdot: JointVector::zeros(),
            monitor: Box::new(CommandMonitor::new(InterfaceLimits::of(model), spec.sim.drive_tick_s())),
            ticks: spec.sim.steps_per_drive_tick(),
        },
    };
    let outcome = simulate(spec, method.as_method(), &mut plant, record, stop);
    collect_counters(&plant, model, record);
    record.completed = outcome.is_ok();
    // The start transient: the drive's settling after the start step, on a copy of the plant.
    if let (Plant::Physics(_), Some(first)) = (&plant, record.first_command) {
        match super::settling::start_transient_s(model, spec.sim, &start.q, &JointVector::from(first)) {
            Ok((s, warning)) => {
                record.start_transient_s = s;
                record.warnings.extend(warning);
            }
            Err(e) => {
                record.start_transient_s = super::settling::PROBE_S - super::settling::FINAL_S;
                record.warnings.push(format!(
                    "the start transient's probe failed ({e:#}): err_max_after_start_mm counts from {} s",
                    super::settling::PROBE_S - super::settling::FINAL_S
                ));
            }
        }
    }
    // Which link and which obstacle the marks name: the verdict's nearest pair.
    name_mark_pairs(spec, record);
    if let Planner::External(external) = &mut method {
        // The planner hears how its run went, with the metrics runs.csv will have (none for a
        // failed run).
        let error = outcome.as_ref().err().map(|e| format!("{e:#}"));
        let metrics = crate::run::metrics::Metrics::of(record, &task)
            .map(|m| serde_json::to_value(m).expect("metrics serialise"));
        let (labels, process) = external.end(record.completed, error, metrics);
        record.planner_labels = labels;
        record.process_marks = process;
    }
    outcome
}

/// The plant's counters, whether or not the run completed: the simulator's command interface
/// and drives, or the exact integration's interface monitor.
fn collect_counters(plant: &Plant, model: &planner::Model, record: &mut RunRecord) {
    match &plant {
        Plant::Physics(sim) => {
            let stats = sim.stats();
            record.clamped_commands += stats.clamped_commands;
            record.accel_limit_violations = stats.accel_limit_violations;
            record.jerk_limit_violations = stats.jerk_limit_violations;
            record.torque_saturations = stats.torque_saturations;
            record.max_torque_ratio = stats.max_torque_ratio;
            record.drive_ticks = stats.drive_ticks;
            record.saturated_joints = (0..planner::DOF)
                .filter(|&i| stats.saturated_ticks[i] > 0)
                .map(|i| format!("{} {}", model.joints()[i].name, stats.saturated_ticks[i]))
                .collect();
        }
        Plant::Kinematic { monitor, .. } => {
            record.accel_limit_violations = monitor.accel_violations;
            record.jerk_limit_violations = monitor.jerk_violations;
        }
    }
}

/// The link and the obstacle (or the robot's own link) of the first contact and the closest
/// instant: the verdict's nearest pair, or the plant's capsules without a verdict.
fn name_mark_pairs(spec: &RunSpec<'_>, record: &mut RunRecord) {
    let (task, model) = (spec.task, spec.task.model);
    for i in [&mut record.first_contact, &mut record.closest].into_iter().flatten() {
        let q = JointVector::from(i.q);
        let pair = match &spec.geometry {
            Some(g) => g.verdict(model.chain(), &q, task.layout()).nearest.map(|(l, o)| {
                let what = if g.link(&o).is_some() { "the robot's own link" } else { "obstacle part" };
                (format!("link {l}"), format!("{what} '{o}'"))
            }),
            None => model
                .nearest_link_and_part(&q, task.layout())
                .map(|(l, p, _)| (format!("link of {l}"), format!("obstacle part '{p}'"))),
        };
        if let Some((link, part)) = pair {
            (i.link, i.obstacle) = (Some(link), Some(part));
        }
    }
}

/// Share of a joint's URDF effort limit that holding the start against gravity may take
/// before the run says so: beyond it the drive has little left to move the arm, and a
/// torque-limited drive saturates as soon as the circle starts.
pub const HEAVY_START_SHARE: f64 = 0.9;

/// A warning per joint that needs more than [`HEAVY_START_SHARE`] of its effort limit to hold
/// the start configuration against gravity (a heavy tool, a stretched-out start), and the
/// joints that need more than all of it, with their share (`name 123%`: the run is flagged).
fn heavy_start(model: &planner::Model, sim: &Sim, q: &JointVector) -> (Vec<String>, Vec<String>) {
    let hold = sim.rigid_body_model().gravity_torques(q, sim.params().gravity);
    let mut warnings = Vec::new();
    let mut over = Vec::new();
    for i in 0..planner::DOF {
        let effort = model.limits(i).effort;
        let share = hold[i].abs() / effort;
        if !(effort > 0.0 && effort.is_finite() && share > HEAVY_START_SHARE) {
            continue;
        }
        let name = &model.joints()[i].name;
        warnings.push(format!(
            "joint {name} needs {:.1} N m, {:.0}% of its effort limit {:.1} N m, to hold the start against gravity: {}",
            hold[i].abs(),
            100.0 * share,
            effort,
            if share > 1.0 {
                "no drive of this robot can hold it (a counterbalance the URDF leaves out? `[sim] gravity = false` models one); every physics run of it is flagged"
            } else {
                "the drive has little left to move it"
            }
        ));
        if share > 1.0 {
            over.push(format!("{name} {:.0}%", 100.0 * share));
        }
    }
    (warnings, over)
}

/// The method of a run: built in, or a planner of the user's.
enum Planner<'a> {
    BuiltIn(Box<dyn Method + 'a>),
    External(Box<ExternalMethod<'a>>),
}

impl<'a> Planner<'a> {
    fn as_method(&mut self) -> &mut (dyn Method + 'a) {
        match self {
            Planner::BuiltIn(m) => m.as_mut(),
            Planner::External(m) => m.as_mut(),
        }
    }
}

/// The loop of one run: record, command, step, until the circle is done; the counters of the
/// plant are collected by the caller whether or not this fails.
fn simulate(
    spec: &RunSpec<'_>,
    method: &mut (dyn Method + '_),
    plant: &mut Plant,
    record: &mut RunRecord,
    stop: &AtomicBool,
) -> anyhow::Result<()> {
    let task = spec.task;
    let model = task.model;
    let dt = spec.sim.dt_s;
    let duration = task.path.duration_s();
    let total_steps = (duration / dt).round() as u64;
    let period_steps = ((method.period_s() / dt).round() as u64).max(1);
    let record_steps = ((spec.record_tick_s / dt).round() as u64).max(1);
    let mut ws = Kinematics::new(model);
    let mut qdot_cmd = JointVector::zeros();
    let mut avoiding = false;
    let mut placed = robot::geometry::query::Placed::default();
    record.cycle_s = spec.settings.step_period_s;
    // Only a method that keeps a safety distance is marked for coming inside it.
    record.safety_distance_m =
        if spec.method.reads("safety_distance_m") { spec.settings.safety_distance_m } else { 0.0 };
    let stop_every = ((0.01 / dt).round() as u64).max(1);
    for k in 0..=total_steps {
        let t = k as f64 * dt;
        if k % stop_every == 0 && stop.load(Ordering::Relaxed) {
            record.interrupted = true;
            anyhow::bail!("interrupted at t = {t:.3} s");
        }
        let state = State::of(plant, model);
        if k % record_steps == 0 || k == total_steps {
            let sample = Tick { t, state: &state, qdot_cmd, avoiding };
            record_sample(spec, plant, record, &sample, &mut ws, &mut placed);
        }
        if k == total_steps {
            break;
        }
        if k % period_steps == 0 {
            let command = command_at(spec, method, record, t, &state)?;
            qdot_cmd = command.qdot;
            if k == 0 {
                record.first_command = Some(qdot_cmd.into());
            }
            // A sample recorded at this instant carries the command in force from it on.
            avoiding = command.avoiding;
            if let Some(last) = record.samples.last_mut()
                && (last.t_s - t).abs() < 0.5 * dt
            {
                last.avoiding = avoiding;
            }
            send(plant, model, record, &mut qdot_cmd)?;
        }
        advance(plant, spec, t, k, &qdot_cmd)?;
    }
    Ok(())
}

/// The plant at an instant: the true state, recorded, and what the encoders read, which the
/// method gets.
struct State {
    q: JointVector,
    qdot: JointVector,
    tip: Pose,
    q_measured: JointVector,
    qdot_measured: JointVector,
}

impl State {
    fn of(plant: &Plant, model: &planner::Model) -> Self {
        match plant {
            Plant::Physics(sim) => {
                let (q, qdot) = sim.joint_state();
                let (q_measured, qdot_measured) = sim.measured_joint_state();
                Self { q, qdot, tip: sim.tip_pose(), q_measured, qdot_measured }
            }
            Plant::Kinematic { q, qdot, .. } => {
                Self { q: *q, qdot: *qdot, tip: model.fk(q), q_measured: *q, qdot_measured: *qdot }
            }
        }
    }
}

/// One recorded instant: its time, the plant's state and the command in force.
struct Tick<'a> {
    t: f64,
    state: &'a State,
    qdot_cmd: JointVector,
    avoiding: bool,
}

/// Records one sample: the target, the tool, the errors, the clearance and contacts by the
/// verdict (the robot as its package describes it) or the plant, the first contact and the
/// closest instant.
fn record_sample(
    spec: &RunSpec<'_>,
    plant: &Plant,
    record: &mut RunRecord,
    tick: &Tick<'_>,
    ws: &mut Kinematics,
    placed: &mut robot::geometry::query::Placed,
) {
    let (task, model, t) = (spec.task, spec.task.model, tick.t);
    let State { q, qdot, tip, .. } = *tick.state;
    let target = task.path.sample(t).pose;
    let torque_nm = match plant {
        Plant::Physics(sim) => sim.drive_torques(),
        Plant::Kinematic { .. } => None,
    };
    let (clearance_m, contacts) = match (&spec.geometry, plant) {
        (Some(g), _) => {
            // The robot as its URDF describes it, at the true joint state.
            let v = g.verdict_in(model.chain(), &q, task.layout(), placed);
            if let Some((a, b)) = v.own_contacts.first() {
                record.self_contacts += 1;
                record.first_self_contact.get_or_insert_with(|| (t, a.clone(), b.clone()));
            }
            (v.min_distance_m, v.contacts)
        }
        (None, Plant::Physics(sim)) => {
            let c = sim.clearances();
            (c.min_distance_m, c.contacts)
        }
        (None, Plant::Kinematic { .. }) => {
            let c = model.capsule_clearance(model.kinematics(&q, ws), task.layout());
            (c.min_distance_m, c.contacts)
        }
    };
    let (err_m, ori_err_rad) = robot::math::pose_distance(&target, &tip);
    let at = || super::record::Instant { t_s: t, q: q.into(), clearance_m, link: None, obstacle: None };
    if contacts > 0 && record.first_contact.is_none() {
        record.first_contact = Some(at());
    }
    if clearance_m.is_finite() && record.closest.as_ref().is_none_or(|c| clearance_m < c.clearance_m) {
        record.closest = Some(at());
    }
    record.samples.push(Sample {
        t_s: t,
        target_m: target.translation.vector,
        actual_m: tip.translation.vector,
        err_m,
        path_err_m: task.path.distance_to(&tip.translation.vector),
        ori_err_rad,
        q,
        qdot,
        qdot_cmd: tick.qdot_cmd,
        psi_rad: q[model.redundancy_joint()],
        clearance_m,
        contacts,
        avoiding: tick.avoiding,
        torque_nm,
    });
}

/// The method's command at `t` from the measured state, timed and counted; an error names the
/// place on the path (and the step's end for a method that holds its command for a step).
fn command_at(
    spec: &RunSpec<'_>,
    method: &mut (dyn Method + '_),
    record: &mut RunRecord,
    t: f64,
    state: &State,
) -> anyhow::Result<planner::methods::Command> {
    let task = spec.task;
    let started = Instant::now();
    let command = method.command_measured(t, &state.q_measured, &state.qdot_measured).map_err(|e| {
        let step = method.period_s();
        let planning = if step >= 0.05 {
            format!(" (planning the step to t = {:.3} s)", t + step)
        } else {
            String::new()
        };
        anyhow::anyhow!("{}{planning}: {e}", task.path.place(t, task.teaching_points))
    })?;
    record.plan_time_s += started.elapsed().as_secs_f64();
    record.psi_jumps += usize::from(command.psi_jump);
    record.singular_commands += usize::from(command.singular);
    Ok(command)
}

/// Hands the command to the plant: the simulator's command interface, or, integrated exactly,
/// each joint's speed clamped to its limit (counted).
fn send(
    plant: &mut Plant,
    model: &planner::Model,
    record: &mut RunRecord,
    qdot_cmd: &mut JointVector,
) -> anyhow::Result<()> {
    match plant {
        Plant::Physics(sim) => {
            sim.command(qdot_cmd)?;
        }
        Plant::Kinematic { .. } => {
            for i in 0..planner::DOF {
                let was_clamped;
                (qdot_cmd[i], was_clamped) = model.limits(i).clamp_velocity(qdot_cmd[i]);
                record.clamped_commands += u64::from(was_clamped);
            }
        }
    }
    Ok(())
}

/// One physics step, or one exact integration step (the interface monitor watching the
/// commands at its drive tick).
fn advance(
    plant: &mut Plant,
    spec: &RunSpec<'_>,
    t: f64,
    k: u64,
    qdot_cmd: &JointVector,
) -> anyhow::Result<()> {
    let task = spec.task;
    match plant {
        Plant::Physics(sim) => {
            sim.step().map_err(|e| anyhow::anyhow!("{}: {e}", task.path.place(t, task.teaching_points)))?;
        }
        Plant::Kinematic { q, qdot, monitor, ticks } => {
            if k.is_multiple_of(*ticks) {
                monitor.observe(qdot_cmd);
            }
            *q += qdot_cmd * spec.sim.dt_s;
            *qdot = *qdot_cmd;
        }
    }
    Ok(())
}
