//! Shapes as triangles, for drawing them (the replay pages draw the shapes the verdict
//! checks, not the methods' capsules): parry's own tessellations, a compound's parts placed.

use parry3d_f64::math::Vector as V3;
use parry3d_f64::shape::SharedShape;

/// Segments around a round shape's circumference in a drawing.
const ROUND: u32 = 16;

/// The triangles of `shape` in its own frame: its vertices and their indices (a round shape
/// tessellated, a compound's parts at their poses). `None` for a shape kind the harness does
/// not make.
pub fn triangles(shape: &SharedShape) -> Option<(Vec<V3>, Vec<[u32; 3]>)> {
    if let Some(c) = shape.as_convex_polyhedron() {
        return Some(c.to_trimesh());
    }
    if let Some(b) = shape.as_cuboid() {
        return Some(b.to_trimesh());
    }
    if let Some(b) = shape.as_ball() {
        return Some(b.to_trimesh(ROUND, ROUND / 2));
    }
    if let Some(c) = shape.as_cylinder() {
        return Some(c.to_trimesh(ROUND));
    }
    if let Some(c) = shape.as_capsule() {
        return Some(c.to_trimesh(ROUND, ROUND / 2));
    }
    let compound = shape.as_compound()?;
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    for (pose, part) in compound.shapes() {
        let (v, i) = triangles(part)?;
        let base = vertices.len() as u32;
        vertices.extend(v.into_iter().map(|p| pose * p));
        indices.extend(i.into_iter().map(|t| t.map(|k| k + base)));
    }
    Some((vertices, indices))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_the_loader_makes_has_triangles_on_its_surface() {
        let shapes = [
            SharedShape::cuboid(0.1, 0.2, 0.3),
            SharedShape::ball(0.1),
            SharedShape::cylinder(0.2, 0.1),
            SharedShape::capsule_y(0.2, 0.1),
        ];
        for s in &shapes {
            let (v, i) = triangles(s).unwrap();
            assert!(v.len() >= 8 && !i.is_empty());
            // Every vertex lies on the surface: its distance to the shape is zero.
            for p in &v {
                let d = s.distance_to_point(&parry3d_f64::math::Pose::IDENTITY, *p, false);
                assert!(d.abs() < 1e-9, "{d}");
            }
        }
    }
}
