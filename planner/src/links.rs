//! The methods' model of the arm's links (DESIGN 3.5): the paper's link segments (joint
//! centre to joint centre in each configuration plane) as capsules of the robot's one link
//! radius, checked in the planes as the paper checks them, and, for every link whose real
//! collision shapes reach beyond those capsules (a shoulder housing beside its joint, a
//! hand), the link's own convex shapes ([`Cover`]), checked in 3D against the same obstacle
//! parts (`robot::geometry::RobotGeometry::covers` makes them). The avoidance rule is the
//! paper's either way (psi moves until every check is clear); the covers only tell the
//! methods where the real arm is.
//!
//! Which chain body carries each segment of a plane's polyline ([`SegmentBodies`]) is what
//! lets the allowed-collision matrix exempt a segment from a link of the robot's own body
//! (`robot::obstacles::Part::checks_body`).

use nalgebra::Vector3;
use parry3d_f64::math::Pose as P3;
use parry3d_f64::shape::SharedShape;

/// One convex shape of a covered link, fixed in a chain body.
#[derive(Clone, Debug)]
pub struct CoverPiece {
    /// The shape (a primitive, a mesh's hull or one of its convex pieces).
    pub shape: SharedShape,
    /// Its pose in the body frame.
    pub body_from_shape: P3,
    /// Centre of a sphere that holds it, in the body frame [m].
    pub bound_centre: Vector3<f64>,
    /// That sphere's radius [m].
    pub bound_radius_m: f64,
}

/// A link of the arm (or of a hand or tool below the tip) that the segments' capsules leave
/// uncovered, as the methods see it: its collision shapes, fixed in one of the chain's bodies.
#[derive(Clone, Debug)]
pub struct Cover {
    /// The URDF link.
    pub link: String,
    /// The chain body it is fixed in (the child of chain joint `body`).
    pub body: usize,
    /// Its convex shapes.
    pub pieces: Vec<CoverPiece>,
}

impl Cover {
    /// A sphere that holds every piece's bounding sphere, in the body frame (centre, radius
    /// [m]): their centres' mean and the farthest reach from it, widened by a part in 1e12 so
    /// that rounding cannot leave a piece's sphere outside it. A part beyond it is beyond
    /// every piece (a bound on the sphere is a bound on what it holds).
    pub fn bound(&self) -> (Vector3<f64>, f64) {
        let n = self.pieces.len().max(1) as f64;
        let centre = self.pieces.iter().map(|p| p.bound_centre).sum::<Vector3<f64>>() / n;
        let reach = self
            .pieces
            .iter()
            .map(|p| (p.bound_centre - centre).norm() + p.bound_radius_m)
            .fold(0.0, f64::max);
        (centre, reach * (1.0 + 1e-12) + 1e-12)
    }
}

impl PartialEq for Cover {
    /// The same link on the same body with pieces at the same poses and bounds (the shapes
    /// themselves are the link's, read from the same files).
    fn eq(&self, other: &Self) -> bool {
        self.link == other.link
            && self.body == other.body
            && self.pieces.len() == other.pieces.len()
            && self.pieces.iter().zip(&other.pieces).all(|(a, b)| {
                a.body_from_shape == b.body_from_shape
                    && a.bound_centre == b.bound_centre
                    && a.bound_radius_m == b.bound_radius_m
            })
    }
}

/// A convex shape of the methods' link model in 3D, fixed in a chain body: a link segment's
/// capsule (link radius), or a covered link's piece ([`crate::model::Model::link_shapes`]).
#[derive(Clone, Debug)]
pub struct LinkShape {
    /// The chain body it is fixed in.
    pub body: usize,
    /// The shape.
    pub shape: SharedShape,
    /// Its pose in the body frame.
    pub body_from_shape: P3,
    /// Centre of a sphere that holds it, in the body frame [m].
    pub bound_centre: Vector3<f64>,
    /// That sphere's radius [m].
    pub bound_radius_m: f64,
    /// For a segment's capsule: its ends in the body frame and its radius (queried as the
    /// capsule between the ends placed in the base frame, as the segment is).
    pub segment: Option<(Vector3<f64>, Vector3<f64>, f64)>,
}

/// Per plane, per segment of its polyline (`crate::fk::Kinematics::plane_points`, consecutive
/// points): the chain body that carries the segment, `None` for a piece of the base (a first
/// plane whose origin is not a joint's centre).
pub type SegmentBodies = Vec<Vec<Option<usize>>>;

/// Distance from `p` to the segment `a`-`b` [m].
pub fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 { ((p - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * s - p).norm()
}

/// One moving link of the arm in the methods' self-check: its shapes in its body's frame and
/// a sphere (body frame) that holds them all.
#[derive(Clone, Debug)]
pub struct SelfLink {
    /// The URDF link.
    pub link: String,
    /// The chain body it is fixed in.
    pub body: usize,
    /// Its convex shapes.
    pub pieces: Vec<CoverPiece>,
    /// Centre of the sphere that holds every piece, body frame [m].
    pub bound_centre: Vector3<f64>,
    /// Its radius [m].
    pub bound_radius_m: f64,
}

/// The pairs of the arm's own links that the robot's allowed-collision matrix checks, with
/// the links' real shapes: what the (t, psi) feasibility map counts besides the obstacles, so
/// that a start or a band that drives the arm into itself is excluded like one that drives it
/// into an obstacle (`robot::geometry::RobotGeometry::self_check` makes it).
#[derive(Clone, Debug, Default)]
pub struct SelfCheck {
    /// The links that take part in a checked pair.
    pub links: Vec<SelfLink>,
    /// The checked pairs (indices into `links`).
    pub pairs: Vec<(usize, usize)>,
}

impl PartialEq for SelfCheck {
    /// The same links in the same pairs (their shapes are the links' own).
    fn eq(&self, other: &Self) -> bool {
        self.pairs == other.pairs
            && self.links.len() == other.links.len()
            && self.links.iter().zip(&other.links).all(|(a, b)| a.link == b.link && a.body == b.body)
    }
}

impl SelfCheck {
    /// The first checked pair (an index into `pairs`) whose links are nearer than `within`
    /// [m] with the chain's bodies at `body_poses` (base frame); `None` when every pair keeps
    /// it. A pair whose bounding spheres are that far apart is not queried.
    pub fn first_within(&self, body_poses: &[robot::chain::Pose], within: f64) -> Option<usize> {
        let centre = |l: &SelfLink| (body_poses[l.body] * nalgebra::Point3::from(l.bound_centre)).coords;
        for (k, &(a, b)) in self.pairs.iter().enumerate() {
            let (la, lb) = (&self.links[a], &self.links[b]);
            if (centre(la) - centre(lb)).norm() - la.bound_radius_m - lb.bound_radius_m >= within {
                continue;
            }
            let (pa, pb) = (
                robot::shapes::to_parry(&body_poses[la.body]),
                robot::shapes::to_parry(&body_poses[lb.body]),
            );
            for x in &la.pieces {
                for y in &lb.pieces {
                    let (cx, cy) = (
                        (body_poses[la.body] * nalgebra::Point3::from(x.bound_centre)).coords,
                        (body_poses[lb.body] * nalgebra::Point3::from(y.bound_centre)).coords,
                    );
                    if (cx - cy).norm() - x.bound_radius_m - y.bound_radius_m >= within {
                        continue;
                    }
                    let d = robot::shapes::signed_distance(
                        &(pa * x.body_from_shape),
                        x.shape.as_ref(),
                        &(pb * y.body_from_shape),
                        y.shape.as_ref(),
                    );
                    if d < within {
                        return Some(k);
                    }
                }
            }
        }
        None
    }

    /// `link_a and link_b` of pair `k`.
    pub fn pair_name(&self, k: usize) -> String {
        let (a, b) = self.pairs[k];
        format!("{} and {}", self.links[a].link, self.links[b].link)
    }
}
