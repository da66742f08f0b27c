//! parry at the robot's boundary: a nalgebra pose as parry's, and the signed distance of two
//! placed convex shapes, which the methods' checks (`planner::clearance`, `planner::links`) and
//! the verdict (`crate::geometry`) share. Imports nothing of the crate but the pose type, so that
//! every module may use it.

use parry3d_f64::math::{Pose as P3, Rotation as R3, Vector as V3};

use crate::chain::Pose;

/// A nalgebra pose as parry's.
pub fn to_parry(p: &Pose) -> P3 {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&p.rotation);
    let t = p.translation.vector;
    P3::from_parts(V3::new(t.x, t.y, t.z), R3::from_xyzw(q.i, q.j, q.k, q.w))
}

/// Signed distance between two placed convex shapes [m]: positive apart, the penetration
/// depth negated in contact.
pub fn signed_distance(
    p1: &P3,
    s1: &dyn parry3d_f64::shape::Shape,
    p2: &P3,
    s2: &dyn parry3d_f64::shape::Shape,
) -> f64 {
    let d = parry3d_f64::query::distance(p1, s1, p2, s2).map_or(f64::INFINITY, |d| d.distance);
    if d > 0.0 {
        return d;
    }
    match parry3d_f64::query::contact(p1, s1, p2, s2, 0.0) {
        Ok(Some(c)) => c.dist.min(0.0),
        _ => 0.0,
    }
}
