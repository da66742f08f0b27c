//! The scenario file as written: every section and key, with serde's checks (unknown keys,
//! wrong types) and the value types a key accepts (one value or a list, method, via, drive and
//! interface names). Does not: check values against each other or the robot (`super`), expand
//! lists into runs (`super::axes`) or build layouts (`super::layouts`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use planner::methods::MethodKind;
use serde::de::{self, Deserializer};
use serde::{Deserialize, Serialize};

/// How the commanded joint velocities move the arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The rapier multibody with motors, gravity and contacts.
    Physics,
    /// Exact integration of the (velocity-limited) commands: the planner alone.
    Kinematic,
}

impl Mode {
    /// Name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Physics => "physics",
            Mode::Kinematic => "kinematic",
        }
    }
}

pub use super::one_or_many::OneOrMany;

fn deserialize_from_str<'de, D: Deserializer<'de>, T: std::str::FromStr<Err = String>>(
    d: D,
) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    s.parse().map_err(de::Error::custom)
}

/// A method name in a scenario (`common`, `cp`, `cp-opt`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodName(pub MethodKind);
impl<'de> Deserialize<'de> for MethodName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_from_str(d).map(MethodName)
    }
}

/// `[robot]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// URDF path, relative to the scenario file.
    pub urdf: PathBuf,
    /// Planner settings file, relative to the scenario file (default: beside the URDF).
    #[serde(default)]
    pub settings: Option<PathBuf>,
    /// Folders that hold package folders, for the URDF's `package://` mesh paths, relative to
    /// the scenario file (searched before `ROS_PACKAGE_PATH`).
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// What the verdict checks: `urdf` (the default: the URDF's collision shapes) or
    /// `capsules` (the methods' capsule model, on purpose; said in the notes).
    #[serde(default)]
    pub collision: CollisionModel,
    /// An SRDF whose `<disable_collisions>` give the pairs of links allowed to touch,
    /// relative to the scenario file (default: the settings file's, or computed).
    #[serde(default)]
    pub srdf: Option<PathBuf>,
    /// What the methods are told about the arm's links: `fitted` (the default: the capsules
    /// around the link segments, and the real shapes of every link they leave uncovered) or
    /// `capsules` (the segments' capsules only, as the paper models the arm).
    #[serde(default)]
    pub link_model: LinkModel,
}

/// `[robot] link_model`: the methods' model of the arm's links (`planner::links`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LinkModel {
    /// The segments' capsules, and each link they leave uncovered by its own shapes.
    #[default]
    Fitted,
    /// The segments' capsules only.
    Capsules,
}

/// `[robot] collision`: the geometry the verdict checks.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CollisionModel {
    /// The URDF's `<collision>` shapes (meshes as convex hulls), the whole robot.
    #[default]
    Urdf,
    /// A capsule around every link segment of the chain (the methods' model).
    Capsules,
}

/// Tool axis rule in a scenario.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ToolAxisName {
    /// Tool z along -n (the circle's or the planar path's normal).
    Normal,
    /// Tool z towards the centre (a circle or one arc).
    Radial,
    /// One orientation in the base frame (`tool_rpy_rad`; default tool z down).
    Fixed,
    /// The welding convention: tool x along the travel, tool z against `surface_normal_m`,
    /// tilted by `work_angle_rad` and `travel_angle_rad`.
    Seam,
}

/// Where the teaching points lie on a path other than the circle (`[task] teaching_points_at`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum TeachingAt {
    /// Equally spaced over arc length from the start (the default, as on the circle).
    #[default]
    Equal,
    /// Every piece's ends among them (the corners and the blends' ends), the rest spread over
    /// the pieces by their lengths; the count stays `teaching_points`.
    Pieces,
}

/// The kind of the task path (`[task] path`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PathName {
    /// The paper's circle (the default).
    #[default]
    Circle,
    /// A straight line `from_m` -> `to_m`.
    Line,
    /// An open arc `p1_m` -> `p3_m` through `via_m` or about `centre_m`.
    Arc,
    /// `start_m` and `[[task.segments]]`.
    Segments,
    /// The polyline of a CSV file's points.
    File,
}

/// One `[[task.segments]]` entry: a line (`line = true`) or an arc (`arc_via_m` or
/// `arc_centre_m`) to `to_m`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SegmentSection {
    /// `true`: a straight line to `to_m`.
    #[serde(default)]
    pub line: Option<bool>,
    /// A point the arc passes through [m].
    #[serde(default)]
    pub arc_via_m: Option<[f64; 3]>,
    /// The arc's centre [m] (the shorter way round).
    #[serde(default)]
    pub arc_centre_m: Option<[f64; 3]>,
    /// Where the segment ends [m].
    pub to_m: [f64; 3],
    /// Blend radius at the corner where this segment ends [m] (default `[task]
    /// blend_radius_m`).
    #[serde(default)]
    pub blend_radius_m: Option<f64>,
    /// The workpiece surface's normal along this segment, for `tool_axis = "seam"` (default
    /// `[task] surface_normal_m`); through the blend after it the normal turns to the next's.
    #[serde(default)]
    pub surface_normal_m: Option<[f64; 3]>,
}

fn default_radius_scale() -> OneOrMany<f64> {
    OneOrMany::one(1.0)
}

fn default_teaching_points() -> OneOrMany<usize> {
    OneOrMany::one(8)
}

/// One combination of the `[task]` lists: a speed and a number of teaching points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskVariant {
    /// Index into [`super::Scenario::task_paths`].
    pub path: usize,
    /// Speed along the path [m/s].
    pub speed_m_s: f64,
    /// Factor on the circle's radius, about its centre (`[task] radius_scale`, default 1).
    pub radius_scale: f64,
    /// Acceleration of another path's speed profile (`[task] accel_m_s2`) [m/s^2].
    pub accel_m_s2: Option<f64>,
    /// Teaching points.
    pub teaching_points: usize,
}

/// `[task]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// First point of the circle, where the turn starts [m] (the three-point form).
    #[serde(default)]
    pub p1_m: Option<[f64; 3]>,
    /// Second point [m].
    #[serde(default)]
    pub p2_m: Option<[f64; 3]>,
    /// Third point [m].
    #[serde(default)]
    pub p3_m: Option<[f64; 3]>,
    /// Centre of the circle [m] (the centre form, with `radius_m` and `normal`).
    #[serde(default)]
    pub centre_m: Option<[f64; 3]>,
    /// Radius [m].
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Normal of the circle's plane (any length); the turn runs counter-clockwise about it.
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
    /// Where the turn starts, from the base x axis projected onto the plane [rad] (default 0).
    #[serde(default)]
    pub start_angle_rad: Option<f64>,
    /// The tool's turn about its own axis, added to the tool-axis rule [rad] (default 0).
    #[serde(default)]
    pub tool_roll_rad: Option<f64>,
    /// Speed along the circle [m/s]; a list is an axis.
    pub speed_m_s: OneOrMany<f64>,
    /// Factor on the radius, the circle scaled about its centre (P1..P3 with it); a list is an
    /// axis (default 1: the circle as given). For sensitivity studies of a lost or guessed
    /// circle (docs/REPRODUCTION.md).
    #[serde(default = "default_radius_scale")]
    pub radius_scale: OneOrMany<f64>,
    /// `normal` or `radial` on the circle (required there); `fixed` (the default elsewhere),
    /// `normal`, `radial` (one arc) or `seam` on other paths.
    #[serde(default)]
    pub tool_axis: Option<ToolAxisName>,
    /// The path's kind (default `circle`).
    #[serde(default)]
    pub path: PathName,
    /// A line's start [m].
    #[serde(default)]
    pub from_m: Option<[f64; 3]>,
    /// A line's end [m].
    #[serde(default)]
    pub to_m: Option<[f64; 3]>,
    /// A point on an arc between `p1_m` and `p3_m` [m].
    #[serde(default)]
    pub via_m: Option<[f64; 3]>,
    /// Where a `segments` path starts [m].
    #[serde(default)]
    pub start_m: Option<[f64; 3]>,
    /// The legs of a `segments` path.
    #[serde(default)]
    pub segments: Option<Vec<SegmentSection>>,
    /// A `file` path's CSV (`x_m,y_m,z_m` and optionally `roll_rad,pitch_rad,yaw_rad`),
    /// relative to the scenario.
    #[serde(default)]
    pub file: Option<String>,
    /// Radius of the fillet at every corner (0: the tool stops there) [m].
    #[serde(default)]
    pub blend_radius_m: Option<f64>,
    /// Whether a `segments` or `file` path returns to its start.
    #[serde(default)]
    pub closed: Option<bool>,
    /// Acceleration of the trapezoidal speed profile [m/s^2]; a list is an axis. Required for
    /// open paths and paths with sharp corners.
    #[serde(default)]
    pub accel_m_s2: Option<OneOrMany<f64>>,
    /// The tool's roll, pitch and yaw in the base frame for `tool_axis = "fixed"` (URDF rpy)
    /// [rad] (default [pi, 0, 0]: tool z down).
    #[serde(default)]
    pub tool_rpy_rad: Option<[f64; 3]>,
    /// The workpiece surface's normal for `tool_axis = "seam"`.
    #[serde(default)]
    pub surface_normal_m: Option<[f64; 3]>,
    /// The seam's work angle: tool z tilted from -surface normal about the travel [rad].
    #[serde(default)]
    pub work_angle_rad: Option<f64>,
    /// The seam's travel angle, push positive, drag negative [rad].
    #[serde(default)]
    pub travel_angle_rad: Option<f64>,
    /// `equal` (default) or `pieces`: every piece's ends are teaching points too.
    #[serde(default)]
    pub teaching_points_at: Option<TeachingAt>,
    /// Teaching points on the circle (default 8, the paper's); a list is an axis.
    #[serde(default = "default_teaching_points")]
    pub teaching_points: OneOrMany<usize>,
    /// The redundancy parameter at P1 [rad] (default: per branch, the psi farthest from the
    /// joint limits, moved to the nearest clear one when an obstacle is in the way).
    #[serde(default)]
    pub start_psi_rad: Option<f64>,
    /// The largest tool error a run may have and still count as a result of its method [m]:
    /// a run beyond it is flagged `implausible` (default: a quarter of the circle's radius).
    #[serde(default)]
    pub plausible_error_m: Option<f64>,
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Methods to run (default all three).
    #[serde(default)]
    pub methods: Option<Vec<MethodName>>,
    /// Step periods of `cp` and `cp-opt` [s] (default [0.75]).
    #[serde(default)]
    pub step_periods_s: Option<Vec<f64>>,
    /// Layouts to run (default every layout of the file).
    #[serde(default)]
    pub layouts: Option<Vec<String>>,
    /// `physics` and/or `kinematic` (default physics).
    #[serde(default)]
    pub modes: Option<Vec<ModeName>>,
    /// The file format of the runs' time series: `parquet` (default) or `csv`; a sweep's
    /// `--series` overrides it.
    #[serde(default)]
    pub series: Option<SeriesFormat>,
}

/// The file format of a sweep's time series (`[sweep] series`, `--series`; written and read by
/// `crate::run::series_file`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SeriesFormat {
    /// Parquet, zstd-compressed (`series/<key>.parquet`).
    #[default]
    Parquet,
    /// CSV text (`series/<key>.csv`), the values printed at fixed decimals.
    Csv,
}

impl SeriesFormat {
    /// Every format.
    pub const ALL: [SeriesFormat; 2] = [SeriesFormat::Parquet, SeriesFormat::Csv];

    /// The file extension, without the dot, which is also the format's name (`--series`).
    pub fn extension(self) -> &'static str {
        match self {
            SeriesFormat::Parquet => "parquet",
            SeriesFormat::Csv => "csv",
        }
    }

    /// The format named `name` (`parquet`, `csv`).
    pub fn named(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.extension() == name)
    }

    /// The format of a file, by its extension.
    pub fn of_path(path: &Path) -> Option<Self> {
        Self::named(path.extension()?.to_str()?)
    }
}

/// A mode name in a scenario.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ModeName {
    /// The physics simulation.
    Physics,
    /// Exact integration of the commands.
    Kinematic,
}

/// Motor model name in a scenario.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MotorModelName {
    /// Acceleration-based gains.
    Acceleration,
    /// Force-based gains.
    Force,
}

/// A drive model name in a scenario (`ideal`, `impedance`, `velocity_pi`).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct DriveName(pub sim::DriveKind);
impl<'de> Deserialize<'de> for DriveName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        match s.as_str() {
            "ideal" => Ok(Self(sim::DriveKind::Ideal)),
            "impedance" => Ok(Self(sim::DriveKind::Impedance)),
            "velocity_pi" => Ok(Self(sim::DriveKind::VelocityPi)),
            other => Err(de::Error::custom(format!(
                "unknown drive {other:?}; expected \"ideal\", \"impedance\" or \"velocity_pi\""
            ))),
        }
    }
}
impl fmt::Debug for DriveName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0.name())
    }
}

/// A command interface name in a scenario (`direct`, `rate_limited`).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct InterfaceName(pub sim::Interface);
impl<'de> Deserialize<'de> for InterfaceName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        match s.as_str() {
            "direct" => Ok(Self(sim::Interface::Direct)),
            "rate_limited" => Ok(Self(sim::Interface::RateLimited)),
            other => Err(de::Error::custom(format!(
                "unknown interface {other:?}; expected \"direct\" or \"rate_limited\""
            ))),
        }
    }
}
impl fmt::Debug for InterfaceName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0.name())
    }
}

/// `[sim]`: simulator parameters; every key may be a list (a sweep axis).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSection {
    /// Physics step [s] (default 0.001).
    pub physics_step_s: Option<OneOrMany<f64>>,
    /// Solver iterations (default 1).
    pub solver_iterations: Option<OneOrMany<usize>>,
    /// Inner PGS sweeps (default 24).
    pub pgs_iterations: Option<OneOrMany<usize>>,
    /// `acceleration` or `force` (default acceleration).
    pub motor_model: Option<OneOrMany<MotorModelName>>,
    /// Motor velocity gain (default 1e8).
    pub motor_damping: Option<OneOrMany<f64>>,
    /// Drive armature [kg m^2] (default 0.1).
    pub armature_kg_m2: Option<OneOrMany<f64>>,
    /// Gravity (default true).
    pub gravity: Option<OneOrMany<bool>>,
    /// `ideal`, `impedance` or `velocity_pi` (default ideal).
    pub drive: Option<OneOrMany<DriveName>>,
    /// `direct` or `rate_limited` (default direct).
    pub interface: Option<OneOrMany<InterfaceName>>,
    /// Drive and interface tick [s] (default 0.001).
    pub drive_period_s: Option<OneOrMany<f64>>,
    /// Command latency [s] (default 0).
    pub command_delay_s: Option<OneOrMany<f64>>,
    /// Encoder noise standard deviation [rad] (default 0).
    pub joint_noise_rad: Option<OneOrMany<f64>>,
    /// Seed of the encoder noise (default 0).
    pub noise_seed: Option<OneOrMany<u64>>,
    /// Scale on the drive gains (default 1).
    pub drive_gain_scale: Option<OneOrMany<f64>>,
    /// Recording tick [s] (default 0.01).
    pub record_tick_s: Option<f64>,
}

/// A whole scenario file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name (default: the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// The robot.
    pub robot: RobotSection,
    /// The task.
    pub task: TaskSection,
    /// Named obstacle layouts (`[layouts.none]` may be empty), fixed or generated
    /// (`crate::layouts`).
    pub layouts: BTreeMap<String, toml::Value>,
    /// Sweep axes.
    #[serde(default)]
    pub sweep: Option<SweepSection>,
    /// Method tunables.
    #[serde(default)]
    pub method: super::method_section::MethodSection,
    /// Simulator parameters.
    #[serde(default)]
    pub sim: SimSection,
    /// A search over the method's tunables (`harness tune`; read by `crate::tune`, kept
    /// whole here). A folder sweep leaves files with this table out.
    #[serde(default)]
    pub tune: Option<toml::Value>,
    /// `[external.NAME]`: planners of the user's, run as `ext:NAME` (`crate::external`).
    #[serde(default)]
    pub external: BTreeMap<String, crate::external::ExternalSection>,
    /// `[study]`: this file is one row of a sensitivity study (`super::study`).
    #[serde(default)]
    pub study: Option<super::study::StudySection>,
}
