//! The messages of the external planner protocol (`docs/PROTOCOL.md`, version
//! [`PROTOCOL_VERSION`]): JSON objects, one a line, tagged by `type`. SI units, named in the
//! keys; poses are a position and a row-major rotation matrix in the robot's base frame.
//! Does not: start processes or keep time (`super::process`), or decide what a run does with
//! an answer (`super::servo`, `super::plan`).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The protocol version `hello` carries for a path other than the circle; a planner written
/// for another refuses it. Version 2 added `task.path` and `task.length_m` and made the
/// circle's own fields (`radius_m`, `normal`) null on other paths.
pub const PROTOCOL_VERSION: u32 = 2;

/// The version `hello` carries on the paper's circle: every version-1 field is there as it
/// was (the additions of version 2 too), so a planner written for version 1 keeps working.
pub const CIRCLE_PROTOCOL_VERSION: u32 = 1;

/// A pose in the robot's base frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PoseMsg {
    /// Origin [m].
    pub position_m: [f64; 3],
    /// Rotation matrix, rows (`rotation[i][j]` = R_ij).
    pub rotation: [[f64; 3]; 3],
}

/// A rotation matrix as the protocol writes it, by rows.
pub fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
}

impl PoseMsg {
    /// From a planner pose.
    pub fn of(pose: &planner::Pose) -> Self {
        let t = pose.translation.vector;
        Self { position_m: [t.x, t.y, t.z], rotation: rows(pose.rotation.matrix()) }
    }
}

/// `hello.robot`: the arm the planner drives.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RobotMsg {
    /// Robot name from the URDF.
    pub name: String,
    /// Absolute path of the URDF the harness loaded.
    pub urdf: String,
    /// Root link of the chain.
    pub base_link: String,
    /// The link whose frame is the tool (`state.tool`).
    pub tip_link: String,
    /// The seven actuated joints, base to tip: the order of every joint vector.
    pub joint_names: Vec<String>,
    /// Index (0-based) of the joint whose angle is the redundancy parameter psi.
    pub redundancy_joint: usize,
    /// Position limits [rad].
    pub lower_rad: Vec<f64>,
    /// Position limits [rad].
    pub upper_rad: Vec<f64>,
    /// Velocity limits [rad/s]; commands beyond them are clamped by the drive.
    pub velocity_max_rad_s: Vec<f64>,
    /// Radius of the link capsules the clearances are measured with [m].
    pub link_radius_m: f64,
}

/// One teaching point of the task.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TeachingPointMsg {
    /// When the path passes it [s].
    pub t_s: f64,
    /// The tool pose there.
    pub pose: PoseMsg,
}

/// `hello.task`: the path to follow.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TaskMsg {
    /// `circle`, `line`, `arc`, `segments` or `file` (version 2).
    pub path: String,
    /// Arc length of the path [m] (version 2).
    pub length_m: f64,
    /// The circle's centre; on another path the middle of its bounding box [m].
    pub centre_m: [f64; 3],
    /// The circle's radius [m]; null on another path.
    pub radius_m: Option<f64>,
    /// The circle's unit normal (it runs counter-clockwise about it); null on another path.
    pub normal: Option<[f64; 3]>,
    /// Speed along the circle; the cruise speed of another path [m/s].
    pub speed_m_s: f64,
    /// One full turn; the whole path from rest to rest [s].
    pub duration_s: f64,
    /// The tool rule: on the circle `normal` (tool z against the circle's normal) or `radial`
    /// (tool z towards the centre); on another path `fixed`, `normal`, `radial`, `seam` or
    /// `file`. Every `state` carries the target pose it gives.
    pub tool_axis: String,
    /// The teaching points P1..Pn (P1 at t = 0, where the run starts).
    pub teaching_points: Vec<TeachingPointMsg>,
    /// The joint positions the arm starts from (on the path at P1, clear of the obstacles) [rad].
    pub start_q_rad: Vec<f64>,
}

/// One box of an obstacle.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct BoxMsg {
    /// The obstacle it belongs to (a frame is four boxes).
    pub obstacle: String,
    /// The box's own name.
    pub name: String,
    /// Centre [m].
    pub centre_m: [f64; 3],
    /// Rotation matrix, rows.
    pub rotation: [[f64; 3]; 3],
    /// Half edge lengths along the box's axes [m].
    pub half_extents_m: [f64; 3],
}

/// `hello.obstacles`.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct ObstaclesMsg {
    /// Distance the methods keep between link surfaces and obstacles [m].
    pub safety_distance_m: f64,
    /// Every box of every obstacle of the layout.
    pub boxes: Vec<BoxMsg>,
}

/// `hello.timing`.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TimingMsg {
    /// Time between `state` messages in servo mode; the sample spacing the harness plays a
    /// plan at [s].
    pub servo_tick_s: f64,
    /// The run's step period T (the paper's command period) [s].
    pub step_period_s: f64,
    /// The simulator's step [s].
    pub physics_step_s: f64,
}

/// `hello.run`: which run this is.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RunMsg {
    /// The method name, `ext:NAME`.
    pub method: String,
    /// The layout.
    pub layout: String,
    /// `kinematic`, `physics` or `physics-<drive>`.
    pub plant: String,
}

/// harness -> planner, first: everything about the run.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Hello {
    /// The protocol version: [`CIRCLE_PROTOCOL_VERSION`] (1) on the circle, else
    /// [`PROTOCOL_VERSION`] (2).
    pub protocol: u32,
    /// Which run.
    pub run: RunMsg,
    /// The robot.
    pub robot: RobotMsg,
    /// The path.
    pub task: TaskMsg,
    /// The obstacles.
    pub obstacles: ObstaclesMsg,
    /// Timing.
    pub timing: TimingMsg,
    /// The `[method]` tunables the planner declared (`[external.NAME] tunables`), with this
    /// run's values.
    pub tunables: BTreeMap<String, serde_json::Value>,
    /// `[external.NAME] params`, as written.
    pub params: serde_json::Value,
    /// A seed for anything random in the planner, fixed per run.
    pub seed: u64,
}

/// Which way the planner wants to be run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlannerMode {
    /// A `state` every servo tick, answered by a `command`.
    Servo,
    /// One `trajectory` after `ready`, played by the harness.
    Plan,
}

impl PlannerMode {
    /// The name in messages and scenario files.
    pub fn name(self) -> &'static str {
        match self {
            PlannerMode::Servo => "servo",
            PlannerMode::Plan => "plan",
        }
    }
}

/// A target twist.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TwistMsg {
    /// Linear velocity [m/s].
    pub linear_m_s: [f64; 3],
    /// Angular velocity [rad/s].
    pub angular_rad_s: [f64; 3],
}

/// harness -> planner in servo mode, every servo tick.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct State {
    /// Time [s].
    pub t_s: f64,
    /// Tick number (0 at t = 0).
    pub tick: u64,
    /// Measured joint positions (what the encoders read) [rad].
    pub q_rad: [f64; 7],
    /// Measured joint velocities [rad/s].
    pub qdot_rad_s: [f64; 7],
    /// The tool pose for `q_rad` (forward kinematics).
    pub tool: PoseMsg,
    /// Where the tool should be at `t_s`.
    pub target: PoseMsg,
    /// The target's velocity at `t_s`.
    pub target_twist: TwistMsg,
    /// Geometric Jacobian of the tool for `q_rad`, 6 rows (linear x, y, z [m/rad], angular x,
    /// y, z [rad/rad]) of 7, in the base frame.
    pub jacobian: [[f64; 7]; 6],
    /// Smallest distance between the arm and an obstacle for `q_rad` among the pairs of
    /// `proximity` [m]; `null` when no pair is that near (or `proximity_m` is 0).
    pub clearance_m: Option<f64>,
    /// Every (link, obstacle) pair nearer than `[external.NAME] proximity_m`, with their
    /// nearest points found by parry3d: the robot's collision shapes against the obstacles'
    /// parts and the robot's fixed links, as the verdict measures them (under the capsule
    /// model, the link capsules against the obstacle boxes, what `diffik`'s avoidance reads).
    pub proximity: Vec<ProximityMsg>,
}

/// A link near an obstacle.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct ProximityMsg {
    /// Index of the joint that carries the link: joints 0 to `body` move it.
    pub body: usize,
    /// The URDF link (`null` under the capsule model, whose capsules are the joints' links).
    pub link: Option<String>,
    /// The obstacle part's name (`frame/top`), or the robot's fixed link's.
    pub obstacle: String,
    /// Surface distance, negative when they overlap [m].
    pub distance_m: f64,
    /// The link's nearest point [m].
    pub point_m: [f64; 3],
    /// Unit normal at that point, from the link towards the obstacle.
    pub normal: [f64; 3],
}

/// planner -> harness, the first answer.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Ready {
    /// The planner's name, for the log.
    pub name: String,
    /// Its version, for provenance.
    #[serde(default)]
    pub version: Option<String>,
    /// How it wants to be run.
    pub mode: PlannerMode,
}

/// planner -> harness in servo mode: the answer to a `state`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CommandMsg {
    /// Joint velocities to hold until the next tick [rad/s].
    pub qdot_rad_s: Vec<f64>,
    /// Flags of this tick: `psi_jump` and `singular` count in the run's columns of the same
    /// name (`runs.csv` `psi_jumps`, `singular_commands`), `avoiding` marks the tick as shaped
    /// by obstacle avoidance (`cycles.csv`); any other label that is true is counted and named
    /// in the run's `planner_labels` column.
    #[serde(default)]
    pub labels: BTreeMap<String, bool>,
}

/// planner -> harness in plan mode: the whole motion.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryMsg {
    /// Sample times, increasing, from 0 to at least the task's duration [s].
    pub t_s: Vec<f64>,
    /// Joint positions at each sample [rad].
    pub q_rad: Vec<Vec<f64>>,
    /// Joint velocities at each sample [rad/s] (optional: cubic Hermite interpolation when
    /// given, linear otherwise).
    #[serde(default)]
    pub qdot_rad_s: Option<Vec<Vec<f64>>>,
}

/// What a planner may send.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum FromPlanner {
    /// The answer to `hello`.
    Ready(Ready),
    /// The answer to `state`.
    Command(CommandMsg),
    /// The plan-mode answer.
    Trajectory(TrajectoryMsg),
    /// The planner gives up.
    Error {
        /// Why.
        message: String,
    },
}

impl FromPlanner {
    /// The message's `type`, for errors.
    pub fn kind(&self) -> &'static str {
        match self {
            FromPlanner::Ready(_) => "ready",
            FromPlanner::Command(_) => "command",
            FromPlanner::Trajectory(_) => "trajectory",
            FromPlanner::Error { .. } => "error",
        }
    }
}

/// harness -> planner, last: how the run went.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct End {
    /// Whether the full circle was run.
    pub completed: bool,
    /// Why the run stopped early (`null` when it completed).
    pub error: Option<String>,
    /// The run's metrics as `runs.csv` has them (`null` for a failed run).
    pub metrics: Option<serde_json::Value>,
}

/// What the harness sends, tagged by `type` (serialised straight to the pipe).
#[derive(Clone, Copy, Debug, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ToPlanner<'a> {
    /// The first message.
    Hello(&'a Hello),
    /// Every servo tick.
    State(&'a State),
    /// The last message.
    End(&'a End),
}

impl ToPlanner<'_> {
    /// The message's `type`, for errors.
    pub fn kind(&self) -> &'static str {
        match self {
            ToPlanner::Hello(_) => "hello",
            ToPlanner::State(_) => "state",
            ToPlanner::End(_) => "end",
        }
    }
}

/// The protocol's JSON Schema (draft 2020-12), as `docs/protocol.schema.json` holds it: one
/// entry of `$defs` per message, named by its `type` (`hello`, `ready`, `state`, `command`,
/// `trajectory`, `end`, `error`), the parts they share beside them, and the whole a `oneOf`
/// of the messages. Generated from the types above, so that it says what the harness reads and
/// writes.
pub fn schema() -> serde_json::Value {
    use serde_json::{Map, Value, json};
    let mut generator = schemars::generate::SchemaSettings::draft2020_12().into_generator();
    let to = generator.subschema_for::<ToPlanner<'_>>();
    let from = generator.subschema_for::<FromPlanner>();
    let mut defs: Map<String, Value> = generator.take_definitions(true).into_iter().collect();
    let mut messages = Map::new();
    for name in ["ToPlanner", "FromPlanner"] {
        let Some(Value::Object(mut e)) = defs.remove(name) else { continue };
        let Some(Value::Array(variants)) = e.remove("oneOf") else { continue };
        for v in variants {
            let kind = v
                .pointer("/properties/type/const")
                .and_then(Value::as_str)
                .expect("every message has its type")
                .to_string();
            messages.insert(kind, v);
        }
    }
    let _ = (to, from);
    let order = ["hello", "ready", "state", "command", "trajectory", "end", "error"];
    let mut all = Map::new();
    for k in order {
        all.insert(k.to_string(), messages.remove(k).unwrap_or(Value::Null));
    }
    all.extend(defs);
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://github.com/cp-harness/protocol.schema.json",
        "title": format!("The external planner protocol, version {PROTOCOL_VERSION}"),
        "description": "One JSON object a line, tagged by `type`: hello, state and end from the harness, ready, command, trajectory and error from the planner (docs/PROTOCOL.md). Generated from harness/src/external/protocol.rs; do not edit.",
        "oneOf": order.iter().map(|k| json!({"$ref": format!("#/$defs/{k}")})).collect::<Vec<_>>(),
        "$defs": all,
    })
}
