//! How well the methods' capsule model covers the real robot: for every moving link, the
//! radius a capsule around the chain's link segments would need to hold all of the link's
//! shapes. The methods plan with one radius ([`Model::link_radius_m`]); a link that reaches
//! farther than that radius plus the safety distance can touch an obstacle the methods think
//! they kept clear of, and the scenario's load says so.

use nalgebra::Vector3;
use parry3d_f64::shape::SharedShape;

use super::{Anchor, RobotGeometry};
use crate::chain::JointVector;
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
}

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

fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 { ((p - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * s - p).norm()
}

impl RobotGeometry {
    /// Every moving link's coverage by the capsule model (at the zero configuration: a link
    /// and its own segment move together, and a point near a joint is near both segments).
    pub fn coverage(&self, model: &Model) -> Vec<LinkCoverage> {
        let chain = model.chain();
        let q = JointVector::zeros();
        let bodies: Vec<_> = chain.body_poses(&q);
        let segments: Vec<(Vector3<f64>, Vector3<f64>)> = chain
            .link_segments()
            .iter()
            .map(|s| {
                let p = &bodies[s.body];
                (
                    (p * nalgebra::Point3::from(s.start_body)).coords,
                    (p * nalgebra::Point3::from(s.end_body)).coords,
                )
            })
            .collect();
        let merged: std::collections::HashSet<&str> =
            chain.joints.iter().flat_map(|j| j.child.merged_links.iter().map(String::as_str)).collect();
        let mut out = Vec::new();
        for l in &self.links {
            let Anchor::Body(k) = l.anchor else { continue };
            let world_from_link = bodies[k] * l.anchor_from_link;
            let mut needed: f64 = 0.0;
            for s in &l.shapes {
                for p in outline_points(&s.shape) {
                    let w = (world_from_link * s.link_from_shape * nalgebra::Point3::from(p)).coords;
                    let d = segments
                        .iter()
                        .map(|(a, b)| segment_distance(&w, a, b))
                        .fold(f64::INFINITY, f64::min);
                    needed = needed.max(d);
                }
            }
            out.push(LinkCoverage {
                link: l.name.clone(),
                on_chain: merged.contains(l.name.as_str()),
                needed_radius_m: needed,
            });
        }
        out
    }
}
