//! The verdict on the robot's meshes themselves. The checks run on convex shapes (a mesh's
//! hull, or its convex pieces), which hold the mesh and are fast; where a pair comes near
//! ([`REFINE_BELOW_M`]), its distance is taken again between the meshes (parry's BVH distance
//! on the triangle meshes, as coal measures them), so that a contact or a safety-distance mark
//! is one of the robot's meshes and not of a hull bridging a concavity. A mesh inside another
//! (no surface between them) is a contact too: a point of one inside the other, by the other's
//! winding number (Jacobson et al. 2013: robust for a closed mesh whatever its manifoldness;
//! parry's pseudo-normal test called a point 50 mm outside a PR2 shoulder inside it).
//!
//! How far a shape is from its mesh ([`excess_m`]): the largest distance from a point of its
//! surface to the mesh, sampled on every face. `harness robot` prints it per shape.

use std::sync::Arc;

use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::{Pose as P3, Vector as V3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Shape, SharedShape, TriMesh};

use super::meshes::MeshData;

/// A pair whose convex distance is below this [m] is measured again on its meshes.
pub const REFINE_BELOW_M: f64 = 0.05;

/// The mesh as parry's triangle mesh; `None` for a mesh parry cannot index (no triangles).
pub fn trimesh_of(mesh: &MeshData) -> Option<Arc<TriMesh>> {
    TriMesh::new(mesh.vertices.clone(), mesh.triangles.clone()).ok().map(Arc::new)
}

/// The winding number of `mesh` (its own frame) about `point`: the triangles' solid angles
/// seen from it over 4 pi (Van Oosterom and Strackee's formula), 1 inside a closed mesh
/// (-1 turned inside out), 0 outside.
pub fn winding_number(mesh: &TriMesh, point: V3) -> f64 {
    let v = mesh.vertices();
    let total: f64 = mesh
        .indices()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize] - point);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let num = a.dot(b.cross(c));
            let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            2.0 * num.atan2(den)
        })
        .sum();
    total / (4.0 * std::f64::consts::PI)
}

/// Points on the surface of a convex shape (its faces' corners, edge midpoints, centroids and
/// the points between them).
fn surface_samples(shape: &dyn Shape) -> Vec<V3> {
    let (points, triangles) = if let Some(c) = shape.as_convex_polyhedron() {
        c.to_trimesh()
    } else {
        return Vec::new();
    };
    let mut out = points.clone();
    for t in &triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        for (u, v) in [
            (0.5, 0.5),
            (0.0, 0.5),
            (0.5, 0.0),
            (1.0 / 3.0, 1.0 / 3.0),
            (0.25, 0.25),
            (0.5, 0.25),
            (0.25, 0.5),
        ] {
            out.push(a + (b - a) * u + (c - a) * v);
        }
    }
    out
}

/// The largest distance [m] from the surface of `shape` (a hull, or a compound of convex
/// pieces at the identity, in the mesh's frame) to `mesh`: how much farther out the checks
/// see the link than it is. A piece's surface point inside another piece is not on the shape's
/// surface and is left out; a point inside the mesh (by its winding number) adds nothing.
pub fn excess_m(shape: &SharedShape, mesh: &TriMesh) -> f64 {
    let pieces: Vec<(P3, &dyn Shape, parry3d_f64::bounding_volume::Aabb)> = match shape.as_compound() {
        // Loosened: a piece's cut face lies on its neighbour's, and rounding must not put it
        // outside the neighbour's box.
        Some(c) => {
            c.shapes().iter().map(|(p, s)| (*p, s.as_ref(), s.compute_aabb(p).loosened(1e-9))).collect()
        }
        None => vec![(P3::IDENTITY, shape.as_ref(), shape.compute_local_aabb())],
    };
    let mut worst: f64 = 0.0;
    // The last sample measured and its distance: the triangle inequality bounds the next
    // one's distance by it, and a bound no larger than the worst so far skips the mesh query
    // (exact: such a sample could not raise the worst, with a nanometre to spare for the
    // queries' rounding; three quarters of a load's time was these queries).
    let mut last: Option<(parry3d_f64::math::Vector, f64)> = None;
    for (i, (pose, piece, _)) in pieces.iter().enumerate() {
        for p in surface_samples(*piece) {
            let w = *pose * p;
            if last.is_some_and(|(at, d)| d + (w - at).length() + 1e-9 <= worst) {
                continue;
            }
            let d = mesh.distance_to_local_point(w, false);
            last = Some((w, d));
            if d <= worst {
                continue;
            }
            let inside_other = pieces.iter().enumerate().any(|(j, (q, other, aabb))| {
                j != i && aabb.contains_local_point(w) && other.contains_point(q, w)
            });
            if !inside_other && winding_number(mesh, w).abs() < 0.5 {
                worst = d;
            }
        }
    }
    worst
}

/// One side of a pair as the exact check sees it: the convex shape the checks use and, for a
/// mesh, the mesh itself (same frame).
#[derive(Clone, Copy)]
pub(crate) struct Side<'a> {
    /// Its pose in the base frame.
    pub pose: &'a P3,
    /// The convex shape (hull, pieces, primitive, box).
    pub convex: &'a dyn Shape,
    /// The mesh, when the shape is one's.
    pub mesh: Option<&'a TriMesh>,
}

/// Whether a point of `inner` lies inside `outer` (by `outer`'s mesh's winding number, or its
/// convex shape when it is not a mesh's).
fn inside(inner: &Side<'_>, outer: &Side<'_>) -> bool {
    let point = match inner.mesh {
        Some(m) => m.vertices().first().copied(),
        None => inner.convex.as_support_map().map(|s| s.local_support_point(V3::X)),
    };
    let Some(point) = point else { return true };
    let world = *inner.pose * point;
    match outer.mesh {
        Some(m) => winding_number(m, outer.pose.inverse() * world).abs() >= 0.5,
        None => outer.convex.contains_point(outer.pose, world),
    }
}

/// The signed distance of a pair [m] on its meshes, given `convex` (their convex shapes'
/// signed distance, which is never larger): `convex` itself when the pair is farther than
/// [`REFINE_BELOW_M`] or neither side is a mesh; else the meshes' distance when their surfaces
/// are apart and neither is inside the other, and the convex shapes' (negative) depth when
/// they touch.
pub(crate) fn refine(a: &Side<'_>, b: &Side<'_>, convex: f64) -> f64 {
    if convex >= REFINE_BELOW_M || (a.mesh.is_none() && b.mesh.is_none()) {
        return convex;
    }
    let ga: &dyn Shape = a.mesh.map_or(a.convex, |m| m as &dyn Shape);
    let gb: &dyn Shape = b.mesh.map_or(b.convex, |m| m as &dyn Shape);
    let Ok(d) = parry3d_f64::query::distance(a.pose, ga, b.pose, gb).map(|d| d.distance) else {
        return convex;
    };
    // Apart convex shapes hold apart meshes; touching ones may hold a mesh inside the other.
    if d > 0.0 && (convex > 0.0 || (!inside(a, b) && !inside(b, a))) {
        return d.max(convex);
    }
    convex.min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed U of three 20 mm slabs (two arms 100 mm apart joined by a base), as a mesh of
    /// boxes: concave, its hull fills the slot.
    fn u_mesh() -> MeshData {
        let mut mesh = MeshData::default();
        let boxes = [
            ([-0.07, 0.0, 0.0], [-0.05, 0.1, 0.02]),
            ([0.05, 0.0, 0.0], [0.07, 0.1, 0.02]),
            ([-0.07, -0.02, 0.0], [0.07, 0.0, 0.02]),
        ];
        for (lo, hi) in boxes {
            let base = mesh.vertices.len() as u32;
            for i in 0..8 {
                let pick = |k: usize, bit: u32| if i & bit == 0 { lo[k] } else { hi[k] };
                mesh.vertices.push(V3::new(pick(0, 1), pick(1, 2), pick(2, 4)));
            }
            for [a, b, c] in [
                [0, 2, 1],
                [1, 2, 3],
                [4, 5, 6],
                [5, 7, 6],
                [0, 1, 4],
                [1, 5, 4],
                [2, 6, 3],
                [3, 6, 7],
                [0, 4, 2],
                [2, 4, 6],
                [1, 3, 5],
                [3, 7, 5],
            ] {
                mesh.triangles.push([base + a, base + b, base + c]);
            }
        }
        mesh
    }

    #[test]
    fn the_winding_number_tells_inside_from_outside_of_a_closed_mesh() {
        let m = trimesh_of(&u_mesh()).unwrap();
        assert!((winding_number(&m, V3::new(0.06, 0.05, 0.01)) - 1.0).abs() < 1e-9, "in an arm");
        assert!(winding_number(&m, V3::new(0.0, 0.05, 0.01)).abs() < 1e-9, "in the slot");
        assert!(winding_number(&m, V3::new(1.0, 1.0, 1.0)).abs() < 1e-9, "far");
    }

    #[test]
    fn a_ball_in_the_slot_touches_the_hull_and_not_the_mesh_and_one_inside_an_arm_is_a_contact() {
        let mesh = u_mesh();
        let m = trimesh_of(&mesh).unwrap();
        let hull = SharedShape::convex_hull(&mesh.vertices).unwrap();
        // The hull bridges the slot: its gap to the mesh is half the slot at its mouth.
        assert!((excess_m(&hull, &m) - 0.05).abs() < 1e-3, "{}", excess_m(&hull, &m));
        let ball = parry3d_f64::shape::Ball::new(0.01);
        let id = P3::IDENTITY;
        let measure = |at: V3| {
            let pose = P3::from_translation(at);
            let convex = crate::shapes::signed_distance(&id, hull.as_ref(), &pose, &ball);
            let a = Side { pose: &id, convex: hull.as_ref(), mesh: Some(&m) };
            let b = Side { pose: &pose, convex: &ball, mesh: None };
            (convex, refine(&a, &b, convex))
        };
        // In the slot: inside the hull, 40 mm from each arm's surface.
        let (convex, exact) = measure(V3::new(0.0, 0.05, 0.01));
        assert!(convex < 0.0 && (exact - 0.04).abs() < 1e-9, "{convex} {exact}");
        // Inside an arm (no surface between them): a contact, at the hull's depth.
        let (convex, exact) = measure(V3::new(0.06, 0.05, 0.01));
        assert!(convex < 0.0 && exact == convex, "{convex} {exact}");
        // Beyond the refinement distance the convex distance stands.
        let (convex, exact) = measure(V3::new(0.0, 0.3, 0.01));
        assert!(convex > REFINE_BELOW_M && exact == convex);
    }
}
