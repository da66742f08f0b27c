//! `[layouts.NAME.random]`: `count` layouts from one seeded stream (PCG-64), each with the
//! boxes and frames its tables ask for, every obstacle drawn uniformly from its ranges and
//! redrawn while it breaks the keep-out rules of `super::family`. Generated layouts are named
//! `NAME#0`, `NAME#1`, ...

use anyhow::bail;
use nalgebra::{Rotation3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use robot::obstacles::{BoxSpec, FrameSpec, LayoutSpec, Obstacle};
use serde::Deserialize;

use super::family::{Generated, KeepOut, MAX_DRAWS};

/// What the centre ranges are measured from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RelativeTo {
    /// The robot base frame (default).
    #[default]
    Base,
    /// The target circle's centre (base-frame axes); on another path (`"path"` says the
    /// same) the middle of its bounding box.
    #[serde(alias = "path")]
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

/// Most members a generated family may have (each is built and classified on its own
/// feasibility map at load: a hundred thousand would take hours before the first run).
pub const MAX_MEMBERS: usize = 10_000;

/// Most obstacles of one kind a generated layout may draw.
pub const MAX_OBSTACLES_PER_LAYOUT: usize = 100;

impl RandomFamily {
    /// Checks counts and ranges; `at(key)` locates a key of the family for messages.
    ///
    /// # Errors
    /// Count 0, an empty family, min above max, non-positive sizes.
    pub fn validate(&self, at: &dyn Fn(&str) -> String) -> anyhow::Result<()> {
        if self.count == 0 {
            bail!("{}: must be at least 1", at("count"));
        }
        if self.count > MAX_MEMBERS {
            bail!(
                "{}: {} layouts is more than a family may hold ({MAX_MEMBERS}: each is classified on its own map before anything runs); split the study into files",
                at("count"),
                self.count
            );
        }
        if self.boxes.is_empty() && self.frames.is_empty() {
            bail!(
                "{}: the family draws no obstacles (give [[...random.boxes]] or [[...random.frames]])",
                at("count")
            );
        }
        for b in &self.boxes {
            if b.count == 0 || b.count > MAX_OBSTACLES_PER_LAYOUT {
                bail!(
                    "{}: boxes per layout must be between 1 and {MAX_OBSTACLES_PER_LAYOUT}, got {}",
                    at("boxes.count"),
                    b.count
                );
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
            if f.count == 0 || f.count > MAX_OBSTACLES_PER_LAYOUT {
                bail!(
                    "{}: frames per layout must be between 1 and {MAX_OBSTACLES_PER_LAYOUT}, got {}",
                    at("frames.count"),
                    f.count
                );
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
            RelativeTo::Circle => keep.circle.centre(),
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
