//! An obstacle mesh of several closed shells: a bin's walls exported as one file, a fixture's
//! separate blocks, an enclosure's outer skin with the cell's free space inside as a cavity
//! (an inward-facing shell). Its convex hull would fill the space between the shells, which
//! is where the arm works (a bin's hull holds the arm's base), and a voxel decomposition
//! (VHACD) merges thin walls across it; so each outward shell is a solid of its own (its hull,
//! or its convex pieces: [`super::solid_of`]), and a solid with a convex cavity is the union,
//! exact, of its pieces each cut by one of the cavity's face planes (a point of the solid
//! outside a convex cavity is beyond at least one of its faces). A mesh of one shell is read as
//! before. Does not: apply to the robot's own link meshes (whose hulls the verdict has always
//! used; a link of several shells is one solid there).

use std::path::Path;
use std::sync::Arc;

use parry3d_f64::math::{Pose as P3, Vector as V3};
use parry3d_f64::shape::{ConvexPolyhedron, Shape, SharedShape};

use super::meshes::{MeshData, signed_volume_m3};
use crate::error::{Error, Result};

/// A cavity with more face planes than this is refused (its solid would be that many pieces).
pub const MAX_CAVITY_PLANES: usize = 64;

/// One connected shell of a mesh: its triangles, whether every edge is shared by exactly two of
/// them, and its signed volume (positive: faces outward, a solid; negative: a cavity).
#[derive(Clone, Debug)]
struct Shell {
    triangles: Vec<[u32; 3]>,
    closed: bool,
    signed_volume_m3: f64,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The mesh's shells: triangles joined through shared vertices, in the order of their first
/// triangle.
fn shells_of(mesh: &MeshData) -> Vec<Shell> {
    let mut parent: Vec<usize> = (0..mesh.vertices.len()).collect();
    for t in &mesh.triangles {
        let a = find(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let b = find(&mut parent, v as usize);
            parent[b] = a;
        }
    }
    let mut order: Vec<usize> = Vec::new();
    let mut groups: std::collections::HashMap<usize, Vec<[u32; 3]>> = std::collections::HashMap::new();
    for t in &mesh.triangles {
        let root = find(&mut parent, t[0] as usize);
        let group = groups.entry(root).or_default();
        if group.is_empty() {
            order.push(root);
        }
        group.push(*t);
    }
    order
        .into_iter()
        .map(|root| {
            let triangles = groups.remove(&root).unwrap_or_default();
            let mut edges: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
            for t in &triangles {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
            let closed = edges.values().all(|n| *n == 2);
            let signed_volume_m3 = signed_volume_m3(&mesh.vertices, &triangles);
            Shell { triangles, closed, signed_volume_m3 }
        })
        .collect()
}

/// The sub-mesh of `triangles`, its vertices renumbered.
fn sub_mesh(mesh: &MeshData, triangles: &[[u32; 3]]) -> MeshData {
    let mut index = std::collections::HashMap::new();
    let mut out = MeshData::default();
    for t in triangles {
        let renumbered = t.map(|v| {
            *index.entry(v).or_insert_with(|| {
                out.vertices.push(mesh.vertices[v as usize]);
                (out.vertices.len() - 1) as u32
            })
        });
        out.triangles.push(renumbered);
    }
    out
}

/// The obstacle's shape: [`super::solid_of`]'s for a mesh of one shell (or of open shells,
/// whose inside is not known), else the union of its solids' pieces (a compound).
///
/// # Errors
/// [`super::solid_of`]'s; a cavity that is not convex, has more than [`MAX_CAVITY_PLANES`]
/// face planes or lies in no solid, or a solid with two cavities: named with `what` and the
/// file.
pub fn obstacle_shape(what: &str, path: &Path, mesh: &MeshData) -> Result<SharedShape> {
    let shells = shells_of(mesh);
    if shells.len() < 2 || shells.iter().any(|s| !s.closed) {
        return Ok(super::solid_of(what, path, mesh)?.shape);
    }
    let fail = |why: String| Error::InvalidInput { what: format!("{what} {}: {why}", path.display()) };
    let (solids, cavities): (Vec<&Shell>, Vec<&Shell>) =
        shells.iter().partition(|s| s.signed_volume_m3 > 0.0);
    // Each solid's own mesh and hull, made once for the cavities' search and the pieces.
    let solid_meshes: Vec<MeshData> = solids.iter().map(|s| sub_mesh(mesh, &s.triangles)).collect();
    let hulls: Vec<Option<ConvexPolyhedron>> =
        solid_meshes.iter().map(|m| ConvexPolyhedron::from_convex_hull(&m.vertices)).collect();
    let mut cavity_of: Vec<Option<MeshData>> = vec![None; solids.len()];
    for (k, cavity) in cavities.iter().enumerate() {
        let inner = sub_mesh(mesh, &cavity.triangles);
        let probe = inner.vertices[0];
        // The smallest solid whose hull holds the cavity.
        let holder = solids
            .iter()
            .zip(&hulls)
            .enumerate()
            .filter_map(|(i, (s, hull))| {
                use parry3d_f64::query::PointQuery;
                hull.as_ref()?.contains_local_point(probe).then_some((i, s.signed_volume_m3))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
            .ok_or_else(|| fail(format!("its inward-facing shell {} lies in none of its solids", k + 1)))?;
        if cavity_of[holder].replace(inner).is_some() {
            return Err(fail(
                "a solid with two cavities is not read: give each wall, or each part around a cavity, as a shell of its own".into(),
            ));
        }
    }
    let mut pieces: Vec<(P3, SharedShape)> = Vec::new();
    for (solid_mesh, cavity) in solid_meshes.iter().zip(&cavity_of) {
        let shape = super::solid_of(what, path, solid_mesh)?.shape;
        let parts: Vec<(P3, SharedShape)> = match shape.as_compound() {
            Some(c) => c.shapes().to_vec(),
            None => vec![(P3::IDENTITY, shape.clone())],
        };
        match cavity {
            None => pieces.extend(parts),
            Some(inner) => pieces.extend(cut_around(&parts, inner).map_err(fail)?),
        }
    }
    Ok(SharedShape::compound(pieces))
}

/// The pieces of `parts` outside the convex cavity `inner`: each part cut by each of the
/// cavity's face planes, kept where it is beyond the plane (their union is the parts less the
/// cavity, exactly).
fn cut_around(
    parts: &[(P3, SharedShape)],
    inner: &MeshData,
) -> std::result::Result<Vec<(P3, SharedShape)>, String> {
    let volume = signed_volume_m3(&inner.vertices, &inner.triangles).abs();
    let hull = ConvexPolyhedron::from_convex_hull(&inner.vertices).ok_or("its cavity is flat")?;
    let hull_volume = hull.mass_properties(1.0).mass();
    if hull_volume > volume * (1.0 + 1e-6) + 1e-12 {
        return Err(format!(
            "its cavity (an inward-facing shell) is not convex ({:.4} m^3 inside, {:.4} m^3 in its hull): give the walls around it as shells of their own",
            volume, hull_volume
        ));
    }
    let centre = inner.vertices.iter().fold(V3::ZERO, |a, v| a + *v) / inner.vertices.len() as f64;
    let mut planes: Vec<(V3, f64)> = Vec::new();
    for t in &inner.triangles {
        let [a, b, c] = t.map(|i| inner.vertices[i as usize]);
        let n = (b - a).cross(c - a);
        if n.length() == 0.0 {
            continue;
        }
        // Facing the solid: the cavity's centre behind it.
        let n = if n.dot(centre - a) > 0.0 { -n.normalize() } else { n.normalize() };
        let d = n.dot(a);
        if !planes.iter().any(|(m, e)| (*m - n).length() < 1e-9 && (e - d).abs() < 1e-9) {
            planes.push((n, d));
        }
    }
    if planes.len() > MAX_CAVITY_PLANES {
        return Err(format!(
            "its cavity has {} face planes, more than {MAX_CAVITY_PLANES}: give the walls around it as shells of their own",
            planes.len()
        ));
    }
    let mut out = Vec::new();
    for (pose, part) in parts {
        let Some(poly) = part.as_convex_polyhedron() else { continue };
        let points: Vec<V3> = poly.points().iter().map(|p| pose.transform_point(*p)).collect();
        for (n, d) in &planes {
            let side: Vec<f64> = points.iter().map(|p| n.dot(*p) - d).collect();
            let mut kept: Vec<V3> =
                points.iter().zip(&side).filter(|(_, s)| **s >= 0.0).map(|(p, _)| *p).collect();
            // Where the part's edges (and, harmlessly, its inner chords) cross the plane.
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    if (side[i] > 0.0 && side[j] < 0.0) || (side[i] < 0.0 && side[j] > 0.0) {
                        let s = side[i] / (side[i] - side[j]);
                        kept.push(points[i] + (points[j] - points[i]) * s);
                    }
                }
            }
            if let Some(cut) = ConvexPolyhedron::from_convex_hull(&kept)
                && cut.mass_properties(1.0).mass() > 1e-12
            {
                out.push((P3::IDENTITY, SharedShape(Arc::new(cut))));
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box's 8 corners and 12 triangles, outward or (for a cavity) inward.
    fn add_box(mesh: &mut MeshData, lo: [f64; 3], hi: [f64; 3], inward: bool) {
        let base = mesh.vertices.len() as u32;
        for k in 0..8 {
            let pick = |axis: usize, bit: u32| if (k >> bit) & 1 == 1 { hi[axis] } else { lo[axis] };
            mesh.vertices.push(V3::new(pick(0, 0), pick(1, 1), pick(2, 2)));
        }
        // Corner k: x from bit 0, y from bit 1, z from bit 2; faces outward.
        let faces = [
            [0, 2, 3, 1], // z lo
            [4, 5, 7, 6], // z hi
            [0, 1, 5, 4], // y lo
            [2, 6, 7, 3], // y hi
            [0, 4, 6, 2], // x lo
            [1, 3, 7, 5], // x hi
        ];
        for [a, b, c, d] in faces {
            let (t1, t2) = ([a, b, c], [a, c, d]);
            for t in [t1, t2] {
                let t = if inward { [t[0], t[2], t[1]] } else { t };
                mesh.triangles.push(t.map(|v| base + v));
            }
        }
    }

    fn holds(shape: &SharedShape, p: [f64; 3]) -> bool {
        shape.contains_point(&P3::IDENTITY, V3::new(p[0], p[1], p[2]))
    }

    #[test]
    fn a_hollow_box_is_its_walls_and_a_bin_its_four_slabs() {
        let path = Path::new("enclosure.stl");
        let mut hollow = MeshData::default();
        add_box(&mut hollow, [-1.05, -1.05, -0.05], [1.05, 1.05, 1.5], false);
        add_box(&mut hollow, [-1.0, -1.0, 0.0], [1.0, 1.0, 1.45], true);
        assert!(shells_of(&hollow).iter().all(|s| s.closed));
        let shape = obstacle_shape("obstacle \"e\": mesh", path, &hollow).unwrap();
        // The cell inside is free, every wall is solid, nothing outside is.
        assert!(!holds(&shape, [0.0, 0.0, 0.15]) && !holds(&shape, [0.9, -0.9, 1.4]));
        for wall in
            [[1.02, 0.0, 0.7], [-1.02, 0.5, 0.7], [0.0, 1.02, 0.2], [0.3, 0.0, -0.02], [0.0, 0.0, 1.47]]
        {
            assert!(holds(&shape, wall), "{wall:?}");
        }
        assert!(!holds(&shape, [1.1, 0.0, 0.7]));
        assert_eq!(shape.as_compound().unwrap().shapes().len(), 6, "one slab per face of the cavity");

        let mut bin = MeshData::default();
        add_box(&mut bin, [-1.05, -1.05, 0.0], [-1.0, 1.05, 1.0], false);
        add_box(&mut bin, [1.0, -1.05, 0.0], [1.05, 1.05, 1.0], false);
        add_box(&mut bin, [-1.0, -1.05, 0.0], [1.0, -1.0, 1.0], false);
        add_box(&mut bin, [-1.0, 1.0, 0.0], [1.0, 1.05, 1.0], false);
        let shape = obstacle_shape("obstacle \"b\": mesh", path, &bin).unwrap();
        assert_eq!(shape.as_compound().unwrap().shapes().len(), 4);
        assert!(!holds(&shape, [0.0, 0.0, 0.15]) && holds(&shape, [1.02, 0.3, 0.5]));
    }

    #[test]
    fn a_solid_with_two_cavities_is_refused_with_the_file_and_one_shell_read_as_before() {
        let path = Path::new("odd.stl");
        let mut two = MeshData::default();
        add_box(&mut two, [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], false);
        add_box(&mut two, [0.1, 0.1, 0.1], [0.4, 0.4, 0.4], true);
        add_box(&mut two, [0.6, 0.6, 0.6], [0.9, 0.9, 0.9], true);
        let e = obstacle_shape("obstacle \"o\": mesh", path, &two).unwrap_err().to_string();
        assert!(e.contains("odd.stl") && e.contains("two cavities"), "{e}");
        // One shell: as before (its hull).
        let mut one = MeshData::default();
        add_box(&mut one, [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], false);
        let shape = obstacle_shape("obstacle \"o\": mesh", path, &one).unwrap();
        assert!(shape.as_convex_polyhedron().is_some());
    }
}
