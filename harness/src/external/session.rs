//! One run's conversation with an external planner: `hello` and `ready`, then a `state` and
//! its `command` every servo tick (servo mode) or one `trajectory` played by the harness
//! (plan mode), and `end`. Every answer is checked (its type, seven finite joint values, the
//! mode the scenario expects); a fault ends the run with a message naming the planner, what it
//! was asked and what went wrong (the closed loop adds the time and the segment), and the last
//! lines of its stderr; the process is killed and reaped. Does not: reach the planner (a
//! process or an object in this process: `super::channel`) or read the scenario
//! (`super::spec`).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use parry3d_f64::math::Pose as P3;
use parry3d_f64::shape::Cuboid;
use planner::links::LinkShape;
use planner::methods::diffik::{NearPair, near_pairs};
use planner::methods::{Command, Method, MethodSettings, Start, Task};
use planner::{DOF, JointVector};
use robot::obstacles::Part;

use super::channel::Channel;
pub use super::channel::Launch;
use super::plan::Trajectory;
use super::protocol::{
    BoxMsg, CIRCLE_PROTOCOL_VERSION, CommandMsg, End, FromPlanner, Hello, ObstaclesMsg, PROTOCOL_VERSION,
    PlannerMode, PoseMsg, ProximityMsg, RobotMsg, RunMsg, State, TaskMsg, TeachingPointMsg, TimingMsg,
    ToPlanner, TwistMsg, rows,
};
use super::spec::Tick;

enum Driven {
    Servo { tick: u64 },
    Plan { trajectory: Trajectory, kp_per_s: f64 },
}

/// Labels of a planner's own listed per run: a planner that sets a new label every tick
/// (900,000 of them, one runs.csv cell of 36 MB) gets the first of them and their count.
pub const MAX_LABELS: usize = 20;

/// An external planner behind the [`Method`] trait.
pub struct ExternalMethod<'a> {
    task: Task<'a>,
    channel: Channel<'a>,
    name: &'static str,
    period_s: f64,
    timeout: Duration,
    /// When the run started and its wall-clock budget (`run_timeout_s`).
    started: Instant,
    run_timeout: Duration,
    driven: Driven,
    other_labels: BTreeMap<String, u64>,
    links: Vec<LinkShape>,
    /// Every part of every obstacle, as parry3d shapes, and the part itself.
    parts: Vec<(P3, Cuboid)>,
    part_of: Vec<&'a Part>,
    proximity_m: f64,
    /// The robot's collision geometry, when `state.proximity` measures it, and its placement
    /// buffer.
    geometry: Option<(&'a robot::geometry::RobotGeometry, robot::geometry::query::Placed)>,
}

impl std::fmt::Debug for ExternalMethod<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExternalMethod").field("name", &self.name).field("period_s", &self.period_s).finish()
    }
}

fn fault(what: String) -> planner::Error {
    planner::Error::External { what }
}

fn hello(
    launch: &Launch<'_>,
    task: &Task<'_>,
    start: &Start,
    settings: &MethodSettings,
    physics_step_s: f64,
) -> Hello {
    let model = task.model;
    let chain = model.chain();
    let path = task.path;
    let v3 = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    let tunables = launch
        .spec
        .name
        .tunables()
        .iter()
        .filter_map(|k| {
            settings.get(k).map(|v| (k.to_string(), serde_json::to_value(v).expect("tunables serialise")))
        })
        .collect();
    Hello {
        protocol: if path.circle().is_some() { CIRCLE_PROTOCOL_VERSION } else { PROTOCOL_VERSION },
        run: RunMsg {
            method: launch.spec.name.to_string(),
            layout: launch.layout.into(),
            plant: launch.plant.into(),
        },
        robot: RobotMsg {
            name: model.name().to_string(),
            // Absolute, since the planner runs in a folder of its own.
            urdf: std::fs::canonicalize(launch.urdf)
                .unwrap_or_else(|_| launch.urdf.to_path_buf())
                .display()
                .to_string(),
            base_link: chain.base.link.clone(),
            tip_link: chain.tip_link.clone(),
            joint_names: model.joints().iter().map(|j| j.name.clone()).collect(),
            redundancy_joint: model.redundancy_joint(),
            lower_rad: (0..DOF).map(|i| model.limits(i).lower).collect(),
            upper_rad: (0..DOF).map(|i| model.limits(i).upper).collect(),
            velocity_max_rad_s: (0..DOF).map(|i| model.limits(i).velocity).collect(),
            link_radius_m: model.link_radius_m(),
        },
        task: TaskMsg {
            path: path.kind().into(),
            length_m: path.length_m(),
            centre_m: v3(path.centre()),
            radius_m: path.radius_m(),
            normal: path.circle().map(|c| v3(c.frame.column(2).into_owned())),
            speed_m_s: path.speed_m_s(),
            duration_s: path.duration_s(),
            tool_axis: path.tool_axis_name().into(),
            teaching_points: path
                .teaching_times(task.teaching_points)
                .into_iter()
                .take(task.teaching_points)
                .map(|t| TeachingPointMsg { t_s: t, pose: PoseMsg::of(&path.sample(t).pose) })
                .collect(),
            start_q_rad: start.q.iter().copied().collect(),
        },
        obstacles: ObstaclesMsg {
            safety_distance_m: settings.safety_distance_m,
            // The layout's own: the robot's body reaches the planner as `state.proximity`
            // (its real shapes, with the allowed-collision matrix), not as boxes.
            boxes: task
                .layout()
                .iter()
                .flat_map(|o| {
                    o.parts.iter().map(|p| BoxMsg {
                        obstacle: o.name.clone(),
                        name: p.name.clone(),
                        centre_m: v3(p.centre),
                        rotation: rows(&p.rotation),
                        half_extents_m: v3(p.half_extents),
                    })
                })
                .collect(),
        },
        timing: TimingMsg {
            servo_tick_s: settings.control_tick_s,
            step_period_s: settings.step_period_s,
            physics_step_s,
        },
        tunables,
        params: launch.spec.params.clone(),
        seed: launch.seed,
    }
}

impl<'a> ExternalMethod<'a> {
    /// Starts the planner, sends `hello` and reads `ready` (and, in plan mode, the trajectory).
    ///
    /// # Errors
    /// The planner cannot be started, or faults before the run starts.
    pub fn start(
        launch: &Launch<'a>,
        task: Task<'a>,
        start: &Start,
        settings: &MethodSettings,
        physics_step_s: f64,
    ) -> planner::Result<Self> {
        let spec = launch.spec;
        let mut process = Channel::open(launch).map_err(fault)?;
        let timeout = Duration::from_secs_f64(spec.timeout_s);
        let hello = hello(launch, &task, start, settings, physics_step_s);
        process.send(&ToPlanner::Hello(&hello)).map_err(fault)?;
        let ready = match process.receive("hello", timeout)? {
            FromPlanner::Ready(r) => r,
            other => return Err(unexpected(&mut process, "hello", &other, "ready")),
        };
        if let Some(expected) = spec.mode
            && expected != ready.mode
        {
            return Err(fault(process.fault(&format!(
                "asked for {} mode in `ready`; the scenario's [external.{}] mode is {}",
                ready.mode.name(),
                spec.name.short(),
                expected.name()
            ))));
        }
        let (driven, period_s) = match ready.mode {
            PlannerMode::Servo => {
                let period = match spec.tick {
                    Tick::Control => settings.control_tick_s,
                    Tick::StepPeriod => settings.step_period_s,
                };
                (Driven::Servo { tick: 0 }, period)
            }
            PlannerMode::Plan => {
                let wait = Duration::from_secs_f64(spec.plan_timeout_s);
                let msg = match process.receive("ready (its trajectory)", wait)? {
                    FromPlanner::Trajectory(t) => t,
                    other => {
                        return Err(unexpected(&mut process, "ready (its trajectory)", &other, "trajectory"));
                    }
                };
                let trajectory =
                    Trajectory::check(msg, task.path.duration_s()).map_err(|e| fault(process.fault(&e)))?;
                let gaps = trajectory.first() - start.q;
                let (joint, _) = gaps.iamax_full();
                let gap = gaps[joint].abs();
                if gap > 1e-3 {
                    let name = &task.model.joints()[joint].name;
                    return Err(fault(process.fault(&format!(
                        "its trajectory starts {gap:.4} rad from hello.task.start_q_rad at joint {name} (the largest difference; at most 1e-3 rad): the arm would jump"
                    ))));
                }
                (Driven::Plan { trajectory, kp_per_s: settings.kp_per_s }, settings.control_tick_s)
            }
        };
        Ok(Self {
            task,
            channel: process,
            name: spec.name.as_str(),
            period_s,
            timeout,
            started: Instant::now(),
            run_timeout: Duration::from_secs_f64(spec.run_timeout_s),
            driven,
            other_labels: BTreeMap::new(),
            links: task.model.link_shapes(),
            parts: task.obstacles.iter().flat_map(|o| o.parts.iter()).map(|p| p.parry()).collect(),
            part_of: task.obstacles.iter().flat_map(|o| o.parts.iter()).collect(),
            proximity_m: spec.proximity_m,
            geometry: launch.geometry.map(|g| (g, Default::default())),
        })
    }

    /// Sends `end` with how the run went, lets the planner exit (or kills it) and returns
    /// what marks the run: the labels it set (`labelled 12 commands \`retreat\``), and how its
    /// process ended when not cleanly (a status other than 0 after `end`, lingering, a
    /// descendant left behind and killed).
    pub fn end(
        &mut self,
        completed: bool,
        error: Option<String>,
        metrics: Option<serde_json::Value>,
    ) -> (Vec<String>, Vec<String>) {
        let mut labels: Vec<String> = self
            .other_labels
            .iter()
            .take(MAX_LABELS)
            .map(|(label, n)| {
                format!("{} labelled {n} commands `{}`", self.name, super::process::quote(label))
            })
            .collect();
        if self.other_labels.len() > MAX_LABELS {
            labels.push(format!(
                "{} set {} different labels; the first {MAX_LABELS} by name are listed",
                self.name,
                self.other_labels.len()
            ));
        }
        let mut process = Vec::new();
        // A planner that faulted was killed and reaped already.
        if self.channel.is_running() {
            let end = End { completed, error, metrics };
            if let Err(e) = self.channel.send(&ToPlanner::End(&end)) {
                process.push(e);
            } else if let Some(w) = self.channel.finish() {
                process.push(w);
            }
        }
        process.extend(self.channel.take_left_behind());
        (labels, process)
    }

    /// The run's wall clock against `run_timeout_s`, checked between answers: each answer is
    /// bounded by `timeout_s`, so a run ends at most one `timeout_s` after its budget.
    fn within_budget(&mut self, tick: u64) -> planner::Result<()> {
        let spent = self.started.elapsed();
        if spent <= self.run_timeout {
            return Ok(());
        }
        Err(fault(self.channel.fault(&format!(
            "the run took {:.1} s of wall clock before `state` (tick {tick}), more than its budget of {} s (run_timeout_s); killed",
            spent.as_secs_f64(),
            self.run_timeout.as_secs_f64()
        ))))
    }

    fn servo(&mut self, t: f64, q: &JointVector, qdot: &JointVector, tick: u64) -> planner::Result<Command> {
        let model = self.task.model;
        let target = self.task.path.sample(t);
        let (tool, j) = model.fk_jacobian(q);
        let near: Vec<ProximityMsg> = if let Some((geometry, placed)) = self.geometry.as_mut()
            && self.proximity_m > 0.0
        {
            let obstacles = self.task.layout();
            geometry
                .proximity(model.chain(), q, obstacles, self.proximity_m, placed)
                .into_iter()
                .map(|n| ProximityMsg {
                    body: n.body,
                    link: Some(geometry.links[n.link].name.clone()),
                    obstacle: n.obstacle,
                    distance_m: n.distance_m,
                    point_m: [n.point_m.x, n.point_m.y, n.point_m.z],
                    normal: [n.normal.x, n.normal.y, n.normal.z],
                })
                .collect()
        } else if self.proximity_m > 0.0 && !self.parts.is_empty() {
            let poses = model.chain().body_poses(q);
            let within = self.proximity_m;
            // The bevel-plane bound skips most far pairs without a query (a third of a Python
            // resolved-rate tick beside the frame).
            let far = |k: usize, s: &LinkShape, centre: &nalgebra::Vector3<f64>| {
                let part = self.part_of[k];
                !part.checks_body(s.body)
                    || part.separated_beyond(centre, centre, s.bound_radius_m, within, true)
            };
            near_pairs(&self.links, &poses, &self.parts, within, far)
                .into_iter()
                .map(|NearPair { body, part, contact: c }| ProximityMsg {
                    body,
                    link: None,
                    obstacle: self.part_of[part].name.clone(),
                    distance_m: c.dist,
                    point_m: [c.point1.x, c.point1.y, c.point1.z],
                    normal: [c.normal1.x, c.normal1.y, c.normal1.z],
                })
                .collect()
        } else {
            Vec::new()
        };
        let clearance = near.iter().map(|p| p.distance_m).reduce(f64::min);
        let v3 = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let state = State {
            t_s: t,
            tick,
            q_rad: std::array::from_fn(|i| q[i]),
            qdot_rad_s: std::array::from_fn(|i| qdot[i]),
            tool: PoseMsg::of(&tool),
            target: PoseMsg::of(&target.pose),
            target_twist: TwistMsg {
                linear_m_s: v3(target.velocity),
                angular_rad_s: v3(target.angular_velocity),
            },
            jacobian: std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
            clearance_m: clearance,
            proximity: near,
        };
        let asked = format!("state` (tick {tick}");
        self.within_budget(tick)?;
        self.channel.send(&ToPlanner::State(&state)).map_err(fault)?;
        let msg: CommandMsg = match self.channel.receive("state", self.timeout)? {
            FromPlanner::Command(c) => c,
            other => return Err(unexpected(&mut self.channel, &asked, &other, "command")),
        };
        if msg.qdot_rad_s.len() != DOF {
            let n = msg.qdot_rad_s.len();
            return Err(fault(self.channel.fault(&format!(
                "answered `state` (tick {tick}) with {n} joint velocities in qdot_rad_s, expected {DOF}"
            ))));
        }
        if let Some(i) = msg.qdot_rad_s.iter().position(|v| !v.is_finite()) {
            return Err(fault(self.channel.fault(&format!(
                "answered `state` (tick {tick}) with qdot_rad_s[{i}] = {}, not finite",
                msg.qdot_rad_s[i]
            ))));
        }
        let qdot_cmd = JointVector::from_column_slice(&msg.qdot_rad_s);
        let flag = |label: &str| msg.labels.get(label).copied().unwrap_or(false);
        let (psi_jump, singular) = (flag("psi_jump"), flag("singular"));
        let avoiding = psi_jump || flag("avoiding");
        for (label, on) in &msg.labels {
            if *on && !["psi_jump", "singular", "avoiding"].contains(&label.as_str()) {
                *self.other_labels.entry(label.clone()).or_default() += 1;
            }
        }
        let r = model.redundancy_joint();
        let psi_target = q[r] + qdot_cmd[r] * self.period_s;
        Ok(Command { qdot: qdot_cmd, psi_target, psi_jump, singular, avoiding })
    }
}

fn unexpected(process: &mut Channel<'_>, asked: &str, got: &FromPlanner, expected: &str) -> planner::Error {
    let asked = asked.trim_end_matches('`');
    fault(process.fault(&format!("answered `{asked}` with `{}`, expected `{expected}`", got.kind())))
}

impl Method for ExternalMethod<'_> {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn command(&mut self, t: f64, q: &JointVector) -> planner::Result<Command> {
        self.command_measured(t, q, &JointVector::zeros())
    }

    fn command_measured(&mut self, t: f64, q: &JointVector, qdot: &JointVector) -> planner::Result<Command> {
        match &mut self.driven {
            Driven::Servo { tick } => {
                let k = *tick;
                *tick += 1;
                self.servo(t, q, qdot, k)
            }
            Driven::Plan { trajectory, kp_per_s } => {
                let (q_ref, qdot_ref) = trajectory.at(t);
                let qdot_cmd = qdot_ref + (q_ref - q) * *kp_per_s;
                let r = self.task.model.redundancy_joint();
                let (q_next, _) = trajectory.at(t + self.period_s);
                Ok(Command {
                    qdot: qdot_cmd,
                    psi_target: q_next[r],
                    psi_jump: false,
                    singular: false,
                    avoiding: false,
                })
            }
        }
    }
}
