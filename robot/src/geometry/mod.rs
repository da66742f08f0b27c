//! The robot as its URDF describes it: every link's `<collision>` shapes, placed on the arm's
//! chain or in the base frame, the pairs of links allowed to touch, and the distances between
//! them and the obstacles. The verdict of a run (contacts, clearance, self-contacts) comes
//! from here, not from the methods' capsule model (DESIGN 4.4).
//!
//! Shapes: boxes, cylinders, spheres and capsules as parry's primitives (exact), meshes (STL,
//! OBJ, Collada) as parry convex hulls of their vertices. A hull covers a concave mesh's
//! hollows (the fork of a clevis, a base's hollow): where it reaches more than
//! [`DECOMPOSE_EXCESS_M`] beyond a closed mesh, the mesh is decomposed into convex parts instead
//! (parry's VHACD). How much the shape adds over its mesh (volume, and the largest gap) is kept
//! ([`Shape::source`]) and shown by `harness robot`. The convex shapes are what the physics
//! collides and what the checks bound with; a pair that comes within
//! [`exact::REFINE_BELOW_M`] is measured on the meshes themselves, so that a contact is one of
//! the robot's meshes. Coal (Pinocchio's collision library) is the reference:
//! `scripts/geometry_check.py` compares every distance at random configurations with coal's
//! (between the same hulls, and between the meshes for near pairs).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parry3d_f64::shape::SharedShape;

use crate::chain::Chain;
use crate::chain::Pose;
use crate::error::{Error, Result};

pub mod allowed;
pub mod body;
pub mod collada;
pub mod decomposition;
pub mod exact;
pub mod meshes;
pub mod placement;
pub mod proximity;
pub mod query;
pub mod shells;
pub mod srdf;
pub mod triangles;

pub use allowed::{AcmSource, AllowedPairs, AllowedReason};
pub use placement::Anchor;

/// Where a shape came from.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeSource {
    /// A URDF primitive (`box`, `cylinder`, `sphere`, `capsule`).
    Primitive(&'static str),
    /// A mesh file: its convex hull, or (when the hull reaches more than
    /// [`DECOMPOSE_EXCESS_M`] beyond a closed mesh) a convex decomposition of it (VHACD, parts
    /// hulls of the mesh's own vertices).
    Mesh {
        /// The file as the URDF names it.
        filename: String,
        /// The file it was found at.
        path: PathBuf,
        /// Vertices of the mesh.
        vertices: usize,
        /// Vertices of the hull.
        hull_vertices: usize,
        /// The mesh's enclosed volume [m^3] (`None` for an open or flat mesh).
        mesh_volume_m3: Option<f64>,
        /// The hull's volume [m^3].
        hull_volume_m3: f64,
        /// Convex parts of the shape the checks use: 1 for the hull, more for a decomposition.
        parts: usize,
        /// The volume of the shape the checks use [m^3] (the hull's, or the parts' sum).
        shape_volume_m3: f64,
        /// The largest distance from the surface of the shape the checks use to the mesh [m]
        /// (`exact::excess_m`): how much larger than the mesh the convex checks see it (the
        /// verdict measures near pairs on the mesh itself).
        excess_m: f64,
    },
}

/// One collision shape of a link.
#[derive(Clone, Debug)]
pub struct Shape {
    /// The shape in its own frame.
    pub shape: SharedShape,
    /// Its frame in the link frame (the `<collision>` origin; a cylinder's or capsule's z
    /// axis turned onto parry's y).
    pub link_from_shape: Pose,
    /// Centre of a sphere that holds the shape, in the link frame [m].
    pub bound_centre: nalgebra::Vector3<f64>,
    /// Its radius [m].
    pub bound_radius_m: f64,
    /// What it was made from.
    pub source: ShapeSource,
    /// The mesh itself, for a mesh (in the shape's frame), which the verdict measures near
    /// pairs on (`exact`).
    pub mesh: Option<Arc<parry3d_f64::shape::TriMesh>>,
}

/// A link with collision shapes.
#[derive(Clone, Debug)]
pub struct Link {
    /// The URDF link name.
    pub name: String,
    /// What it is fixed to.
    pub anchor: Anchor,
    /// The link frame in the anchor's frame.
    pub anchor_from_link: Pose,
    /// Its shapes.
    pub shapes: Vec<Shape>,
    /// Centre of a sphere that holds every shape, in the link frame [m].
    pub bound_centre: nalgebra::Vector3<f64>,
    /// Its radius [m].
    pub bound_radius_m: f64,
}

impl Link {
    /// Whether the link moves with the arm.
    pub fn moves(&self) -> bool {
        matches!(self.anchor, Anchor::Body(_))
    }
}

/// How to load a robot's geometry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GeometryOptions {
    /// Folders that hold package folders, for `package://` (`[robot] package_paths`);
    /// `ROS_PACKAGE_PATH` is searched after them.
    pub package_paths: Vec<PathBuf>,
    /// An SRDF whose `<disable_collisions>` are the allowed pairs.
    pub srdf: Option<PathBuf>,
    /// The robot's settings file (its `[collision]` table): default beside the URDF.
    pub settings_file: Option<PathBuf>,
}

/// The robot's collision geometry.
#[derive(Clone, Debug)]
pub struct RobotGeometry {
    /// Links with shapes, in URDF order.
    pub links: Vec<Link>,
    /// The pairs allowed to touch (never checked).
    pub allowed: AllowedPairs,
    /// Where they came from.
    pub acm: AcmSource,
    /// The joints off the chain and the values they are placed at.
    pub off_chain_joints: Vec<(String, f64)>,
    /// What the load says (where the allowed pairs came from, hulls that add much volume).
    pub notes: Vec<String>,
    /// Indices into `links` of the pairs checked: moving-moving (self) and moving-fixed.
    pub(crate) self_pairs: Vec<(usize, usize)>,
    pub(crate) body_pairs: Vec<(usize, usize)>,
}

/// A closed mesh whose hull reaches farther than this beyond it ([`exact::excess_m`]: a
/// concave link's fork, a base's hollow) is decomposed into convex parts [m]; the notes say
/// what the shape the checks use adds.
pub const DECOMPOSE_EXCESS_M: f64 = 0.005;

/// The voxel resolution of the decompositions (parry's VHACD; its default, 64, takes three
/// times as long for parts a few per cent tighter on the meshes tried).
pub const DECOMPOSITION_RESOLUTION: u32 = 64;

impl RobotGeometry {
    /// The pairs of moving links checked against each other (indices into [`Self::links`]).
    pub fn self_pair_indices(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    /// Loads the collision geometry of the URDF at `urdf` around `chain` (read from it).
    ///
    /// # Errors
    /// An unreadable URDF or settings file, a mesh that cannot be found or read, a shape
    /// that is not a solid, an SRDF or `[collision]` table that names unknown links.
    pub fn load(urdf: &Path, chain: &Chain, options: &GeometryOptions) -> Result<Self> {
        let (robot, _) = crate::urdf::read_urdf(urdf)?;
        let settings_path =
            options.settings_file.clone().unwrap_or_else(|| crate::settings::settings_path_for(urdf));
        let settings = if settings_path.exists() {
            crate::settings::read_settings(&settings_path)?
        } else {
            crate::settings::RobotSettings::default()
        };
        let placement = placement::place(&robot, chain, &settings.collision.joints)?;
        let mut package_paths = options.package_paths.clone();
        let settings_dir = settings_path.parent().unwrap_or(Path::new("."));
        package_paths.extend(settings.collision.package_paths.iter().map(|p| settings_dir.join(p)));
        let search = meshes::MeshSearch::new(urdf, &package_paths);
        let mut cache: HashMap<(PathBuf, [u64; 3]), MeshShape> = HashMap::new();
        let mut links = Vec::new();
        let mut notes = Vec::new();
        // Every shape that cannot be used is named, not only the first: a package whose
        // meshes are missing or in a format not read fails once, with all of them.
        let mut unusable = Vec::new();
        for link in &robot.links {
            let mut shapes = Vec::new();
            for c in &link.collision {
                match shape_of(&link.name, c, &search, &mut cache) {
                    Ok(s) => shapes.push(s),
                    Err(Error::InvalidInput { what }) => unusable.push(what),
                    Err(e) => unusable.push(e.to_string()),
                }
            }
            if shapes.is_empty() {
                continue;
            }
            let (anchor, anchor_from_link) = placement.links[&link.name];
            let centre =
                shapes.iter().map(|s| s.bound_centre).sum::<nalgebra::Vector3<f64>>() / shapes.len() as f64;
            let radius = shapes
                .iter()
                .map(|s| (s.bound_centre - centre).norm() + s.bound_radius_m)
                .fold(0.0, f64::max);
            links.push(Link {
                name: link.name.clone(),
                anchor,
                anchor_from_link,
                shapes,
                bound_centre: centre,
                bound_radius_m: radius,
            });
        }
        match unusable.len() {
            0 => {}
            1 => return Err(Error::InvalidInput { what: unusable.remove(0) }),
            n => {
                return Err(Error::InvalidInput {
                    what: format!("{n} collision shapes cannot be used: {}", unusable.join("; ")),
                });
            }
        }
        notes.extend(hull_notes(&links));
        let mut geometry = Self {
            links,
            allowed: AllowedPairs::default(),
            acm: AcmSource::Unset,
            off_chain_joints: placement.off_chain,
            notes,
            self_pairs: Vec::new(),
            body_pairs: Vec::new(),
        };
        let (allowed, note, acm) =
            allowed::resolve(&robot, (urdf, chain), &geometry, &settings, options.srdf.as_deref())?;
        geometry.notes.push(note);
        geometry.acm = acm;
        geometry.set_allowed(allowed);
        Ok(geometry)
    }

    /// Sets the allowed pairs and, from them, the pairs that are checked.
    pub fn set_allowed(&mut self, allowed: AllowedPairs) {
        self.allowed = allowed;
        let (mut own, mut body) = (Vec::new(), Vec::new());
        for a in 0..self.links.len() {
            for b in a + 1..self.links.len() {
                let (la, lb) = (&self.links[a], &self.links[b]);
                if self.allowed.contains(&la.name, &lb.name) || !(la.moves() || lb.moves()) {
                    continue;
                }
                match (la.moves(), lb.moves()) {
                    (true, true) => own.push((a, b)),
                    (true, false) => body.push((a, b)),
                    _ => body.push((b, a)),
                }
            }
        }
        (self.self_pairs, self.body_pairs) = (own, body);
    }

    /// The link named `name`.
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The pairs of moving links checked against each other (names), in link order.
    pub fn self_pairs(&self) -> impl Iterator<Item = (&str, &str)> {
        self.self_pairs.iter().map(|&(a, b)| (self.links[a].name.as_str(), self.links[b].name.as_str()))
    }

    /// The (moving link, fixed link) pairs checked (names), in link order.
    pub fn body_pairs(&self) -> impl Iterator<Item = (&str, &str)> {
        self.body_pairs.iter().map(|&(a, b)| (self.links[a].name.as_str(), self.links[b].name.as_str()))
    }

    /// Every mesh file the shapes were read from, once each, in link order.
    pub fn mesh_files(&self) -> Vec<&Path> {
        let mut out: Vec<&Path> = Vec::new();
        for s in self.links.iter().flat_map(|l| &l.shapes) {
            if let ShapeSource::Mesh { path, .. } = &s.source
                && !out.contains(&path.as_path())
            {
                out.push(path);
            }
        }
        out
    }
}

/// A note per mesh whose shape adds more than a tenth of its volume, and per decomposition.
fn hull_notes(links: &[Link]) -> Vec<String> {
    let mut out = Vec::new();
    for l in links {
        for s in &l.shapes {
            let ShapeSource::Mesh {
                filename,
                mesh_volume_m3: Some(v),
                hull_volume_m3,
                parts,
                shape_volume_m3,
                ..
            } = &s.source
            else {
                continue;
            };
            let added = shape_volume_m3 / v - 1.0;
            if *parts > 1 {
                out.push(format!(
                    "link {}: {filename} is concave (its hull is {:.0}% larger): checked as {parts} convex parts, {:.0}% ({:.1} cm^3) larger than the mesh",
                    l.name,
                    100.0 * (hull_volume_m3 / v - 1.0),
                    100.0 * added,
                    (shape_volume_m3 - v) * 1e6
                ));
            } else if added > 0.1 {
                out.push(format!(
                    "link {}: the convex hull of {filename} is {:.0}% larger than the mesh ({:.1} cm^3 added): the verdict is conservative there",
                    l.name,
                    100.0 * added,
                    (shape_volume_m3 - v) * 1e6
                ));
            }
        }
    }
    out
}

/// The parry shape of one `<collision>` element.
fn shape_of(
    link: &str,
    c: &urdf_rs::Collision,
    search: &meshes::MeshSearch,
    cache: &mut HashMap<(PathBuf, [u64; 3]), MeshShape>,
) -> Result<Shape> {
    use urdf_rs::Geometry as G;
    let bad = |why: String| Error::InvalidInput { what: format!("link {link}: collision {why}") };
    // parry's cylinders and capsules run along y, the URDF's along z.
    let z_to_y = Pose::from_parts(
        nalgebra::Translation3::identity(),
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    let positive = |what: &str, v: f64| {
        if v > 0.0 && v.is_finite() { Ok(v) } else { Err(bad(format!("{what} must be positive, got {v}"))) }
    };
    let origin = crate::urdf::pose_from_urdf(&c.origin);
    let (shape, turn, source, mesh) = match &c.geometry {
        G::Box { size } => {
            let [x, y, z] = size.0;
            let h = [positive("box size", x)?, positive("box size", y)?, positive("box size", z)?];
            (
                SharedShape::cuboid(h[0] / 2.0, h[1] / 2.0, h[2] / 2.0),
                Pose::identity(),
                ShapeSource::Primitive("box"),
                None,
            )
        }
        G::Cylinder { radius, length } => (
            SharedShape::cylinder(
                positive("cylinder length", *length)? / 2.0,
                positive("cylinder radius", *radius)?,
            ),
            z_to_y,
            ShapeSource::Primitive("cylinder"),
            None,
        ),
        G::Capsule { radius, length } => (
            SharedShape::capsule_y(
                positive("capsule length", *length)? / 2.0,
                positive("capsule radius", *radius)?,
            ),
            z_to_y,
            ShapeSource::Primitive("capsule"),
            None,
        ),
        G::Sphere { radius } => (
            SharedShape::ball(positive("sphere radius", *radius)?),
            Pose::identity(),
            ShapeSource::Primitive("sphere"),
            None,
        ),
        G::Mesh { filename, scale } => {
            let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
            let path = search.resolve(link, filename)?;
            let key = (path.clone(), scale.map(f64::to_bits));
            let (shape, source, mesh) = match cache.get(&key) {
                Some(hit) => hit.clone(),
                None => {
                    let hit = hull_of(link, filename, &path, scale)?;
                    cache.insert(key, hit.clone());
                    hit
                }
            };
            (shape, Pose::identity(), source, mesh)
        }
    };
    let link_from_shape = origin * turn;
    let sphere = shape.compute_local_bounding_sphere();
    let c = sphere.center;
    Ok(Shape {
        bound_centre: (link_from_shape * nalgebra::Point3::new(c.x, c.y, c.z)).coords,
        bound_radius_m: sphere.radius,
        shape,
        link_from_shape,
        source,
        mesh,
    })
}

/// A mesh file as the checks use it: the convex shape, where it came from, the mesh.
type MeshShape = (SharedShape, ShapeSource, Option<Arc<parry3d_f64::shape::TriMesh>>);

/// The shape of the mesh at `path`: its convex hull, or a convex decomposition where the hull
/// reaches more than [`DECOMPOSE_EXCESS_M`] beyond a closed mesh.
fn hull_of(link: &str, filename: &str, path: &Path, scale: [f64; 3]) -> Result<MeshShape> {
    let mesh = meshes::read_mesh(&format!("link {link}: collision mesh"), path, scale)?;
    let solid = solid_of(&format!("link {link}: collision mesh"), path, &mesh)?;
    let source = ShapeSource::Mesh {
        filename: filename.to_owned(),
        path: path.to_owned(),
        vertices: mesh.vertices.len(),
        hull_vertices: solid.hull_vertices,
        mesh_volume_m3: solid.mesh_volume_m3,
        hull_volume_m3: solid.hull_volume_m3,
        parts: solid.parts,
        shape_volume_m3: solid.shape_volume_m3,
        excess_m: solid.excess_m,
    };
    Ok((solid.shape, source, solid.mesh))
}

/// Whether every one of `vertices` lies within [`HOLD_TOLERANCE_M`] of the pieces of
/// `shape`: a decomposition the checks may use instead of the hull must hold the mesh (on a
/// mesh that is not closed, the voxels VHACD fills can leave parts of it out, which would make
/// the verdict miss contacts).
fn holds(shape: &SharedShape, vertices: &[parry3d_f64::math::Vector]) -> bool {
    vertices.iter().all(|v| shape.distance_to_local_point(*v, true) <= HOLD_TOLERANCE_M)
}

/// How far a mesh vertex may lie outside its decomposition's pieces [m].
pub const HOLD_TOLERANCE_M: f64 = 1e-4;

/// A mesh as the checks use it, and what that adds to it.
#[derive(Clone, Debug)]
pub struct Solid {
    /// The convex hull, or a compound of convex parts (each at the identity pose).
    pub shape: SharedShape,
    /// Vertices of the hull.
    pub hull_vertices: usize,
    /// The mesh's enclosed volume [m^3] (`None` for an open or flat mesh).
    pub mesh_volume_m3: Option<f64>,
    /// The hull's volume [m^3].
    pub hull_volume_m3: f64,
    /// Convex parts of `shape`: 1 for the hull.
    pub parts: usize,
    /// The volume of `shape` [m^3].
    pub shape_volume_m3: f64,
    /// The largest distance from `shape`'s surface to the mesh [m] ([`exact::excess_m`]).
    pub excess_m: f64,
    /// The mesh itself (`None` for one parry cannot index), for the exact checks.
    pub mesh: Option<Arc<parry3d_f64::shape::TriMesh>>,
}

/// The solid the checks use for `mesh` (read from `path`; `what` begins an error message):
/// its convex hull, or a convex decomposition where the hull reaches more than
/// [`DECOMPOSE_EXCESS_M`] beyond a closed mesh.
///
/// # Errors
/// [`Error::InvalidInput`] for a flat or degenerate mesh.
pub fn solid_of(what: &str, path: &Path, mesh: &meshes::MeshData) -> Result<Solid> {
    let hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&mesh.vertices).ok_or_else(|| {
        Error::InvalidInput {
            what: format!(
                "{what} {}: its points are flat or degenerate, so it has no solid hull",
                path.display()
            ),
        }
    })?;
    let volume = |s: &dyn parry3d_f64::shape::Shape| s.mass_properties(1.0).mass();
    let hull_volume_m3 = volume(&hull);
    // A closed, consistently oriented mesh holds no more than its hull; a larger estimate is
    // an open or inconsistent mesh's (its volume is not known).
    let mesh_volume_m3 = mesh.volume_m3().filter(|v| *v <= hull_volume_m3 * (1.0 + 1e-6));
    let hull_vertices = hull.points().len();
    let trimesh = exact::trimesh_of(mesh);
    let hull = SharedShape(Arc::new(hull));
    let hull_excess = trimesh.as_ref().map_or(0.0, |m| exact::excess_m(&hull, m));
    let concave = mesh_volume_m3.is_some() && hull_excess > DECOMPOSE_EXCESS_M;
    let pieces = concave
        .then(|| decomposition::decompose(&mesh.vertices, &mesh.triangles, DECOMPOSITION_RESOLUTION))
        .filter(|s| holds(s, &mesh.vertices));
    let (shape, parts) = match pieces {
        Some(s) => {
            let n = s.as_compound().map_or(1, |c| c.shapes().len());
            (s, n)
        }
        None => (hull, 1),
    };
    let shape_volume_m3 = match shape.as_compound() {
        Some(c) => c.shapes().iter().map(|(_, p)| volume(p.as_ref())).sum(),
        None => hull_volume_m3,
    };
    // The same for the pieces, which hold every vertex of the mesh (`holds`): a mesh volume
    // above theirs is an inconsistent mesh's estimate.
    let mesh_volume_m3 = mesh_volume_m3.filter(|v| *v <= shape_volume_m3 * (1.0 + 1e-6));
    let excess_m = match (&trimesh, parts) {
        (Some(m), p) if p > 1 => exact::excess_m(&shape, m),
        _ => hull_excess,
    };
    Ok(Solid {
        shape,
        hull_vertices,
        mesh_volume_m3,
        hull_volume_m3,
        parts,
        shape_volume_m3,
        excess_m,
        mesh: trimesh,
    })
}
