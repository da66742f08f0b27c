//! Generated obstacle layouts (`[layouts.NAME.random]`, `[layouts.NAME.shift]`), deterministic
//! from a seed, and the classification of every layout before the runs.
//!
//! A random family draws `count` layouts from one seeded stream (PCG-64), each with the boxes
//! and frames its tables ask for, every obstacle drawn uniformly from its ranges. An obstacle
//! must leave room for the arm to work, so it is redrawn from the same stream (at most
//! [`MAX_DRAWS`] times) when any of its parts comes within
//! - twice the link radius of the robot's base column (the segment from the base origin to the
//!   second joint's origin at q = 0), or
//! - the link radius plus the safety distance of the target circle (the tube the tool sweeps,
//!   checked at [`TUBE_SAMPLES`] points), so that the tool can pass.
//!
//! A shift family moves a fixed layout of the same file by each offset of a list, or along a
//! direction (a vector, or `"normal"`: the first frame's window normal) by each distance.
//! Generated layouts are named `NAME#0`, `NAME#1`, ...
//!
//! Classification, with the planner's own in-plane checks at the teaching points and at
//! [`CLASSIFY_SAMPLES`] instants between them: `free` (the start psi stays clear all along),
//! `blocking` (psi must move somewhere, and a clear psi exists everywhere), `infeasible` (no
//! clear start, or no clear psi at some instant, with where).

use std::collections::BTreeMap;

use anyhow::{anyhow, bail};
use nalgebra::{Rotation3, Unit, Vector3};
use parry3d_f64::math::{Pose as P3, Vector as V3};
use parry3d_f64::shape::{Ball, Capsule};
use planner::methods::{self, MethodSettings, Task};
use planner::obstacles::{BoxSpec, FrameSpec, LayoutSpec, Obstacle};
use planner::path::Circle;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// Draws of one obstacle before its region is declared unable to hold it.
pub const MAX_DRAWS: usize = 1000;
/// Points along the circle where the tube rule is checked.
pub const TUBE_SAMPLES: usize = 256;
/// Instants along the circle where the classification checks psi (besides the teaching points).
pub const CLASSIFY_SAMPLES: usize = 240;

/// What the centre ranges are measured from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RelativeTo {
    /// The robot base frame (default).
    #[default]
    Base,
    /// The target circle's centre (base-frame axes).
    Circle,
}

/// `[[layouts.NAME.random.boxes]]`: boxes drawn per layout.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomBoxes {
    /// Boxes per layout.
    pub count: usize,
    /// Lower corner of the region the centre is drawn from [m].
    pub centre_min_m: [f64; 3],
    /// Upper corner [m].
    pub centre_max_m: [f64; 3],
    /// `base` (default) or `circle`.
    #[serde(default)]
    pub relative_to: RelativeTo,
    /// Smallest full edge lengths [m].
    pub size_min_m: [f64; 3],
    /// Largest full edge lengths [m].
    pub size_max_m: [f64; 3],
    /// Each roll, pitch, yaw drawn in `[-max, max]` (default 0) [rad].
    #[serde(default)]
    pub rpy_max_rad: [f64; 3],
}

/// `[[layouts.NAME.random.frames]]`: frames (windows) drawn per layout.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFrames {
    /// Frames per layout.
    pub count: usize,
    /// Lower corner of the region the window centre is drawn from [m].
    pub centre_min_m: [f64; 3],
    /// Upper corner [m].
    pub centre_max_m: [f64; 3],
    /// `base` (default) or `circle`.
    #[serde(default)]
    pub relative_to: RelativeTo,
    /// Direction the window normal is drawn around (default +x, facing the robot).
    #[serde(default = "default_normal")]
    pub normal: [f64; 3],
    /// Half-angle of the cone the normal is drawn in, uniformly on the sphere cap [deg]
    /// (default 0: exactly `normal`); the roll about the normal is uniform.
    #[serde(default)]
    pub normal_cone_deg: f64,
    /// Outer width range [m].
    pub outer_width_min_m: f64,
    /// [m]
    pub outer_width_max_m: f64,
    /// Outer height range [m].
    pub outer_height_min_m: f64,
    /// [m]
    pub outer_height_max_m: f64,
    /// Bar thickness range [m].
    pub bar_thickness_min_m: f64,
    /// [m]
    pub bar_thickness_max_m: f64,
    /// Depth range [m].
    pub depth_min_m: f64,
    /// [m]
    pub depth_max_m: f64,
}

fn default_normal() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

/// `[layouts.NAME.random]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFamily {
    /// Layouts in the family.
    pub count: usize,
    /// Seed of the stream.
    pub seed: u64,
    /// Boxes drawn per layout, one table per kind.
    #[serde(default)]
    pub boxes: Vec<RandomBoxes>,
    /// Frames drawn per layout.
    #[serde(default)]
    pub frames: Vec<RandomFrames>,
}

/// A shift direction: a vector, or the base layout's first frame normal.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Direction {
    /// `"normal"`.
    Named(String),
    /// A vector (normalised).
    Vector([f64; 3]),
}

/// `[layouts.NAME.shift]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShiftFamily {
    /// The fixed layout of this file that is moved.
    pub base: String,
    /// Offsets, one layout each [m].
    #[serde(default)]
    pub offsets_m: Option<Vec<[f64; 3]>>,
    /// Direction of the shifts (with `distances_m` or `from_m`/`to_m`/`step_m`).
    #[serde(default)]
    pub direction: Option<Direction>,
    /// Distances along `direction` [m].
    #[serde(default)]
    pub distances_m: Option<Vec<f64>>,
    /// First distance of a grid [m].
    #[serde(default)]
    pub from_m: Option<f64>,
    /// Last distance of a grid [m] (included when on the grid).
    #[serde(default)]
    pub to_m: Option<f64>,
    /// Grid step [m].
    #[serde(default)]
    pub step_m: Option<f64>,
}

/// What a `[layouts.NAME]` table holds.
#[derive(Clone, Debug)]
pub enum LayoutEntry {
    /// Obstacles as written.
    Fixed(LayoutSpec),
    /// A random family.
    Random(RandomFamily),
    /// Shifted copies of a fixed layout.
    Shift(ShiftFamily),
}

/// Where in the scenario file a family's key is, for error messages.
pub type Locate<'a> = dyn Fn(&str, &str) -> String + 'a;

/// Parses one `[layouts.NAME]` value.
///
/// # Errors
/// Schema errors, with the section and key.
pub fn parse_entry(name: &str, value: toml::Value, at: &Locate<'_>) -> anyhow::Result<LayoutEntry> {
    let table =
        value.as_table().ok_or_else(|| anyhow!("{}: must be a table", at(&format!("layouts.{name}"), "")))?;
    let (random, shift) = (table.contains_key("random"), table.contains_key("shift"));
    if random || shift {
        if table.len() != 1 {
            bail!(
                "{}: a generated layout has only its `random` or `shift` table, not {:?}",
                at(&format!("layouts.{name}"), ""),
                table.keys().collect::<Vec<_>>()
            );
        }
        if random {
            let section = format!("layouts.{name}.random");
            let v = table["random"].clone();
            return RandomFamily::deserialize(v)
                .map(LayoutEntry::Random)
                .map_err(|e| anyhow!("{}: {}", at(&section, key_of(&e.to_string())), e.message_or_self()));
        }
        let section = format!("layouts.{name}.shift");
        let v = table["shift"].clone();
        return ShiftFamily::deserialize(v)
            .map(LayoutEntry::Shift)
            .map_err(|e| anyhow!("{}: {}", at(&section, key_of(&e.to_string())), e.message_or_self()));
    }
    LayoutSpec::deserialize(value).map(LayoutEntry::Fixed).map_err(|e| {
        anyhow!("{}: {}", at(&format!("layouts.{name}"), key_of(&e.to_string())), e.message_or_self())
    })
}

/// The key a serde message is about (`unknown field `x``, `missing field `x``), if it names one.
fn key_of(message: &str) -> &str {
    message.split('`').nth(1).unwrap_or("")
}

trait MessageOrSelf {
    fn message_or_self(&self) -> String;
}
impl MessageOrSelf for toml::de::Error {
    fn message_or_self(&self) -> String {
        self.message().trim().replace('\n', " ")
    }
}

/// One generated layout.
#[derive(Clone, Debug)]
pub struct Generated {
    /// `FAMILY#k`.
    pub name: String,
    /// Its obstacles as specs (for reports) ...
    pub spec: LayoutSpec,
    /// ... and built.
    pub obstacles: Vec<Obstacle>,
}

/// What the generation rules keep clear.
#[derive(Clone, Copy, Debug)]
pub struct KeepOut<'a> {
    /// The robot.
    pub model: &'a planner::Model,
    /// The target circle.
    pub circle: &'a Circle,
    /// Safety distance of the methods [m].
    pub safety_distance_m: f64,
}

impl KeepOut<'_> {
    /// Whether `obstacle` keeps clear of the base column (twice the link radius) and the
    /// circle's tube (the link radius plus the safety distance): the rule of generated layouts.
    pub fn allows(&self, obstacle: &Obstacle) -> bool {
        let r = self.model.link_radius_m();
        self.conflict(obstacle, 2.0 * r, r + self.safety_distance_m).is_none()
    }

    /// Why `obstacle` cannot be in the way of any run: a part overlapping the robot's base
    /// column (base origin to the second joint's origin at q = 0, as a capsule of the link
    /// radius) or reaching into the link radius around the circle, where the tool's own link
    /// must pass. `None` when neither; a fixed layout with such an obstacle is refused at load.
    pub fn blocks_every_run(&self, obstacle: &Obstacle) -> Option<String> {
        let r = self.model.link_radius_m();
        self.conflict(obstacle, r, r)
    }

    /// The first part of `obstacle` within `column_radius` of the base column or within
    /// `tube_radius` of the circle, with where.
    fn conflict(&self, obstacle: &Obstacle, column_radius: f64, tube_radius: f64) -> Option<String> {
        let (frames, _) = self.model.chain().zero_frames();
        let shoulder = frames.get(1).map_or(Vector3::zeros(), |f| f.translation.vector);
        let column = Capsule::new(V3::ZERO, V3::new(shoulder.x, shoulder.y, shoulder.z), column_radius);
        let ball = Ball::new(tube_radius);
        let duration = self.circle.duration_s();
        obstacle.parts.iter().find_map(|part| {
            let (pose, cuboid) = part.parry();
            let touches = |p: &P3, shape: &dyn parry3d_f64::shape::Shape| {
                parry3d_f64::query::distance(p, shape, &pose, &cuboid).is_ok_and(|d| d.distance <= 0.0)
            };
            if touches(&P3::IDENTITY, &column) {
                return Some(format!(
                    "{} overlaps the robot's base column (base to the shoulder at {:.3} m, within {column_radius:.3} m)",
                    part.name,
                    shoulder.norm()
                ));
            }
            (0..TUBE_SAMPLES).find_map(|k| {
                let t = duration * k as f64 / TUBE_SAMPLES as f64;
                let x = self.circle.sample(t).pose.translation.vector;
                touches(&P3::from_translation(V3::new(x.x, x.y, x.z)), &ball).then(|| {
                    format!(
                        "{} comes within {tube_radius:.3} m of the circle at t = {t:.3} s ({:.0}% of the circle), where the tool must pass",
                        part.name,
                        100.0 * t / duration
                    )
                })
            })
        })
    }
}

fn uniform(rng: &mut Pcg64, lo: f64, hi: f64) -> f64 {
    if hi > lo { rng.random_range(lo..=hi) } else { lo }
}

fn check_range(what: &str, lo: f64, hi: f64, at: &dyn Fn(&str) -> String) -> anyhow::Result<()> {
    if !(lo.is_finite() && hi.is_finite()) {
        bail!("{}: must be finite, got [{lo}, {hi}]", at(what));
    }
    if lo > hi {
        bail!("{}: min {lo} is above max {hi}", at(what));
    }
    Ok(())
}

impl RandomFamily {
    /// Checks counts and ranges; `at(key)` locates a key of the family for messages.
    ///
    /// # Errors
    /// Count 0, an empty family, min above max, non-positive sizes.
    pub fn validate(&self, at: &dyn Fn(&str) -> String) -> anyhow::Result<()> {
        if self.count == 0 {
            bail!("{}: must be at least 1", at("count"));
        }
        if self.boxes.is_empty() && self.frames.is_empty() {
            bail!(
                "{}: the family draws no obstacles (give [[...random.boxes]] or [[...random.frames]])",
                at("count")
            );
        }
        for b in &self.boxes {
            if b.count == 0 {
                bail!("{}: boxes per layout must be at least 1", at("boxes.count"));
            }
            for i in 0..3 {
                check_range("boxes.centre_min_m", b.centre_min_m[i], b.centre_max_m[i], at)?;
                check_range("boxes.size_min_m", b.size_min_m[i], b.size_max_m[i], at)?;
                if !(b.size_min_m[i] > 0.0) {
                    bail!("{}: sizes must be positive, got {}", at("boxes.size_min_m"), b.size_min_m[i]);
                }
                if !(b.rpy_max_rad[i] >= 0.0 && b.rpy_max_rad[i].is_finite()) {
                    bail!("{}: must be >= 0, got {}", at("boxes.rpy_max_rad"), b.rpy_max_rad[i]);
                }
            }
        }
        for f in &self.frames {
            if f.count == 0 {
                bail!("{}: frames per layout must be at least 1", at("frames.count"));
            }
            for i in 0..3 {
                check_range("frames.centre_min_m", f.centre_min_m[i], f.centre_max_m[i], at)?;
            }
            for (key, lo, hi) in [
                ("frames.outer_width_min_m", f.outer_width_min_m, f.outer_width_max_m),
                ("frames.outer_height_min_m", f.outer_height_min_m, f.outer_height_max_m),
                ("frames.bar_thickness_min_m", f.bar_thickness_min_m, f.bar_thickness_max_m),
                ("frames.depth_min_m", f.depth_min_m, f.depth_max_m),
            ] {
                check_range(key, lo, hi, at)?;
                if !(lo > 0.0) {
                    bail!("{}: must be positive, got {lo}", at(key));
                }
            }
            if 2.0 * f.bar_thickness_max_m >= f.outer_width_min_m.min(f.outer_height_min_m) {
                bail!(
                    "{}: bars this thick leave no window in the smallest frame",
                    at("frames.bar_thickness_max_m")
                );
            }
            if Vector3::from(f.normal).norm() < 1e-9 {
                bail!("{}: must not be zero", at("frames.normal"));
            }
            if !(f.normal_cone_deg >= 0.0 && f.normal_cone_deg <= 180.0) {
                bail!("{}: must be in [0, 180] deg, got {}", at("frames.normal_cone_deg"), f.normal_cone_deg);
            }
        }
        Ok(())
    }

    /// The family's layouts `NAME#0 ..`, drawn from its seed.
    ///
    /// # Errors
    /// A region that cannot hold an obstacle within [`MAX_DRAWS`] draws, named.
    pub fn generate(
        &self,
        name: &str,
        keep: &KeepOut<'_>,
        at: &dyn Fn(&str) -> String,
    ) -> anyhow::Result<Vec<Generated>> {
        let mut rng = Pcg64::seed_from_u64(self.seed);
        let offset = |rel: RelativeTo| match rel {
            RelativeTo::Base => Vector3::zeros(),
            RelativeTo::Circle => keep.circle.centre,
        };
        let mut out = Vec::with_capacity(self.count);
        for k in 0..self.count {
            let layout_name = format!("{name}#{k}");
            let mut spec = LayoutSpec::default();
            let mut obstacles = Vec::new();
            for (kind, b) in self.boxes.iter().enumerate() {
                for j in 0..b.count {
                    let obstacle_name = format!("box{kind}.{j}");
                    let (s, o) = draw(
                        &mut rng,
                        keep,
                        &layout_name,
                        &obstacle_name,
                        &|k| at(&format!("boxes.{k}")),
                        |rng| {
                            let c = offset(b.relative_to)
                                + Vector3::from_fn(|i, _| uniform(rng, b.centre_min_m[i], b.centre_max_m[i]));
                            let spec = BoxSpec {
                                name: obstacle_name.clone(),
                                centre_m: c.into(),
                                size_m: std::array::from_fn(|i| {
                                    uniform(rng, b.size_min_m[i], b.size_max_m[i])
                                }),
                                rpy_rad: std::array::from_fn(|i| {
                                    uniform(rng, -b.rpy_max_rad[i], b.rpy_max_rad[i])
                                }),
                            };
                            let built = spec.build();
                            (spec, built)
                        },
                    )?;
                    spec.boxes.push(s);
                    obstacles.push(o);
                }
            }
            for (kind, f) in self.frames.iter().enumerate() {
                for j in 0..f.count {
                    let obstacle_name = format!("frame{kind}.{j}");
                    let (s, o) = draw(
                        &mut rng,
                        keep,
                        &layout_name,
                        &obstacle_name,
                        &|k| at(&format!("frames.{k}")),
                        |rng| {
                            let c = offset(f.relative_to)
                                + Vector3::from_fn(|i, _| uniform(rng, f.centre_min_m[i], f.centre_max_m[i]));
                            let spec = FrameSpec {
                                name: obstacle_name.clone(),
                                centre_m: c.into(),
                                rpy_rad: frame_rpy(
                                    rng,
                                    &Vector3::from(f.normal),
                                    f.normal_cone_deg.to_radians(),
                                ),
                                outer_width_m: uniform(rng, f.outer_width_min_m, f.outer_width_max_m),
                                outer_height_m: uniform(rng, f.outer_height_min_m, f.outer_height_max_m),
                                bar_thickness_m: uniform(rng, f.bar_thickness_min_m, f.bar_thickness_max_m),
                                depth_m: uniform(rng, f.depth_min_m, f.depth_max_m),
                            };
                            let built = spec.build();
                            (spec, built)
                        },
                    )?;
                    spec.frames.push(s);
                    obstacles.push(o);
                }
            }
            out.push(Generated { name: layout_name, spec, obstacles });
        }
        Ok(out)
    }
}

/// Draws one obstacle until it builds and keeps out of the arm's way.
fn draw<S>(
    rng: &mut Pcg64,
    keep: &KeepOut<'_>,
    layout: &str,
    obstacle: &str,
    at: &dyn Fn(&str) -> String,
    mut once: impl FnMut(&mut Pcg64) -> (S, Result<Obstacle, String>),
) -> anyhow::Result<(S, Obstacle)> {
    for _ in 0..MAX_DRAWS {
        let (spec, built) = once(rng);
        if let Ok(o) = built
            && keep.allows(&o)
        {
            return Ok((spec, o));
        }
    }
    bail!(
        "{}: {layout}, {obstacle}: no draw in {MAX_DRAWS} kept clear of the robot's base column and the circle's tube (the region cannot hold the obstacle)",
        at("centre_min_m")
    )
}

/// Roll-pitch-yaw of a frame whose window normal (local z) is drawn uniformly in the cone of
/// half-angle `cone` around `axis`, with a uniform roll about it.
fn frame_rpy(rng: &mut Pcg64, axis: &Vector3<f64>, cone: f64) -> [f64; 3] {
    let axis = axis.normalize();
    // Uniform on the spherical cap: cos(theta) uniform in [cos(cone), 1].
    let cos_t = uniform(rng, cone.cos(), 1.0);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = uniform(rng, -std::f64::consts::PI, std::f64::consts::PI);
    let roll = uniform(rng, -std::f64::consts::PI, std::f64::consts::PI);
    let local = Vector3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
    let to_axis = Rotation3::rotation_between(&Vector3::z(), &axis)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let n = Unit::new_normalize(to_axis * local);
    let onto = Rotation3::rotation_between(&Vector3::z(), &n)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let r = onto * Rotation3::from_axis_angle(&Vector3::z_axis(), roll);
    let (a, b, c) = r.euler_angles();
    [a, b, c]
}

impl ShiftFamily {
    /// The shifted copies `NAME#0 ..` of the base layout.
    ///
    /// # Errors
    /// An unknown base layout, neither offsets nor a direction, an empty list, a bad grid.
    pub fn generate(
        &self,
        name: &str,
        fixed: &BTreeMap<String, LayoutSpec>,
        at: &dyn Fn(&str) -> String,
    ) -> anyhow::Result<Vec<Generated>> {
        let base = fixed
            .get(&self.base)
            .ok_or_else(|| anyhow!("{}: no fixed layout {:?} in this file", at("base"), self.base))?;
        let offsets: Vec<Vector3<f64>> = match (&self.offsets_m, &self.direction) {
            (Some(list), None) => list.iter().map(|o| Vector3::from(*o)).collect(),
            (None, Some(direction)) => {
                let d = match direction {
                    Direction::Vector(v) => Vector3::from(*v),
                    Direction::Named(s) if s == "normal" => {
                        let f = base.frames.first().ok_or_else(|| {
                            anyhow!("{}: \"normal\" needs a frame in layout {:?}", at("direction"), self.base)
                        })?;
                        Rotation3::from_euler_angles(f.rpy_rad[0], f.rpy_rad[1], f.rpy_rad[2]) * Vector3::z()
                    }
                    Direction::Named(s) => {
                        bail!("{}: {s:?} is neither \"normal\" nor a vector", at("direction"))
                    }
                };
                if !(d.norm() > 1e-9) {
                    bail!("{}: must not be zero", at("direction"));
                }
                let d = d.normalize();
                let distances: Vec<f64> = match (&self.distances_m, self.from_m, self.to_m, self.step_m) {
                    (Some(list), None, None, None) => list.clone(),
                    (None, Some(from), Some(to), Some(step)) => {
                        if !(step > 0.0 && from <= to && from.is_finite() && to.is_finite()) {
                            bail!(
                                "{}: need from_m <= to_m and step_m > 0, got {from}, {to}, {step}",
                                at("step_m")
                            );
                        }
                        let n = ((to - from) / step + 1e-9).floor() as usize;
                        (0..=n).map(|k| from + k as f64 * step).collect()
                    }
                    _ => bail!("{}: give `distances_m`, or `from_m`, `to_m` and `step_m`", at("direction")),
                };
                distances.iter().map(|s| d * *s).collect()
            }
            _ => bail!("{}: give either `offsets_m` or `direction` (with its distances)", at("base")),
        };
        if offsets.is_empty() {
            bail!("{}: the family is empty", at("base"));
        }
        offsets
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let mut spec = base.clone();
                for b in &mut spec.boxes {
                    b.centre_m = (Vector3::from(b.centre_m) + o).into();
                }
                for f in &mut spec.frames {
                    f.centre_m = (Vector3::from(f.centre_m) + o).into();
                }
                let obstacles = spec.build().map_err(|e| anyhow!("{}: {e}", at("base")))?;
                Ok(Generated { name: format!("{name}#{k}"), spec, obstacles })
            })
            .collect()
    }
}

/// How a layout stands before any run.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "class", rename_all = "lowercase")]
pub enum Class {
    /// The start psi stays clear all along the path.
    Free,
    /// Psi must move somewhere, and a clear psi exists everywhere.
    Blocking {
        /// First instant where the start psi interferes [s].
        first_blocked_s: f64,
    },
    /// No clear start, or no clear psi at some instant.
    Infeasible {
        /// Why.
        reason: String,
        /// Where on the path [s], when it is an instant.
        at_s: Option<f64>,
    },
}

impl Class {
    /// `free`, `blocking` or `infeasible`.
    pub fn name(&self) -> &'static str {
        match self {
            Class::Free => "free",
            Class::Blocking { .. } => "blocking",
            Class::Infeasible { .. } => "infeasible",
        }
    }
}

/// Classifies the layout of `task` with the methods' `settings` (safety distance).
pub fn classify(task: &Task<'_>, settings: &MethodSettings) -> Class {
    let model = task.model;
    let options = settings.clearance();
    let pose0 = task.path.sample(0.0).pose;
    let start_clear = planner::Branch::ALL.iter().any(|b| {
        model
            .ik_best_psi(&pose0, *b, planner::redundancy::PsiSearch::default())
            .is_ok_and(|s| model.solve_clear(&pose0, s.psi, *b, task.obstacles, &options).is_ok())
    });
    if !start_clear {
        let e =
            methods::initial_configuration(task, settings).err().map_or_else(String::new, |e| e.to_string());
        return Class::Infeasible { reason: format!("the start is blocked: {e}"), at_s: Some(0.0) };
    }
    let start = match methods::initial_configuration(task, settings) {
        Ok(s) => s,
        Err(e) => {
            return Class::Infeasible {
                reason: format!("no branch reaches every teaching point clear: {e}"),
                at_s: None,
            };
        }
    };
    let psi0 = start.q[model.redundancy_joint()];
    let duration = task.path.duration_s();
    let mut times: Vec<f64> =
        (0..CLASSIFY_SAMPLES).map(|k| duration * k as f64 / CLASSIFY_SAMPLES as f64).collect();
    times.extend(task.path.teaching_times(task.teaching_points));
    times.sort_by(f64::total_cmp);
    let mut ws = planner::Kinematics::new(model);
    let held_clear = |t: f64, ws: &mut planner::Kinematics| {
        model.ik(&task.path.sample(t).pose, psi0, start.branch).is_ok_and(|q| {
            model.is_clear(
                model.kinematics(&q, ws),
                task.obstacles,
                options.safety_distance_m,
                options.margin_m,
            )
        })
    };
    let Some(first_blocked_s) = times.iter().copied().find(|t| !held_clear(*t, &mut ws)) else {
        return Class::Free;
    };
    let mut psi = psi0;
    for t in times {
        match model.solve_clear(&task.path.sample(t).pose, psi, start.branch, task.obstacles, &options) {
            Ok(c) => psi = c.psi,
            Err(e) => {
                return Class::Infeasible {
                    reason: format!(
                        "no clear psi at t = {t:.2} s ({:.0}% of the circle): {e}",
                        100.0 * t / duration
                    ),
                    at_s: Some(t),
                };
            }
        }
    }
    Class::Blocking { first_blocked_s }
}

/// The layouts of a scenario by name (fixed and generated), the families they belong to, and
/// the class of every generated one.
#[derive(Clone, Debug, Default)]
pub struct Layouts {
    /// Every layout's obstacles.
    pub obstacles: BTreeMap<String, Vec<Obstacle>>,
    /// Every layout's spec (fixed as written, generated as drawn).
    pub specs: BTreeMap<String, LayoutSpec>,
    /// Family name -> member names, in order.
    pub families: BTreeMap<String, Vec<String>>,
    /// Class of every family member.
    pub classes: BTreeMap<String, Class>,
}

impl Layouts {
    /// The family `layout` belongs to, if it is generated.
    pub fn family_of<'a>(&self, layout: &'a str) -> Option<&'a str> {
        layout.split_once('#').map(|(f, _)| f).filter(|f| self.families.contains_key(*f))
    }
}

/// Builds every layout of a scenario file: fixed ones first (shift families need them), then
/// the families, each member classified (in parallel; the result does not depend on it).
///
/// # Errors
/// Bad obstacles or family specifications, with the file, line and key.
pub fn build(
    entries: &BTreeMap<String, LayoutEntry>,
    keep: &KeepOut<'_>,
    teaching_points: usize,
    settings: &MethodSettings,
    at: &Locate<'_>,
) -> anyhow::Result<Layouts> {
    use rayon::prelude::*;
    let mut out = Layouts::default();
    let mut fixed = BTreeMap::new();
    for (name, entry) in entries {
        if let LayoutEntry::Fixed(spec) = entry {
            let built = spec
                .build()
                .map_err(|e| anyhow!("{}: layout {name:?}: {e}", at(&format!("layouts.{name}"), "")))?;
            out.obstacles.insert(name.clone(), built);
            out.specs.insert(name.clone(), spec.clone());
            fixed.insert(name.clone(), spec.clone());
        }
    }
    for (name, entry) in entries {
        if name.contains('#') {
            bail!(
                "{}: layout names may not contain '#' (generated layouts are named NAME#k)",
                at("layouts", name)
            );
        }
        let members = match entry {
            LayoutEntry::Fixed(_) => continue,
            LayoutEntry::Random(family) => {
                let section = format!("layouts.{name}.random");
                let locate = |key: &str| at(&section, key);
                family.validate(&locate)?;
                family.generate(name, keep, &locate)?
            }
            LayoutEntry::Shift(family) => {
                let section = format!("layouts.{name}.shift");
                let locate = |key: &str| at(&section, key);
                family.generate(name, &fixed, &locate)?
            }
        };
        let classes: Vec<Class> = members
            .par_iter()
            .map(|m| {
                let task =
                    Task { model: keep.model, path: keep.circle, obstacles: &m.obstacles, teaching_points };
                classify(&task, settings)
            })
            .collect();
        out.families.insert(name.clone(), members.iter().map(|m| m.name.clone()).collect());
        for (m, class) in members.into_iter().zip(classes) {
            out.classes.insert(m.name.clone(), class);
            out.specs.insert(m.name.clone(), m.spec);
            out.obstacles.insert(m.name, m.obstacles);
        }
    }
    Ok(out)
}

/// `LayoutSpec` as JSON for `harness layouts`.
pub fn spec_json(spec: &LayoutSpec) -> serde_json::Value {
    serde_json::to_value(spec).unwrap_or_default()
}
