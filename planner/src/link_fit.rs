//! How well the methods' capsule model covers the real robot: for every moving link, the
//! radius a capsule around the chain's link segments would need to hold all of the link's
//! shapes. The methods plan with one radius around the segments ([`Model::link_radius_m`]);
//! where a link reaches farther (a shoulder housing beside its joint, a hand), the methods
//! are told its own convex shapes ([`RobotGeometry::covers`], `crate::links`), so that they
//! avoid with the whole real arm; what the model still leaves uncovered is measured
//! ([`LinkCoverage::uncovered_m`]) and the scenario's load says so.

use nalgebra::Vector3;
use parry3d_f64::shape::SharedShape;

use robot::chain::JointVector;
use robot::geometry::{Anchor, Link, RobotGeometry};

use crate::links::{Cover, CoverPiece, SelfCheck, SelfLink, segment_distance};
use crate::model::Model;

/// One moving link's coverage.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkCoverage {
    /// The link.
    pub link: String,
    /// Whether it is one of the chain's own links (merged into a chain body), not one that
    /// hangs below the tip or off the chain (a hand, fingers, a tool).
    pub on_chain: bool,
    /// The radius around the chain's link segments that holds every point of its shapes [m].
    pub needed_radius_m: f64,
    /// How far its shapes reach beyond the methods' whole link model (the segments' capsules,
    /// and the link's own shapes when the model covers it) [m]: zero or less when covered.
    pub uncovered_m: f64,
}

/// A link whose shapes reach more than this beyond the segments' capsules is covered by its
/// own shapes in the methods' model [m].
pub const COVER_TOLERANCE_M: f64 = 1e-3;

/// Points whose convex hull is the shape (a mesh hull's vertices, a primitive's outline), in
/// the shape's frame.
pub fn outline_points(shape: &SharedShape) -> Vec<Vector3<f64>> {
    if let Some(c) = shape.as_compound() {
        return c
            .shapes()
            .iter()
            .flat_map(|(pose, part)| {
                let pose = *pose;
                outline_points(part).into_iter().map(move |p| {
                    let w = pose.transform_point(parry3d_f64::math::Vector::new(p.x, p.y, p.z));
                    Vector3::new(w.x, w.y, w.z)
                })
            })
            .collect();
    }
    let pts = if let Some(c) = shape.as_convex_polyhedron() {
        c.points().to_vec()
    } else if let Some(b) = shape.as_cuboid() {
        b.to_trimesh().0
    } else if let Some(b) = shape.as_ball() {
        b.to_trimesh(12, 12).0
    } else if let Some(c) = shape.as_cylinder() {
        c.to_trimesh(24).0
    } else if let Some(c) = shape.as_capsule() {
        c.to_trimesh(12, 12).0
    } else {
        Vec::new()
    };
    pts.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect()
}

/// Every point of link `l`'s shapes' outlines in the frame of the body it is fixed to.
fn body_points(l: &Link) -> Vec<Vector3<f64>> {
    l.shapes
        .iter()
        .flat_map(|s| {
            let f = l.anchor_from_link * s.link_from_shape;
            outline_points(&s.shape).into_iter().map(move |p| (f * nalgebra::Point3::from(p)).coords)
        })
        .collect()
}

/// Every moving link's coverage by the methods' capsule model (at the zero configuration:
/// a link and its own segment move together, and a point near a joint is near both
/// segments).
pub fn coverage(geometry: &RobotGeometry, model: &Model) -> Vec<LinkCoverage> {
    let chain = model.chain();
    let q = JointVector::zeros();
    let bodies: Vec<_> = chain.body_poses(&q);
    let at = |body: usize, p: &Vector3<f64>| (bodies[body] * nalgebra::Point3::from(*p)).coords;
    let segments: Vec<(Vector3<f64>, Vector3<f64>)> =
        chain.link_segments().iter().map(|s| (at(s.body, &s.start_body), at(s.body, &s.end_body))).collect();
    let merged: std::collections::HashSet<&str> =
        chain.joints.iter().flat_map(|j| j.child.merged_links.iter().map(String::as_str)).collect();
    let r = model.link_radius_m();
    let mut out = Vec::new();
    for l in &geometry.links {
        let Anchor::Body(k) = l.anchor else { continue };
        let needed = body_points(l)
            .iter()
            .map(|p| {
                let w = at(k, p);
                segments.iter().map(|(a, b)| segment_distance(&w, a, b)).fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        // A covered link is its own shapes in the model: nothing of it is left out.
        let covered = model.covers().iter().any(|c| c.link == l.name);
        out.push(LinkCoverage {
            link: l.name.clone(),
            on_chain: merged.contains(l.name.as_str()),
            needed_radius_m: needed,
            uncovered_m: if covered { 0.0 } else { needed - r },
        });
    }
    out
}

/// Every moving link whose shapes reach more than [`COVER_TOLERANCE_M`] beyond the
/// capsules of radius [`Model::link_radius_m`] around the chain's link segments, with its
/// convex shapes (a decomposition's pieces one by one) placed in its body's frame.
pub fn covers(geometry: &RobotGeometry, model: &Model) -> Vec<Cover> {
    let r = model.link_radius_m();
    let coverage = coverage(geometry, model);
    let mut out = Vec::new();
    for (l, c) in geometry.links.iter().filter(|l| l.moves()).zip(&coverage) {
        let Anchor::Body(body) = l.anchor else { continue };
        if c.needed_radius_m - r <= COVER_TOLERANCE_M {
            continue;
        }
        let pieces = pieces_of(l);
        out.push(Cover { link: l.name.clone(), body, pieces });
    }
    out
}

/// Link `l`'s convex shapes (a decomposition's pieces one by one) in its body's frame.
fn pieces_of(l: &Link) -> Vec<CoverPiece> {
    let mut pieces = Vec::new();
    for s in &l.shapes {
        let pose = robot::shapes::to_parry(&(l.anchor_from_link * s.link_from_shape));
        let parts: Vec<(parry3d_f64::math::Pose, SharedShape)> = match s.shape.as_compound() {
            Some(compound) => compound.shapes().iter().map(|(p, piece)| (pose * *p, piece.clone())).collect(),
            None => vec![(pose, s.shape.clone())],
        };
        for (body_from_shape, shape) in parts {
            let sphere = shape.compute_bounding_sphere(&body_from_shape);
            let c = sphere.center;
            pieces.push(CoverPiece {
                shape,
                body_from_shape,
                bound_centre: Vector3::new(c.x, c.y, c.z),
                bound_radius_m: sphere.radius,
            });
        }
    }
    pieces
}

/// The pairs of moving links the allowed-collision matrix checks, with their shapes, for
/// the feasibility map (`None` without such pairs).
pub fn self_check(geometry: &RobotGeometry) -> Option<SelfCheck> {
    let mut check = SelfCheck::default();
    let mut index = std::collections::HashMap::new();
    for &(a, b) in geometry.self_pair_indices() {
        let mut at = |i: usize| {
            *index.entry(i).or_insert_with(|| {
                let l = &geometry.links[i];
                let Anchor::Body(body) = l.anchor else { unreachable!("a self pair's links move") };
                let (t, p) = (l.anchor_from_link, &l.bound_centre);
                check.links.push(SelfLink {
                    link: l.name.clone(),
                    body,
                    pieces: pieces_of(l),
                    bound_centre: (t * nalgebra::Point3::from(*p)).coords,
                    bound_radius_m: l.bound_radius_m,
                });
                check.links.len() - 1
            })
        };
        let pair = (at(a), at(b));
        check.pairs.push(pair);
    }
    (!check.pairs.is_empty()).then_some(check)
}

/// Fits the methods' link model to the robot's shapes: an inferred link radius (no
/// settings value) becomes the median, over the chain's own links (not a hand's or tool's
/// below the tip), of the smallest capsule radius around the link segments that covers each
/// link's shapes, rounded up to the millimetre (the largest would make the methods avoid
/// with the bulk of the widest link everywhere: a PR2's shoulder housing needs 0.5 m); then
/// every link the segments' capsules leave uncovered gets its covering capsule
/// ([`covers`]), and the arm's own pairs that the allowed-collision matrix
/// checks count in the feasibility map ([`self_check`]); neither when
/// `covered` is false (the segments' capsules only, as the paper models the arm). Returns
/// whether the radius was inferred here.
pub fn fit_link_model(geometry: &RobotGeometry, model: &mut Model, covered: bool) -> bool {
    let inferred = infer_link_radius(geometry, model);
    model.set_covers(if covered { covers(geometry, model) } else { Vec::new() });
    model.set_self_check(if covered { self_check(geometry) } else { None });
    inferred
}

fn infer_link_radius(geometry: &RobotGeometry, model: &mut Model) -> bool {
    let mut needed: Vec<f64> =
        coverage(geometry, model).iter().filter(|c| c.on_chain).map(|c| c.needed_radius_m).collect();
    if needed.is_empty() || !model.inferred().iter().any(|i| i.key == "link_radius_m") {
        return false;
    }
    needed.sort_by(f64::total_cmp);
    let n = needed.len();
    let median = if n % 2 == 1 { needed[n / 2] } else { 0.5 * (needed[n / 2 - 1] + needed[n / 2]) };
    // Up to the millimetre, a micrometre of rounding aside (a tube of radius 0.05 m measures
    // 0.0500000001 m from its segment).
    let r = ((median - 1e-6) * 1e3).ceil() / 1e3;
    if !(r > 0.0) {
        return false;
    }
    let why = format!(
        "the median over the chain's {n} links of the smallest capsule radius around the link segments that holds each link's collision shapes ({:.3} to {:.3} m)",
        needed[0],
        needed[n - 1]
    );
    model.set_inferred_link_radius(r, why);
    true
}
