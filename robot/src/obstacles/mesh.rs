//! Obstacles from mesh files (`[[meshes]]` in a layout table): a workpiece, a fixture, a
//! scanned cell. The verdict and the physics use the mesh as the robot's meshes are used
//! (its convex hull, or convex pieces where the hull adds more than half a closed mesh's
//! volume: [`crate::geometry::solid_of`]), each closed shell of a mesh of several as a solid of
//! its own and a cavity as free space (a bin's walls, an enclosure:
//! [`crate::geometry::shells`]); the methods, which reason about boxes, get each
//! piece's bounding box in the mesh's frame (larger than the piece: the methods stay clear of
//! more than the verdict measures, never less).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use parry3d_f64::math::Pose as P3;
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};

use super::{Obstacle, Part, finite, pose_of, rotation};

/// A mesh obstacle as written in a layout table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Name used in reports (its pieces are `NAME/1`, `NAME/2`, ... when it has several).
    pub name: String,
    /// The STL or OBJ file; relative to the scenario or obstacle file that names it (made
    /// absolute at load: [`super::LayoutSpec::resolve_files`]).
    pub file: PathBuf,
    /// Where the mesh's origin goes, in the robot base frame [m].
    pub centre_m: [f64; 3],
    /// The mesh's orientation, roll-pitch-yaw as in URDF [rad] (default 0).
    #[serde(default)]
    pub rpy_rad: [f64; 3],
    /// Scale along the mesh's x, y, z (default 1; 0.001 for a mesh in mm).
    #[serde(default = "unit_scale")]
    pub scale: [f64; 3],
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl MeshSpec {
    /// The obstacle: one part per convex piece, each with its bounding box in the mesh's frame.
    ///
    /// # Errors
    /// A message naming the obstacle and key for non-finite values or a zero scale, and the
    /// file for a mesh that cannot be read or has no solid hull.
    pub fn build(&self) -> Result<Obstacle, String> {
        let n = &self.name;
        finite(n, "centre_m", &self.centre_m)?;
        finite(n, "rpy_rad", &self.rpy_rad)?;
        finite(n, "scale", &self.scale)?;
        if self.scale.contains(&0.0) {
            return Err(format!("obstacle {n:?}: `scale` must not be zero, got {:?}", self.scale));
        }
        let what = format!("obstacle {n:?}: mesh");
        let mesh =
            crate::geometry::meshes::read_mesh(&what, &self.file, self.scale).map_err(|e| e.to_string())?;
        let shape =
            crate::geometry::shells::obstacle_shape(&what, &self.file, &mesh).map_err(|e| e.to_string())?;
        let pieces: Vec<(P3, SharedShape)> = match shape.as_compound() {
            Some(c) => c.shapes().iter().map(|(p, s)| (*p, s.clone())).collect(),
            None => vec![(P3::IDENTITY, shape.clone())],
        };
        let r = rotation(self.rpy_rad);
        let c = Vector3::from(self.centre_m);
        let world = pose_of(&c, &r);
        let several = pieces.len() > 1;
        let parts = pieces
            .into_iter()
            .enumerate()
            .map(|(k, (local, shape))| {
                let name = if several { format!("{n}/{}", k + 1) } else { n.clone() };
                Part::convex_piece(name, shape, world * local, r)
            })
            .collect::<Result<Vec<Part>, String>>()
            .map_err(|e| format!("obstacle {n:?}: {e}"))?;
        Ok(Obstacle { name: n.clone(), parts, body_link: false })
    }
}

impl super::LayoutSpec {
    /// Makes every mesh file relative to `dir` (the folder of the file that names it)
    /// absolute, so that the layout keeps its meshes wherever it is built or written.
    pub fn resolve_files(&mut self, dir: &Path) {
        for m in &mut self.meshes {
            if m.file.is_relative() {
                let joined = dir.join(&m.file);
                m.file = std::path::absolute(&joined).unwrap_or(joined);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use parry3d_f64::math::Vector as V3;

    use super::*;

    /// A unit-cube OBJ at the origin (corners 0..1), written to a temporary file.
    fn cube_obj(dir: &Path) -> PathBuf {
        let mut text = String::new();
        for i in 0..8 {
            text.push_str(&format!("v {} {} {}\n", i & 1, (i >> 1) & 1, (i >> 2) & 1));
        }
        for f in ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"] {
            text.push_str(&format!("f {f}\n"));
        }
        let path = dir.join("cube.obj");
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_mesh_cube_is_the_box_it_describes() {
        let dir = std::env::temp_dir().join(format!("mesh-obstacle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let spec = MeshSpec {
            name: "cube".into(),
            file: cube_obj(&dir),
            centre_m: [0.5, 0.0, 0.2],
            rpy_rad: [0.0, 0.0, 0.3],
            scale: [0.2, 0.1, 0.4],
        };
        let o = spec.build().unwrap();
        assert_eq!(o.parts.len(), 1);
        let p = &o.parts[0];
        assert!(p.is_mesh_piece());
        // The box holds the scaled cube: centre at the mesh origin plus half its size, turned.
        let expected = Vector3::new(0.5, 0.0, 0.2) + rotation([0.0, 0.0, 0.3]) * Vector3::new(0.1, 0.05, 0.2);
        assert!((p.centre - expected).norm() < 1e-12, "{}", p.centre);
        assert!((p.half_extents - Vector3::new(0.1, 0.05, 0.2)).norm() < 1e-12);
        // The piece and its box are the same solid: equal distances from a point outside.
        let ball = parry3d_f64::shape::Ball::new(0.01);
        let at = P3::from_translation(V3::new(0.9, 0.3, 0.5));
        let (pose, shape) = p.shape();
        let d_shape = parry3d_f64::query::distance(&at, &ball, pose, shape.as_ref()).unwrap().distance;
        let (bp, cuboid) = p.parry();
        let d_box = parry3d_f64::query::distance(&at, &ball, &bp, &cuboid).unwrap().distance;
        assert!((d_shape - d_box).abs() < 1e-9, "{d_shape} vs {d_box}");
        let missing = MeshSpec { file: dir.join("nope.stl"), ..spec };
        let err = missing.build().unwrap_err();
        assert!(err.contains("\"cube\"") && err.contains("nope.stl"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
