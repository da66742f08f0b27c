//! Scenario files (TOML, SI units): robot, task, obstacle layouts, sweep axes and the tunable
//! settings. Every key, its unit and its default: `scenarios/README.md`.
//!
//! Any tunable in `[method]` and `[sim]` may be a list; each list is a sweep axis.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use planner::methods::{MethodKind, MethodSettings, ViaRule};
use planner::obstacles::{LayoutSpec, Obstacle};
use planner::path::{Circle, ToolAxis};
use serde::Deserialize;
use serde::de::{self, Deserializer, IntoDeserializer, SeqAccess, Visitor};

use crate::closed_loop::Mode;

/// One value or a list of values (a sweep axis).
#[derive(Clone, Debug, PartialEq)]
pub struct OneOrMany<T>(pub Vec<T>);

impl<T> OneOrMany<T> {
    fn one(v: T) -> Self {
        Self(vec![v])
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        macro_rules! scalar {
            ($name:ident, $ty:ty) => {
                fn $name<E: de::Error>(self, v: $ty) -> Result<Self::Value, E> {
                    T::deserialize(v.into_deserializer()).map(|x| OneOrMany(vec![x]))
                }
            };
        }
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a value or a non-empty list of values")
            }
            scalar!(visit_bool, bool);
            scalar!(visit_i64, i64);
            scalar!(visit_u64, u64);
            scalar!(visit_f64, f64);
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(|x| OneOrMany(vec![x]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element()? {
                    out.push(x);
                }
                if out.is_empty() {
                    return Err(de::Error::custom("an empty list gives no runs"));
                }
                Ok(OneOrMany(out))
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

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

/// A via rule name in a scenario (`heuristic`, `rest`, `path`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ViaName(pub ViaRule);
impl<'de> Deserialize<'de> for ViaName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_from_str(d).map(ViaName)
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
}

/// Tool axis rule in a scenario.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ToolAxisName {
    /// Tool z along -n.
    Normal,
    /// Tool z towards the centre.
    Radial,
}

fn default_teaching_points() -> OneOrMany<usize> {
    OneOrMany::one(8)
}

/// One combination of the `[task]` lists: a speed and a number of teaching points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskVariant {
    /// Index into [`Scenario::circles`].
    pub circle: usize,
    /// Speed along the circle [m/s].
    pub speed_m_s: f64,
    /// Teaching points.
    pub teaching_points: usize,
}

/// `[task]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// First point of the circle, where the turn starts [m].
    pub p1_m: [f64; 3],
    /// Second point [m].
    pub p2_m: [f64; 3],
    /// Third point [m].
    pub p3_m: [f64; 3],
    /// Speed along the circle [m/s]; a list is an axis.
    pub speed_m_s: OneOrMany<f64>,
    /// `normal` or `radial`.
    pub tool_axis: ToolAxisName,
    /// Teaching points on the circle (default 8, the paper's); a list is an axis.
    #[serde(default = "default_teaching_points")]
    pub teaching_points: OneOrMany<usize>,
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

/// `[method]`: the tunables of the methods; every key may be a list (a sweep axis).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSection {
    /// See [`MethodSettings::control_tick_s`].
    pub control_tick_s: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::compensation_gain`].
    pub compensation_gain: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::acceleration_adjustment`].
    pub acceleration_adjustment: Option<OneOrMany<bool>>,
    /// See [`MethodSettings::psi_rate_max_rad_s`].
    pub psi_rate_max_rad_s: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::psi_accel_max_rad_s2`].
    pub psi_accel_max_rad_s2: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::lookahead_s`].
    pub lookahead_s: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::end_of_step_corrections`].
    pub end_of_step_corrections: Option<OneOrMany<usize>>,
    /// See [`MethodSettings::safety_distance_m`].
    pub safety_distance_m: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::polynomial_degree`].
    pub polynomial_degree: Option<OneOrMany<u8>>,
    /// See [`MethodSettings::via`].
    pub via: Option<OneOrMany<ViaName>>,
    /// See [`MethodSettings::kp_per_s`].
    pub kp_per_s: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::diffik_kp_per_s`].
    pub diffik_kp_per_s: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::diffik_damping`].
    pub diffik_damping: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::diffik_influence_m`].
    pub diffik_influence_m: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::diffik_null_gain`].
    pub diffik_null_gain: Option<OneOrMany<f64>>,
    /// See [`MethodSettings::diffik_at_step_period`].
    pub diffik_at_step_period: Option<bool>,
}

impl MethodSection {
    /// The keys written in the section, each with its number of values (a list is an axis).
    pub fn given(&self) -> Vec<(&'static str, usize)> {
        fn n<T>(v: &Option<OneOrMany<T>>) -> Option<usize> {
            v.as_ref().map(|v| v.0.len())
        }
        [
            ("control_tick_s", n(&self.control_tick_s)),
            ("compensation_gain", n(&self.compensation_gain)),
            ("acceleration_adjustment", n(&self.acceleration_adjustment)),
            ("psi_rate_max_rad_s", n(&self.psi_rate_max_rad_s)),
            ("psi_accel_max_rad_s2", n(&self.psi_accel_max_rad_s2)),
            ("lookahead_s", n(&self.lookahead_s)),
            ("end_of_step_corrections", n(&self.end_of_step_corrections)),
            ("safety_distance_m", n(&self.safety_distance_m)),
            ("polynomial_degree", n(&self.polynomial_degree)),
            ("via", n(&self.via)),
            ("kp_per_s", n(&self.kp_per_s)),
            ("diffik_kp_per_s", n(&self.diffik_kp_per_s)),
            ("diffik_damping", n(&self.diffik_damping)),
            ("diffik_influence_m", n(&self.diffik_influence_m)),
            ("diffik_null_gain", n(&self.diffik_null_gain)),
            ("diffik_at_step_period", self.diffik_at_step_period.map(|_| 1)),
        ]
        .into_iter()
        .filter_map(|(k, n)| n.map(|n| (k, n)))
        .collect()
    }
}

/// Checks the `[method]` keys against the methods of the sweep: a key that no method of the
/// sweep reads is refused (it would change nothing), a list that some of them do not read is
/// a warning (their runs are not repeated per value). Returns the warnings.
///
/// # Errors
/// The first key no method of the sweep reads, with its line.
fn check_tunables(
    section: &MethodSection,
    methods: &[MethodKind],
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<Vec<String>> {
    let names = |ms: &[MethodKind]| ms.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ");
    let mut warnings = Vec::new();
    for (key, values) in section.given() {
        let (readers, others): (Vec<MethodKind>, Vec<MethodKind>) =
            methods.iter().partition(|m| m.reads(key));
        if readers.is_empty() {
            let wanted: Vec<&str> =
                MethodKind::ALL.iter().filter(|m| m.reads(key)).map(|m| m.name()).collect();
            bail!(
                "{}: no method of the sweep ({}) reads it; it is read by {} (each method's tunables: scenarios/README.md)",
                at("method", key),
                names(methods),
                wanted.join(", ")
            );
        }
        if values > 1 && !others.is_empty() {
            warnings.push(format!(
                "{}: the list applies to {} only; {} do not read it (their runs are not repeated per value)",
                at("method", key),
                names(&readers),
                names(&others)
            ));
        }
    }
    Ok(warnings)
}

/// The warning of `planner::infer::check_redundancy_joint_along` at the configurations of the
/// teaching points of `circle` (IK at the psi farthest from the limits, first branch that
/// reaches each).
fn redundancy_along_path(model: &planner::Model, circle: &Circle, teaching_points: usize) -> Option<String> {
    let search = planner::redundancy::PsiSearch { grid: 19, refine_iterations: 10 };
    let configurations: Vec<planner::JointVector> = circle
        .teaching_times(teaching_points)
        .iter()
        .take(teaching_points)
        .filter_map(|t| {
            let pose = circle.sample(*t).pose;
            planner::Branch::ALL.iter().find_map(|b| model.ik_best_psi(&pose, *b, search).ok().map(|s| s.q))
        })
        .collect();
    planner::infer::check_redundancy_joint_along(model, &configurations)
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
    pub method: MethodSection,
    /// Simulator parameters.
    #[serde(default)]
    pub sim: SimSection,
}

/// A loaded, validated scenario.
#[derive(Debug)]
pub struct Scenario {
    /// The file.
    pub path: PathBuf,
    /// Name (file stem unless given).
    pub name: String,
    /// The file as parsed.
    pub file: ScenarioFile,
    /// The robot.
    pub model: planner::Model,
    /// The URDF path as resolved.
    pub urdf: PathBuf,
    /// The circle at the first speed (geometry, figures, the classification of layouts).
    pub path_circle: Circle,
    /// The circle at every speed of `[task] speed_m_s`, in order.
    pub circles: Vec<Circle>,
    /// Built obstacle layouts by name, fixed and generated (`FAMILY#k`).
    pub layouts: BTreeMap<String, Vec<Obstacle>>,
    /// Every layout's obstacles as specs (generated ones as drawn).
    pub layout_specs: BTreeMap<String, LayoutSpec>,
    /// Generated families: name -> member layout names, in order.
    pub families: BTreeMap<String, Vec<String>>,
    /// Class of every generated layout (`free`, `blocking`, `infeasible`).
    pub classes: BTreeMap<String, crate::layouts::Class>,
    /// FNV-1a hash of the file's bytes, for provenance and run ids.
    pub hash: u64,
    /// What loaded but deserves a word (a `[method]` list some methods do not read), each
    /// naming the file, line and key.
    pub warnings: Vec<String>,
}

/// FNV-1a, 64 bit: a stable hash for ids and provenance (not for security).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3))
}

/// 1-based line of `key` in `[section]`, or in a table below it (`[[section.boxes]]`), or of the
/// section's header when the key is not written there; 0 when neither is found.
fn line_of_key(text: &str, section: &str, key: &str) -> usize {
    // `boxes.size_min_m` in `layouts.rand.random` is `size_min_m` in `layouts.rand.random.boxes`.
    if let Some((sub, rest)) = key.split_once('.')
        && !section.is_empty()
    {
        let line = line_of_key(text, &format!("{section}.{sub}"), rest);
        if line > 0 {
            return line;
        }
    }
    let mut in_section = section.is_empty();
    let mut header = 0;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            let name = l.trim_matches(|c| c == '[' || c == ']').trim();
            in_section = name == section || name.starts_with(&format!("{section}."));
            if in_section && header == 0 {
                header = i + 1;
            }
        } else if in_section && !key.is_empty() && l.split('=').next().is_some_and(|k| k.trim() == key) {
            return i + 1;
        }
    }
    header
}

impl Scenario {
    /// Reads and validates the scenario at `path`; errors name the file, line and key.
    ///
    /// # Errors
    /// Unreadable file, TOML or schema errors (unknown keys, wrong types), impossible values
    /// (collinear circle points, bad obstacles, settings out of range), unloadable robot.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let file: ScenarioFile = toml::from_str(&text).map_err(|e| {
            anyhow!("{}: {}", path.display(), planner::settings::describe_toml_error(&text, &e))
        })?;
        let at = |section: &str, key: &str| {
            format!("{}:{}: [{section}] {key}", path.display(), line_of_key(&text, section, key))
        };
        let methods: Vec<MethodKind> = file
            .sweep
            .as_ref()
            .and_then(|s| s.methods.clone())
            .map_or_else(|| MethodKind::ALL.to_vec(), |m| m.into_iter().map(|m| m.0).collect());
        let warnings = check_tunables(&file.method, &methods, &at)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let urdf = dir.join(&file.robot.urdf);
        let model = match &file.robot.settings {
            Some(s) => {
                let settings =
                    planner::loader::read_settings(&dir.join(s)).with_context(|| at("robot", "settings"))?;
                planner::load_robot_with(&urdf, &settings)
            }
            None => planner::load_robot(&urdf),
        }
        .with_context(|| at("robot", "urdf"))?;
        let t = &file.task;
        let axis = match t.tool_axis {
            ToolAxisName::Normal => ToolAxis::Normal,
            ToolAxisName::Radial => ToolAxis::Radial,
        };
        let mut circles = Vec::new();
        for speed in &t.speed_m_s.0 {
            if !(*speed > 0.0 && speed.is_finite()) {
                bail!("{}: speeds must be positive, got {speed}", at("task", "speed_m_s"));
            }
            circles.push(
                Circle::through(t.p1_m.into(), t.p2_m.into(), t.p3_m.into(), *speed, axis)
                    .map_err(|e| anyhow!("{}: {e}", at("task", "p1_m")))?,
            );
        }
        let path_circle = circles[0].clone();
        let mut warnings = warnings;
        warnings.extend(model.warnings().iter().map(|w| format!("{}: {w}", at("robot", "urdf"))));
        warnings.extend(
            redundancy_along_path(&model, &path_circle, t.teaching_points.0[0])
                .map(|w| format!("{}: {w}", at("robot", "urdf"))),
        );
        // A step longer than one turn would plan past the end of the path.
        let shortest = circles.iter().map(Circle::duration_s).fold(f64::INFINITY, f64::min);
        for period in file.sweep.iter().flat_map(|s| s.step_periods_s.iter().flatten()) {
            if *period > shortest {
                bail!(
                    "{}: step period {period} s is longer than the circle's duration {shortest:.3} s",
                    at("sweep", "step_periods_s")
                );
            }
        }
        for n in &t.teaching_points.0 {
            if *n < 2 {
                bail!("{}: must be at least 2, got {n}", at("task", "teaching_points"));
            }
        }
        if file.layouts.is_empty() {
            bail!(
                "{}: at least one [layouts.NAME] table is needed (an empty one means no obstacles)",
                path.display()
            );
        }
        let mut entries = BTreeMap::new();
        for (name, value) in &file.layouts {
            entries.insert(name.clone(), crate::layouts::parse_entry(name, value.clone(), &at)?);
        }
        // Generated layouts are classified with the methods' first settings (safety distance).
        let first_settings =
            method_settings_axis_of(&file.method).into_iter().next().map(|(_, s)| s).unwrap_or_default();
        first_settings.validate().map_err(|(key, reason)| anyhow!("{}: {reason}", at("method", key)))?;
        let keep = crate::layouts::KeepOut {
            model: &model,
            circle: &path_circle,
            safety_distance_m: first_settings.safety_distance_m,
        };
        let built = crate::layouts::build(&entries, &keep, t.teaching_points.0[0], &first_settings, &at)?;
        // A fixed obstacle in the base or on the tool's path fails every run the same way:
        // refused here, with its name, instead.
        for (name, entry) in &entries {
            if !matches!(entry, crate::layouts::LayoutEntry::Fixed(_)) {
                continue;
            }
            for o in built.obstacles.get(name).into_iter().flatten() {
                if let Some(why) = keep.blocks_every_run(o) {
                    bail!(
                        "{}: obstacle {:?} of layout {name:?}: {why}; no run could pass it",
                        at(&format!("layouts.{name}"), "centre_m"),
                        o.name
                    );
                }
            }
        }
        let layouts = built.obstacles;
        if let Some(sweep) = &file.sweep {
            for l in sweep.layouts.iter().flatten() {
                if !layouts.contains_key(l) && !built.families.contains_key(l) {
                    bail!("{}: layout {l:?} is not defined", at("sweep", "layouts"));
                }
            }
            for period in sweep.step_periods_s.iter().flatten() {
                if !(*period > 0.0 && period.is_finite()) {
                    bail!("{}: step periods must be positive, got {period}", at("sweep", "step_periods_s"));
                }
            }
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned())
        });
        let scenario = Self {
            path: path.to_owned(),
            name,
            file,
            model,
            urdf,
            path_circle,
            circles,
            layouts,
            layout_specs: built.specs,
            families: built.families,
            classes: built.classes,
            hash: fnv1a(text.as_bytes()),
            warnings,
        };
        for settings in scenario.method_settings_axis() {
            settings.1.validate().map_err(|(key, reason)| anyhow!("{}: {reason}", at("method", key)))?;
        }
        // Every combination of the simulator's settings is built once here, so that bad values
        // and unstable drive gains are refused when the file loads, with the key's line.
        for (_, params) in scenario.sim_axis() {
            if let Err(e) = sim::Sim::new(&scenario.model, &[], params) {
                let key = match &e {
                    sim::SimError::InvalidParameter { key, .. } => *key,
                    _ => "",
                };
                bail!("{}: {e}", at("sim", key));
            }
        }
        Ok(scenario)
    }

    /// Methods of the sweep.
    pub fn methods(&self) -> Vec<MethodKind> {
        self.file
            .sweep
            .as_ref()
            .and_then(|s| s.methods.clone())
            .map_or_else(|| MethodKind::ALL.to_vec(), |m| m.into_iter().map(|m| m.0).collect())
    }

    /// Step periods of the sweep [s].
    pub fn step_periods_s(&self) -> Vec<f64> {
        self.file.sweep.as_ref().and_then(|s| s.step_periods_s.clone()).unwrap_or_else(|| vec![0.75])
    }

    /// Layouts of the sweep: the `[sweep] layouts` (a family name standing for all its
    /// members), or every fixed layout and every family member.
    pub fn layout_names(&self) -> Vec<String> {
        let named = self.file.sweep.as_ref().and_then(|s| s.layouts.clone()).unwrap_or_else(|| {
            self.layouts
                .keys()
                .filter(|l| !l.contains('#'))
                .cloned()
                .chain(self.families.keys().cloned())
                .collect()
        });
        named
            .into_iter()
            .flat_map(|l| match self.families.get(&l) {
                Some(members) => members.clone(),
                None => vec![l],
            })
            .collect()
    }

    /// The family a layout belongs to, if it is generated.
    pub fn family_of<'a>(&self, layout: &'a str) -> Option<&'a str> {
        layout.split_once('#').map(|(f, _)| f).filter(|f| self.families.contains_key(*f))
    }

    /// Whether `layout` is a generated layout classified infeasible (not run).
    pub fn is_infeasible(&self, layout: &str) -> bool {
        matches!(self.classes.get(layout), Some(crate::layouts::Class::Infeasible { .. }))
    }

    /// Modes of the sweep.
    pub fn modes(&self) -> Vec<Mode> {
        self.file.sweep.as_ref().and_then(|s| s.modes.clone()).map_or_else(
            || vec![Mode::Physics],
            |m| {
                m.into_iter()
                    .map(|m| match m {
                        ModeName::Physics => Mode::Physics,
                        ModeName::Kinematic => Mode::Kinematic,
                    })
                    .collect()
            },
        )
    }

    /// Recording tick [s].
    pub fn record_tick_s(&self) -> f64 {
        self.file.sim.record_tick_s.unwrap_or(0.01)
    }

    /// Every combination of the `[method]` lists, with a label of the keys that vary
    /// (`via=rest,compensation_gain=0.5`; empty when nothing varies). The step period is set
    /// per run.
    pub fn method_settings_axis(&self) -> Vec<(String, MethodSettings)> {
        method_settings_axis_of(&self.file.method)
    }

    /// Every combination of the `[sim]` lists, labelled like [`Self::method_settings_axis`].
    pub fn sim_axis(&self) -> Vec<(String, sim::SimParams)> {
        let m = &self.file.sim;
        let d = sim::SimParams::default();
        let model_name = |v: sim::MotorModel| match v {
            sim::MotorModel::AccelerationBased => MotorModelName::Acceleration,
            sim::MotorModel::ForceBased => MotorModelName::Force,
        };
        let mut out = vec![(Vec::new(), d)];
        out = axis(out, "physics_step_s", m.physics_step_s.as_ref(), d.dt_s, |s, v| s.dt_s = v);
        out = axis(out, "solver_iterations", m.solver_iterations.as_ref(), d.solver_iterations, |s, v| {
            s.solver_iterations = v
        });
        out = axis(out, "pgs_iterations", m.pgs_iterations.as_ref(), d.pgs_iterations, |s, v| {
            s.pgs_iterations = v
        });
        out = axis(out, "motor_model", m.motor_model.as_ref(), model_name(d.motor_model), |s, v| {
            s.motor_model = match v {
                MotorModelName::Acceleration => sim::MotorModel::AccelerationBased,
                MotorModelName::Force => sim::MotorModel::ForceBased,
            };
        });
        out =
            axis(out, "motor_damping", m.motor_damping.as_ref(), d.motor_damping, |s, v| s.motor_damping = v);
        out = axis(out, "armature_kg_m2", m.armature_kg_m2.as_ref(), d.armature_kg_m2, |s, v| {
            s.armature_kg_m2 = v
        });
        out = axis(out, "gravity", m.gravity.as_ref(), d.gravity, |s, v| s.gravity = v);
        out = axis(out, "drive", m.drive.as_ref(), DriveName(d.drive), |s, v| s.drive = v.0);
        out = axis(out, "interface", m.interface.as_ref(), InterfaceName(d.interface), |s, v| {
            s.interface = v.0
        });
        out = axis(out, "drive_period_s", m.drive_period_s.as_ref(), d.drive_period_s, |s, v| {
            s.drive_period_s = v
        });
        out = axis(out, "command_delay_s", m.command_delay_s.as_ref(), d.command_delay_s, |s, v| {
            s.command_delay_s = v
        });
        out = axis(out, "joint_noise_rad", m.joint_noise_rad.as_ref(), d.joint_noise_rad, |s, v| {
            s.joint_noise_rad = v
        });
        out = axis(out, "noise_seed", m.noise_seed.as_ref(), d.noise_seed, |s, v| s.noise_seed = v);
        out =
            axis(out, "drive_gain_scale", m.drive_gain_scale.as_ref(), d.gain_scale, |s, v| s.gain_scale = v);
        out.into_iter().map(|(l, s)| (l.join(","), s)).collect()
    }

    /// Every combination of the `[task]` lists, with a label of the keys that vary
    /// (`speed_m_s=0.02,teaching_points=4`; empty when nothing varies).
    pub fn task_axis(&self) -> Vec<(String, TaskVariant)> {
        let t = &self.file.task;
        let mut out = Vec::new();
        for (circle, speed) in t.speed_m_s.0.iter().enumerate() {
            for n in &t.teaching_points.0 {
                let mut label = Vec::new();
                if t.speed_m_s.0.len() > 1 {
                    label.push(format!("speed_m_s={}", fmt_value(speed)));
                }
                if t.teaching_points.0.len() > 1 {
                    label.push(format!("teaching_points={n}"));
                }
                out.push((label.join(","), TaskVariant { circle, speed_m_s: *speed, teaching_points: *n }));
            }
        }
        out
    }

    /// The first task variant (first speed, first number of teaching points).
    pub fn first_task(&self) -> TaskVariant {
        self.task_axis()[0].1
    }

    /// The task for `layout` at the first speed and number of teaching points.
    ///
    /// # Errors
    /// Unknown layout.
    pub fn task(&self, layout: &str) -> anyhow::Result<planner::methods::Task<'_>> {
        self.task_variant(layout, &self.first_task())
    }

    /// The task for `layout` in `variant`.
    ///
    /// # Errors
    /// Unknown layout.
    pub fn task_variant(
        &self,
        layout: &str,
        variant: &TaskVariant,
    ) -> anyhow::Result<planner::methods::Task<'_>> {
        let obstacles = self
            .layouts
            .get(layout)
            .ok_or_else(|| anyhow!("{}: no layout {layout:?}", self.path.display()))?;
        Ok(planner::methods::Task {
            model: &self.model,
            path: &self.circles[variant.circle],
            obstacles,
            teaching_points: variant.teaching_points,
        })
    }
}

/// Every combination of the `[method]` lists of `m`, with a label of the keys that vary
/// (`via=rest,compensation_gain=0.5`; empty when nothing varies). The step period is set per
/// run.
fn method_settings_axis_of(m: &MethodSection) -> Vec<(String, MethodSettings)> {
    let d = MethodSettings::default();
    let mut out = vec![(Vec::new(), d)];
    out =
        axis(out, "control_tick_s", m.control_tick_s.as_ref(), d.control_tick_s, |s, v| s.control_tick_s = v);
    out = axis(out, "compensation_gain", m.compensation_gain.as_ref(), d.compensation_gain, |s, v| {
        s.compensation_gain = v
    });
    out = axis(
        out,
        "acceleration_adjustment",
        m.acceleration_adjustment.as_ref(),
        d.acceleration_adjustment,
        |s, v| {
            s.acceleration_adjustment = v;
        },
    );
    out = axis(out, "psi_rate_max_rad_s", m.psi_rate_max_rad_s.as_ref(), d.psi_rate_max_rad_s, |s, v| {
        s.psi_rate_max_rad_s = v
    });
    out =
        axis(out, "psi_accel_max_rad_s2", m.psi_accel_max_rad_s2.as_ref(), d.psi_accel_max_rad_s2, |s, v| {
            s.psi_accel_max_rad_s2 = v;
        });
    out = axis(out, "lookahead_s", m.lookahead_s.as_ref(), d.lookahead_s, |s, v| s.lookahead_s = v);
    out = axis(
        out,
        "end_of_step_corrections",
        m.end_of_step_corrections.as_ref(),
        d.end_of_step_corrections,
        |s, v| {
            s.end_of_step_corrections = v;
        },
    );
    out = axis(out, "safety_distance_m", m.safety_distance_m.as_ref(), d.safety_distance_m, |s, v| {
        s.safety_distance_m = v
    });
    out = axis(out, "polynomial_degree", m.polynomial_degree.as_ref(), d.polynomial_degree, |s, v| {
        s.polynomial_degree = v
    });
    out = axis(out, "via", m.via.as_ref(), ViaName(d.via), |s, v| s.via = v.0);
    out = axis(out, "kp_per_s", m.kp_per_s.as_ref(), d.kp_per_s, |s, v| s.kp_per_s = v);
    out = axis(out, "diffik_kp_per_s", m.diffik_kp_per_s.as_ref(), d.diffik_kp_per_s, |s, v| {
        s.diffik_kp_per_s = v
    });
    out =
        axis(out, "diffik_damping", m.diffik_damping.as_ref(), d.diffik_damping, |s, v| s.diffik_damping = v);
    out = axis(out, "diffik_influence_m", m.diffik_influence_m.as_ref(), d.diffik_influence_m, |s, v| {
        s.diffik_influence_m = v
    });
    out = axis(out, "diffik_null_gain", m.diffik_null_gain.as_ref(), d.diffik_null_gain, |s, v| {
        s.diffik_null_gain = v
    });
    let at_period = m.diffik_at_step_period.unwrap_or(d.diffik_at_step_period);
    for (_, s) in &mut out {
        s.diffik_at_step_period = at_period;
    }
    out.into_iter().map(|(l, s)| (l.join(","), s)).collect()
}

/// Multiplies `combinations` by the values of one key (its default when the key is absent);
/// a key with several values adds `key=value` to the labels.
fn axis<S: Copy, V: Clone + fmt::Debug>(
    combinations: Vec<(Vec<String>, S)>,
    key: &str,
    values: Option<&OneOrMany<V>>,
    default: V,
    set: impl Fn(&mut S, V),
) -> Vec<(Vec<String>, S)> {
    let values = values.cloned().unwrap_or_else(|| OneOrMany::one(default));
    let varies = values.0.len() > 1;
    combinations
        .into_iter()
        .flat_map(|(labels, s)| {
            values
                .0
                .iter()
                .map(|v| {
                    let mut s = s;
                    set(&mut s, v.clone());
                    let mut labels = labels.clone();
                    if varies {
                        labels.push(format!("{key}={}", fmt_value(v)));
                    }
                    (labels, s)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Formats a scenario value for labels.
fn fmt_value<T: fmt::Debug>(v: &T) -> String {
    let s = format!("{v:?}");
    match s.strip_prefix("ViaName(").and_then(|r| r.strip_suffix(')')) {
        Some(inner) => inner.to_lowercase(),
        None => s.to_lowercase(),
    }
}
