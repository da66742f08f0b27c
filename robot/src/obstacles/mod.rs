//! Obstacles: boxes and frames (the paper's "obstacle in frame style"), as convex parts.
//!
//! The same TOML table describes an obstacle layout in an obstacle file and in a scenario's
//! `[layouts.NAME]` section (units: m, rad):
//!
//! ```toml
//! [[boxes]]
//! name = "pillar"
//! centre_m = [0.5, 0.0, 0.4]
//! size_m = [0.1, 0.1, 0.8]        # full edge lengths along the box's x, y, z
//! rpy_rad = [0.0, 0.0, 0.3]       # optional, URDF convention (default 0, 0, 0)
//!
//! [[frames]]
//! name = "window"
//! centre_m = [0.45, 0.0, 0.6]
//! rpy_rad = [0.0, 1.5708, 0.0]    # optional; the window lies in the frame's local x-y plane
//! outer_width_m = 0.6             # along local x
//! outer_height_m = 0.5            # along local y
//! bar_thickness_m = 0.05          # width of each of the four bars, in the window plane
//! depth_m = 0.05                  # along local z (the window's normal)
//!
//! [[meshes]]
//! name = "fixture"
//! file = "meshes/fixture.stl"     # STL or OBJ, relative to the scenario (or obstacle) file
//! centre_m = [0.5, 0.2, 0.3]      # where the mesh's own origin goes
//! rpy_rad = [0.0, 0.0, 0.0]       # optional
//! scale = [0.001, 0.001, 0.001]   # optional (a mesh in mm), default 1
//! ```
//!
//! A part is what the verdict and the physics measure ([`Part::shape`]: the box itself, or a
//! mesh's convex hull or one of its convex pieces) and what the methods avoid ([`Part::parry`]
//! and the bevel planes: the box, for a mesh piece the box that holds it in the mesh's frame).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};

mod mesh;

pub use mesh::MeshSpec;

/// A box obstacle as written in a layout table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Name used in reports.
    pub name: String,
    /// Centre in the robot base frame [m].
    pub centre_m: [f64; 3],
    /// Full edge lengths along the box's own x, y, z [m].
    pub size_m: [f64; 3],
    /// Orientation, roll-pitch-yaw as in URDF [rad] (default 0).
    #[serde(default)]
    pub rpy_rad: [f64; 3],
}

/// A frame obstacle (four bars around a rectangular window) as written in a layout table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Name used in reports.
    pub name: String,
    /// Centre of the window in the robot base frame [m].
    pub centre_m: [f64; 3],
    /// Orientation, roll-pitch-yaw as in URDF [rad] (default 0); the window lies in the
    /// frame's local x-y plane.
    #[serde(default)]
    pub rpy_rad: [f64; 3],
    /// Outer width along local x [m].
    pub outer_width_m: f64,
    /// Outer height along local y [m].
    pub outer_height_m: f64,
    /// Width of each bar in the window plane [m].
    pub bar_thickness_m: f64,
    /// Extent along local z [m].
    pub depth_m: f64,
}

/// A named obstacle layout: what a layout table holds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutSpec {
    /// Box obstacles.
    #[serde(default)]
    pub boxes: Vec<BoxSpec>,
    /// Frame obstacles.
    #[serde(default)]
    pub frames: Vec<FrameSpec>,
    /// Obstacles from mesh files.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshSpec>,
}

/// One convex part of an obstacle: an oriented box, or a convex piece of a mesh with the
/// oriented box that holds it.
#[derive(Clone, Debug)]
pub struct Part {
    /// `obstacle` for a box, `obstacle/top` etc. for a frame's bars.
    pub name: String,
    /// Centre in the base frame [m].
    pub centre: Vector3<f64>,
    /// Orientation: columns are the box axes in the base frame.
    pub rotation: Matrix3<f64>,
    /// Half edge lengths [m].
    pub half_extents: Vector3<f64>,
    /// Tangent planes of the box in the 26 face, edge and corner directions: unit normal in
    /// the base frame and offset `n . x <= offset` of the box itself (grow by adding h).
    bevel: [(Vector3<f64>, f64); 26],
    /// The part's true shape and its pose in the base frame: the box, or the mesh piece.
    shape: SharedShape,
    shape_pose: parry3d_f64::math::Pose,
    /// Whether the part is a mesh piece (its box then only holds it).
    from_mesh: bool,
    /// Bit `k` set: the chain's body `k` is never checked against this part (a link of the
    /// robot's own body that the allowed-collision matrix lets every link of body `k` touch,
    /// [`crate::geometry::RobotGeometry::body_obstacles`]); 0 for a layout's obstacle.
    skip_bodies: u8,
}

impl PartialEq for Part {
    /// Equal boxes; for mesh pieces, the same points at the same pose too.
    fn eq(&self, other: &Self) -> bool {
        let points = |p: &Self| p.shape.as_convex_polyhedron().map(|c| c.points().to_vec());
        self.name == other.name
            && self.centre == other.centre
            && self.rotation == other.rotation
            && self.half_extents == other.half_extents
            && self.from_mesh == other.from_mesh
            && self.skip_bodies == other.skip_bodies
            && (!self.from_mesh || (self.shape_pose == other.shape_pose && points(self) == points(other)))
    }
}

/// The 26 unit directions of a cube's faces, edges and corners.
pub const BEVEL_DIRECTIONS: [[f64; 3]; 26] = {
    const A: f64 = std::f64::consts::FRAC_1_SQRT_2;
    const B: f64 = 0.577_350_269_189_625_8; // 1 / sqrt(3)
    let mut out = [[0.0; 3]; 26];
    let mut k = 0;
    let mut x = -1i32;
    while x <= 1 {
        let mut y = -1i32;
        while y <= 1 {
            let mut z = -1i32;
            while z <= 1 {
                let n = x.abs() + y.abs() + z.abs();
                if n > 0 {
                    let s = match n {
                        1 => 1.0,
                        2 => A,
                        _ => B,
                    };
                    out[k] = [x as f64 * s, y as f64 * s, z as f64 * s];
                    k += 1;
                }
                z += 1;
            }
            y += 1;
        }
        x += 1;
    }
    out
};

impl Part {
    /// A box part; precomputes its bevel planes.
    pub fn new(
        name: String,
        centre: Vector3<f64>,
        rotation: Matrix3<f64>,
        half_extents: Vector3<f64>,
    ) -> Self {
        let bevel = BEVEL_DIRECTIONS.map(|m| {
            let m = Vector3::from(m);
            let n = rotation * m;
            (n, n.dot(&centre) + m.abs().dot(&half_extents))
        });
        let h = half_extents;
        let shape = SharedShape::cuboid(h.x, h.y, h.z);
        let shape_pose = pose_of(&centre, &rotation);
        Self {
            name,
            centre,
            rotation,
            half_extents,
            bevel,
            shape,
            shape_pose,
            from_mesh: false,
            skip_bodies: 0,
        }
    }

    /// A convex piece `shape` at `pose` (base frame): a mesh obstacle's piece, or a shape of
    /// the robot's own body. The methods see the box that holds it along the axes of `frame`
    /// (columns: the axes in the base frame) for their exact 3D queries, and its tangent planes
    /// in the 26 directions of that box's faces, edges and corners (a 26-DOP of the piece,
    /// which holds it and is far tighter than the box around a slanted or rounded piece) for
    /// the in-plane sections and the cheap bounds.
    ///
    /// # Errors
    /// A shape without a support function (a mesh or a compound: split it into its convex
    /// pieces first), or non-finite extents, named by `name`.
    pub fn convex_piece(
        name: String,
        shape: SharedShape,
        pose: parry3d_f64::math::Pose,
        frame: Matrix3<f64>,
    ) -> Result<Self, String> {
        let support = shape
            .as_support_map()
            .ok_or_else(|| format!("{name}: a convex piece must be convex (a primitive or a hull)"))?;
        let (rotation, at) = (pose.rotation, pose.translation);
        // The piece's support point in the base-frame direction `n`: its height along `n`.
        let height = |n: &Vector3<f64>| {
            let local = rotation.inverse() * parry3d_f64::math::Vector::new(n.x, n.y, n.z);
            let p = rotation * support.local_support_point(local) + at;
            n.dot(&Vector3::new(p.x, p.y, p.z))
        };
        let mut low = Vector3::zeros();
        let mut high = Vector3::zeros();
        for i in 0..3 {
            let axis = frame.column(i).into_owned();
            high[i] = height(&axis);
            low[i] = -height(&-axis);
        }
        let half_extents = (high - low) * 0.5;
        let centre = frame * ((high + low) * 0.5);
        if !(half_extents.iter().chain(centre.iter()).all(|v| v.is_finite())) {
            return Err(format!("{name}: the piece's extents are not finite"));
        }
        let bevel = BEVEL_DIRECTIONS.map(|m| {
            let n = frame * Vector3::from(m);
            (n, height(&n))
        });
        Ok(Self {
            name,
            centre,
            rotation: frame,
            half_extents,
            bevel,
            shape,
            shape_pose: pose,
            from_mesh: true,
            skip_bodies: 0,
        })
    }

    /// The part with the chain's bodies in `mask` (bit `k`: body `k`) never checked against
    /// it (what the robot's allowed-collision matrix lets touch a link of its body).
    pub fn skipping_bodies(self, mask: u8) -> Self {
        Self { skip_bodies: mask, ..self }
    }

    /// Whether the chain's body `body` is checked against this part (every body is, but those
    /// the allowed-collision matrix lets touch a link of the robot's own body).
    pub fn checks_body(&self, body: usize) -> bool {
        body >= 8 || self.skip_bodies & (1u8 << body) == 0
    }

    /// The part's true shape and its pose in the base frame, for the verdict and the physics:
    /// the box, or the mesh piece it holds.
    pub fn shape(&self) -> (&parry3d_f64::math::Pose, &SharedShape) {
        (&self.shape_pose, &self.shape)
    }

    /// Whether the part is a piece of a mesh obstacle (the box only holds it).
    pub fn is_mesh_piece(&self) -> bool {
        self.from_mesh
    }

    /// The tangent planes of the box in 26 directions (see [`BEVEL_DIRECTIONS`]).
    pub fn bevel_planes(&self) -> &[(Vector3<f64>, f64); 26] {
        &self.bevel
    }

    /// Radius of the sphere around the centre that contains the box [m].
    pub fn circumradius(&self) -> f64 {
        self.half_extents.norm()
    }

    /// A lower bound on the distance between the segment `a`-`b` (grown by `radius`) and the
    /// box [m]: the segment's distance to the box centre minus the box's half diagonal and the
    /// radius. A cheap test that lets exact queries be skipped for far parts.
    pub fn distance_lower_bound(&self, a: &Vector3<f64>, b: &Vector3<f64>, radius: f64) -> f64 {
        let ab = b - a;
        let len2 = ab.norm_squared();
        let s = if len2 > 0.0 { ((self.centre - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (a + ab * s - self.centre).norm() - self.half_extents.norm() - radius
    }

    /// A tighter lower bound on the same distance [m]: the larger of
    /// [`Part::distance_lower_bound`] and the segment's separation from the box along the 26
    /// bevel-plane normals (a segment lies on the far side of a tangent plane when both its
    /// ends do, so the nearer end's height above the plane bounds the distance). Long thin
    /// parts, such as a frame's bars, are bounded far better than by their circumsphere.
    pub fn separation_lower_bound(&self, a: &Vector3<f64>, b: &Vector3<f64>, radius: f64) -> f64 {
        let planes = self.bevel_heights(a, b).fold(f64::NEG_INFINITY, f64::max);
        (planes - radius).max(self.distance_lower_bound(a, b, radius))
    }

    /// The segment's height above each bevel plane (its nearer end's).
    fn bevel_heights<'a>(
        &'a self,
        a: &'a Vector3<f64>,
        b: &'a Vector3<f64>,
    ) -> impl Iterator<Item = f64> + 'a {
        self.bevel.iter().map(|(n, offset)| n.dot(a).min(n.dot(b)) - offset)
    }

    /// Whether [`Part::separation_lower_bound`] exceeds `d` (or reaches it, with `inclusive`),
    /// decided as cheaply as it can be: the circumsphere's bound first, then the bevel planes
    /// until one decides. The same answer as comparing the bound (a maximum exceeds `d` when
    /// one of its terms does, and subtracting the radius keeps the order), at a fraction of the
    /// cost where most parts are far (the feasibility map asks it for every cell, link and
    /// part: a third of a whole physics run's time).
    pub fn separated_beyond(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        radius: f64,
        d: f64,
        inclusive: bool,
    ) -> bool {
        let beyond = |v: f64| if inclusive { v >= d } else { v > d };
        beyond(self.distance_lower_bound(a, b, radius))
            || self.bevel_heights(a, b).any(|h| beyond(h - radius))
    }

    /// The box as a parry shape and its pose, for the methods' exact 3D queries (for a mesh
    /// piece, the box that holds it; [`Part::shape`] is the piece).
    pub fn parry(&self) -> (parry3d_f64::math::Pose, parry3d_f64::shape::Cuboid) {
        let h = self.half_extents;
        (
            pose_of(&self.centre, &self.rotation),
            parry3d_f64::shape::Cuboid::new(parry3d_f64::math::Vector::new(h.x, h.y, h.z)),
        )
    }
}

/// A centre and rotation as parry's pose.
pub(crate) fn pose_of(centre: &Vector3<f64>, rotation: &Matrix3<f64>) -> parry3d_f64::math::Pose {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rotation));
    parry3d_f64::math::Pose::from_parts(
        parry3d_f64::math::Vector::new(centre.x, centre.y, centre.z),
        parry3d_f64::math::Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// An obstacle: a name and its convex parts.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Name from the layout table (a body link's: the URDF link's).
    pub name: String,
    /// Convex parts (one for a box, four bars for a frame).
    pub parts: Vec<Part>,
    /// Whether it is a link of the robot's own body (its base, torso, head, other arm: the
    /// links off the arm's chain, at their fixed pose), which the methods avoid like a
    /// layout's obstacle and the verdict checks as the robot's
    /// ([`crate::geometry::RobotGeometry::body_obstacles`]).
    pub body_link: bool,
}

impl Obstacle {
    /// How messages name it: `obstacle 'frame'`, or `body link 'base_link'`.
    pub fn described(&self) -> String {
        describe(&self.name, self.body_link)
    }
}

/// `obstacle 'NAME'`, or `body link 'NAME'` for a link of the robot's own body.
pub fn describe(name: &str, body_link: bool) -> String {
    if body_link { format!("body link '{name}'") } else { format!("obstacle '{name}'") }
}

pub(crate) fn rotation(rpy: [f64; 3]) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix()
}

/// The largest number an obstacle's place, size or angles may hold [m, rad]: a work cell is
/// not a kilometre across; a larger value is a typo or a unit error (it was called "overlaps
/// the robot's base column").
pub const OBSTACLE_EXTENT: f64 = 1000.0;

fn positive(name: &str, key: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 && v <= OBSTACLE_EXTENT {
        Ok(())
    } else {
        Err(format!(
            "obstacle {name:?}: `{key}` must be a positive length [m] up to {OBSTACLE_EXTENT}, got {v}"
        ))
    }
}

pub(crate) fn finite(name: &str, key: &str, v: &[f64]) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite() && x.abs() <= OBSTACLE_EXTENT) {
        Ok(())
    } else {
        Err(format!("obstacle {name:?}: `{key}` must be finite and within +-{OBSTACLE_EXTENT}, got {v:?}"))
    }
}

impl BoxSpec {
    /// The obstacle.
    ///
    /// # Errors
    /// A message naming the obstacle and key for non-positive sizes or non-finite values.
    pub fn build(&self) -> Result<Obstacle, String> {
        finite(&self.name, "centre_m", &self.centre_m)?;
        finite(&self.name, "rpy_rad", &self.rpy_rad)?;
        for v in self.size_m {
            positive(&self.name, "size_m", v)?;
        }
        Ok(Obstacle {
            name: self.name.clone(),
            body_link: false,
            parts: vec![Part::new(
                self.name.clone(),
                Vector3::from(self.centre_m),
                rotation(self.rpy_rad),
                Vector3::from(self.size_m) * 0.5,
            )],
        })
    }
}

impl FrameSpec {
    /// The obstacle: bars `top`, `bottom` (along local x) and `left`, `right` (along local y).
    ///
    /// # Errors
    /// A message naming the obstacle and key for non-positive sizes, or bars too thick for
    /// the outer size.
    pub fn build(&self) -> Result<Obstacle, String> {
        let n = &self.name;
        finite(n, "centre_m", &self.centre_m)?;
        finite(n, "rpy_rad", &self.rpy_rad)?;
        positive(n, "outer_width_m", self.outer_width_m)?;
        positive(n, "outer_height_m", self.outer_height_m)?;
        positive(n, "bar_thickness_m", self.bar_thickness_m)?;
        positive(n, "depth_m", self.depth_m)?;
        let (w, h, t, d) = (self.outer_width_m, self.outer_height_m, self.bar_thickness_m, self.depth_m);
        if 2.0 * t >= w.min(h) {
            return Err(format!(
                "obstacle {n:?}: `bar_thickness_m` = {t} leaves no window in a {w} x {h} m frame"
            ));
        }
        let r = rotation(self.rpy_rad);
        let c = Vector3::from(self.centre_m);
        let bar = |suffix: &str, offset: Vector3<f64>, half: Vector3<f64>| {
            Part::new(format!("{n}/{suffix}"), c + r * offset, r, half)
        };
        Ok(Obstacle {
            name: n.clone(),
            body_link: false,
            parts: vec![
                bar("top", Vector3::new(0.0, 0.5 * (h - t), 0.0), Vector3::new(0.5 * w, 0.5 * t, 0.5 * d)),
                bar(
                    "bottom",
                    Vector3::new(0.0, -0.5 * (h - t), 0.0),
                    Vector3::new(0.5 * w, 0.5 * t, 0.5 * d),
                ),
                bar(
                    "left",
                    Vector3::new(-0.5 * (w - t), 0.0, 0.0),
                    Vector3::new(0.5 * t, 0.5 * h - t, 0.5 * d),
                ),
                bar(
                    "right",
                    Vector3::new(0.5 * (w - t), 0.0, 0.0),
                    Vector3::new(0.5 * t, 0.5 * h - t, 0.5 * d),
                ),
            ],
        })
    }
}

/// The most obstacles one layout may hold (boxes, frames and meshes together).
pub const MAX_OBSTACLES: usize = 10_000;

impl LayoutSpec {
    /// Every obstacle of the layout, boxes first, then frames, then meshes.
    ///
    /// # Errors
    /// The first invalid obstacle's message; duplicate names and more than
    /// [`MAX_OBSTACLES`] obstacles are refused too.
    pub fn build(&self) -> Result<Vec<Obstacle>, String> {
        let count = self.boxes.len() + self.frames.len() + self.meshes.len();
        if count > MAX_OBSTACLES {
            return Err(format!(
                "{count} obstacles, more than a layout may hold ({MAX_OBSTACLES}: every run checks every one of them at every step)"
            ));
        }
        let mut out: Vec<Obstacle> = Vec::new();
        let mut names = std::collections::HashSet::new();
        let built = self
            .boxes
            .iter()
            .map(BoxSpec::build)
            .chain(self.frames.iter().map(FrameSpec::build))
            .chain(self.meshes.iter().map(MeshSpec::build));
        for o in built {
            let o = o?;
            if !names.insert(o.name.clone()) {
                return Err(format!("obstacle name {:?} is used twice", o.name));
            }
            out.push(o);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_layout_of_more_than_the_cap_is_refused_with_it() {
        let one = BoxSpec {
            name: String::new(),
            centre_m: [0.5, 0.0, 0.3],
            size_m: [0.01, 0.01, 0.01],
            rpy_rad: [0.0; 3],
        };
        let many = |n: usize| LayoutSpec {
            boxes: (0..n).map(|k| BoxSpec { name: format!("b{k}"), ..one.clone() }).collect(),
            ..LayoutSpec::default()
        };
        assert_eq!(many(MAX_OBSTACLES).build().unwrap().len(), MAX_OBSTACLES);
        let e = many(MAX_OBSTACLES + 1).build().unwrap_err();
        assert!(e.contains("10001 obstacles") && e.contains("10000"), "{e}");
    }

    fn frame() -> FrameSpec {
        FrameSpec {
            name: "w".into(),
            centre_m: [0.5, 0.0, 0.5],
            rpy_rad: [0.0, 0.0, 0.0],
            outer_width_m: 0.6,
            outer_height_m: 0.4,
            bar_thickness_m: 0.05,
            depth_m: 0.1,
        }
    }

    #[test]
    fn frame_bars_tile_the_outline_without_overlap() {
        let o = frame().build().unwrap();
        assert_eq!(o.parts.len(), 4);
        let volume: f64 = o.parts.iter().map(|p| 8.0 * p.half_extents.product()).sum();
        let expected = (0.6 * 0.4 - 0.5 * 0.3) * 0.1;
        assert!((volume - expected).abs() < 1e-12, "{volume} vs {expected}");
        // The window centre is free: farther than the bar thickness from every bar.
        for p in &o.parts {
            let local = p.rotation.transpose() * (Vector3::new(0.5, 0.0, 0.5) - p.centre);
            let outside = (0..3).any(|i| local[i].abs() > p.half_extents[i] + 0.1);
            assert!(outside, "{}", p.name);
        }
    }

    #[test]
    fn bad_sizes_name_the_obstacle_and_key() {
        let mut f = frame();
        f.bar_thickness_m = 0.3;
        let err = f.build().unwrap_err();
        assert!(err.contains("\"w\"") && err.contains("bar_thickness_m"), "{err}");
        let b = BoxSpec { name: "b".into(), centre_m: [0.0; 3], size_m: [0.1, -0.1, 0.1], rpy_rad: [0.0; 3] };
        assert!(b.build().unwrap_err().contains("size_m"));
        let layout: LayoutSpec =
            toml::from_str("[[boxes]]\nname='a'\ncentre_m=[0,0,0]\nsize_m=[1,1,1]\ncolour='red'\n")
                .map_err(|e| e.to_string())
                .unwrap_or_default();
        assert!(layout.boxes.is_empty(), "unknown keys are refused");
    }
}
