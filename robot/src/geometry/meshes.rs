//! Mesh files of a URDF's `<collision>` elements: where they are (ROS's rules for
//! `package://`), what is in them (STL with stl_io, OBJ with tobj) and their convex hulls
//! (parry).

use std::path::{Path, PathBuf};

use parry3d_f64::math::Vector as V3;

use crate::error::{Error, Result};

/// Where mesh files are looked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshSearch {
    /// The URDF's folder: relative mesh paths start here.
    pub urdf_dir: PathBuf,
    /// Folders that hold package folders (`[robot] package_paths`, then `ROS_PACKAGE_PATH`).
    pub package_paths: Vec<PathBuf>,
}

impl MeshSearch {
    /// The search of a URDF at `urdf` with the user's package folders, followed by the
    /// entries of `ROS_PACKAGE_PATH` (as ROS resolves `package://`).
    pub fn new(urdf: &Path, package_paths: &[PathBuf]) -> Self {
        let mut paths = package_paths.to_vec();
        if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
            paths.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
        }
        Self { urdf_dir: urdf.parent().map(Path::to_owned).unwrap_or_default(), package_paths: paths }
    }

    /// The file `filename` (as the URDF writes it) names, or an error naming the link, the
    /// file and every folder searched.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when no candidate exists.
    pub fn resolve(&self, link: &str, filename: &str) -> Result<PathBuf> {
        let candidates = self.candidates(filename);
        if let Some(found) = candidates.iter().find(|p| p.is_file()) {
            return Ok(found.clone());
        }
        // Something is there but no file (a directory, a device, a FIFO, a loop of links):
        // the read says what it is, rather than "not found".
        let there = |p: &&PathBuf| {
            p.symlink_metadata().is_ok()
                && !matches!(std::fs::metadata(p), Err(e) if e.kind() == std::io::ErrorKind::NotFound)
        };
        if let Some(found) = candidates.iter().find(there) {
            return Ok(found.clone());
        }
        let searched: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
        let hint = if filename.starts_with("package://") {
            " (name the folder that holds the package folder in [robot] package_paths, or in ROS_PACKAGE_PATH; or [robot] collision = \"capsules\")"
        } else {
            ""
        };
        Err(Error::InvalidInput {
            what: format!(
                "link {link}: collision mesh {filename:?} not found; searched {}{hint}",
                if searched.is_empty() {
                    "no folder (no package path is given)".to_string()
                } else {
                    searched.join(", ")
                }
            ),
        })
    }

    /// Every path `filename` may be, in the order they are tried.
    fn candidates(&self, filename: &str) -> Vec<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, inside) = rest.split_once('/').unwrap_or((rest, ""));
            let mut out = Vec::new();
            for folder in &self.package_paths {
                out.push(folder.join(package).join(inside));
                // A ROS_PACKAGE_PATH entry may be the package folder itself.
                if folder.file_name().is_some_and(|n| n == package) {
                    out.push(folder.join(inside));
                }
            }
            out
        } else if let Some(path) = filename.strip_prefix("file://") {
            vec![PathBuf::from(path)]
        } else if Path::new(filename).is_absolute() {
            vec![PathBuf::from(filename)]
        } else {
            vec![self.urdf_dir.join(filename)]
        }
    }
}

/// A mesh's points and triangles as read, scaled.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertices [m], in the mesh's frame, scaled.
    pub vertices: Vec<V3>,
    /// Triangles (indices into `vertices`).
    pub triangles: Vec<[u32; 3]>,
}

/// The signed volume [m^3] `triangles` of `vertices` enclose, by the divergence theorem:
/// positive when they face outward, negative for an inward-facing shell (a cavity); exact for
/// a closed, consistently oriented surface, an estimate for an open one.
pub fn signed_volume_m3(vertices: &[V3], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

impl MeshData {
    /// The enclosed volume [m^3] by the divergence theorem (exact for a closed, consistently
    /// oriented mesh; an open mesh's is an estimate), `None` when it comes out not positive.
    pub fn volume_m3(&self) -> Option<f64> {
        let v = signed_volume_m3(&self.vertices, &self.triangles);
        (v.abs() > 0.0).then_some(v.abs())
    }
}

/// The farthest a mesh vertex may lie from its mesh's origin [m].
pub const MESH_EXTENT_M: f64 = 100.0;

/// Why `bytes`, read as a binary STL (80-byte header, a triangle count, 50 bytes per
/// triangle), cannot be one: its size is not what its count says. `None` for a text STL
/// (`solid` and a `facet` early on) and for a consistent binary one.
fn binary_stl_mismatch(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(1024)];
    let text = head.starts_with(b"solid") && head.windows(5).any(|w| w.eq_ignore_ascii_case(b"facet"));
    if text {
        return None;
    }
    if bytes.len() < 84 {
        return Some(format!(
            "{} bytes: a binary STL has at least 84 (its header and triangle count)",
            bytes.len()
        ));
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let expected = 84 + 50 * count;
    (bytes.len() as u64 != expected).then(|| {
        format!(
            "a binary STL whose header says {count} triangles ({expected} bytes) but the file has {} bytes: truncated, padded or not an STL",
            bytes.len()
        )
    })
}

/// Reads the mesh at `path` (STL, OBJ or Collada, by extension) and scales it; `what` begins an error
/// message (`link L: collision mesh`, `obstacle "O": mesh`).
///
/// # Errors
/// [`Error::InvalidInput`] naming `what` and the file for another format, an unreadable file
/// or an empty mesh.
///
/// A binary STL whose triangle count disagrees with its size is said so (stl_io's own words
/// were "failed to fill whole buffer").
pub fn read_mesh(what: &str, path: &Path, scale: [f64; 3]) -> Result<MeshData> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let fail = |why: String| Error::InvalidInput { what: format!("{what} {}: {why}", path.display()) };
    if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        return Err(fail(format!("scale {scale:?} must be three finite, non-zero factors")));
    }
    // Bounded and checked first: a FIFO or a device given as a mesh is refused, not read.
    let bytes =
        crate::files::read_bounded(path, crate::files::MESH_LIMIT).map_err(|e| fail(e.to_string()))?;
    let mut mesh = match ext.as_str() {
        "stl" => {
            if let Some(why) = binary_stl_mismatch(&bytes) {
                return Err(fail(why));
            }
            let m = stl_io::read_stl(&mut std::io::Cursor::new(&bytes))
                .map_err(|e| fail(format!("not a readable STL file ({e})")))?;
            let vertices =
                m.vertices.iter().map(|v| V3::new(v[0].into(), v[1].into(), v[2].into())).collect();
            let triangles = m.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
            MeshData { vertices, triangles }
        }
        "obj" => {
            let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
            // Materials are not read (the checks need the shape only).
            let (models, _) = tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .map_err(|e| fail(format!("not a readable OBJ file ({e})")))?;
            let mut out = MeshData::default();
            for m in models {
                let base = out.vertices.len() as u32;
                out.vertices.extend(
                    m.mesh.positions.chunks_exact(3).map(|p| V3::new(p[0].into(), p[1].into(), p[2].into())),
                );
                out.triangles
                    .extend(m.mesh.indices.chunks_exact(3).map(|t| [t[0] + base, t[1] + base, t[2] + base]));
            }
            out
        }
        "dae" => {
            let (vertices, triangles) =
                super::collada::read(&String::from_utf8_lossy(&bytes)).map_err(fail)?;
            MeshData { vertices, triangles }
        }
        other => {
            return Err(fail(format!(
                "format {:?} is not read (STL, OBJ and Collada are): convert it, or keep the capsule model with [robot] collision = \"capsules\"",
                if other.is_empty() { "(none)".to_string() } else { format!(".{other}") }
            )));
        }
    };
    if mesh.vertices.is_empty() {
        // Readers keep only the vertices of faces: a file of points alone comes out empty.
        return Err(fail("the mesh has no faces (triangles), or no vertices in them".into()));
    }
    if mesh.triangles.is_empty() {
        return Err(fail(format!("the mesh has {} vertices but no faces (triangles)", mesh.vertices.len())));
    }
    let s = V3::new(scale[0], scale[1], scale[2]);
    for v in &mut mesh.vertices {
        *v *= s;
    }
    // A vertex that is not a number, or farther than any robot or work cell reaches, is a
    // broken file or a unit error: refused here rather than called flat, or loaded as a
    // kilometre-wide hull.
    if let Some((i, v)) = mesh.vertices.iter().enumerate().find(|(_, v)| !(v.length() <= MESH_EXTENT_M)) {
        let why = if v.is_finite() {
            format!("more than {MESH_EXTENT_M} m from the mesh's origin")
        } else {
            "not a finite number".to_string()
        };
        // Short even for a 1e38: a number of forty digits says nothing more.
        let short = |c: f64| if c.abs() < 1e6 { format!("{c}") } else { format!("{c:.3e}") };
        return Err(fail(format!(
            "vertex {i} is at [{}, {}, {}] m (after the scale), {why}: check the file's units and the scale",
            short(v.x),
            short(v.y),
            short(v.z)
        )));
    }
    if scale.iter().product::<f64>() < 0.0 {
        // A mirroring scale turns the triangles inside out; the volume's sign says so.
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Collada document of two boxes in millimetres (`<unit meter="0.001">`), `Y_UP`, each
    /// geometry placed by its node: one translated by (10, 20, 30) mm, the other turned a
    /// quarter about z inside a parent node translated by (0, 30, 500) mm (which does not
    /// commute with the turn: the order of the two is seen).
    fn two_boxes(up: &str) -> String {
        let geometry = |id: &str, size: [u32; 3]| {
            let mut p = String::new();
            for i in 0..8 {
                let c = [i & 1, (i >> 1) & 1, (i >> 2) & 1];
                p.push_str(&format!("{} {} {} ", c[0] * size[0], c[1] * size[1], c[2] * size[2]));
            }
            format!(
                "<geometry id=\"{id}\"><mesh><source id=\"{id}-p\"><float_array id=\"{id}-a\" count=\"24\">{p}</float_array>\
                 <technique_common><accessor source=\"#{id}-a\" count=\"8\" stride=\"3\"><param name=\"X\" type=\"float\"/>\
                 <param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor></technique_common></source>\
                 <vertices id=\"{id}-v\"><input semantic=\"POSITION\" source=\"#{id}-p\"/></vertices>\
                 <triangles count=\"12\"><input semantic=\"VERTEX\" source=\"#{id}-v\" offset=\"0\"/>\
                 <p>0 2 1 1 2 3 4 5 6 5 7 6 0 1 4 1 5 4 2 6 3 3 6 7 0 4 2 2 4 6 1 3 5 3 7 5</p></triangles></mesh></geometry>"
            )
        };
        format!(
            "<?xml version=\"1.0\"?><COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\
             <asset><unit name=\"millimeter\" meter=\"0.001\"/><up_axis>{up}</up_axis></asset>\
             <library_geometries>{}{}</library_geometries>\
             <library_visual_scenes><visual_scene id=\"s\">\
             <node id=\"a\"><matrix>1 0 0 10 0 1 0 20 0 0 1 30 0 0 0 1</matrix><instance_geometry url=\"#ga\"/></node>\
             <node id=\"p\"><translate>0 30 500</translate><node id=\"b\"><rotate>0 0 1 90</rotate>\
             <instance_geometry url=\"#gb\"/></node></node>\
             </visual_scene></library_visual_scenes><scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>",
            geometry("ga", [100, 200, 300]),
            geometry("gb", [40, 20, 10])
        )
    }

    #[test]
    fn a_collada_document_is_every_geometry_placed_by_its_node_in_metres_whatever_its_up_axis() {
        let dir = std::env::temp_dir().join(format!("collada-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut read = Vec::new();
        for up in ["Y_UP", "Z_UP"] {
            let path = dir.join(format!("boxes_{up}.DAE"));
            std::fs::write(&path, two_boxes(up)).unwrap();
            read.push(read_mesh("test", &path, [1.0, 1.0, 2.0]).unwrap());
        }
        let mesh = &read[0];
        // 8 + 8 corners, merged from the parser's three per triangle; 24 triangles.
        assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (16, 24));
        let bounds = |range: std::ops::Range<usize>| {
            let v = &mesh.vertices[range];
            let lo = v.iter().fold(V3::splat(f64::INFINITY), |a, p| a.min(*p));
            let hi = v.iter().fold(V3::splat(f64::NEG_INFINITY), |a, p| a.max(*p));
            (lo, hi)
        };
        let close = |a: V3, b: [f64; 3]| (a - V3::from_array(b)).length() < 1e-6;
        // The first box: translated, in metres, z scaled by the URDF's 2.
        let (lo, hi) = bounds(0..8);
        assert!(close(lo, [0.01, 0.02, 0.06]) && close(hi, [0.11, 0.22, 0.66]), "{lo} {hi}");
        // The second: turned a quarter about z (x -> y, y -> -x), then shifted by its parent.
        let (lo, hi) = bounds(8..16);
        assert!(close(lo, [-0.02, 0.03, 1.0]) && close(hi, [0.0, 0.07, 1.02]), "{lo} {hi}");
        // The up axis changes nothing: the link frame is the document's frame.
        assert_eq!(read[0], read[1]);
        // Every geometry's volume, in cubic metres.
        let v = mesh.volume_m3().unwrap();
        assert!((v - 2.0 * (0.1 * 0.2 * 0.3 + 0.04 * 0.02 * 0.01)).abs() < 1e-9, "{v}");
        // A document that is not Collada is named as unreadable.
        std::fs::write(dir.join("bad.dae"), "<COLLADA version=\"1.4.1\"><library_geometries>").unwrap();
        let err =
            read_mesh("link x: collision mesh", &dir.join("bad.dae"), [1.0; 3]).unwrap_err().to_string();
        assert!(
            err.contains("link x: collision mesh") && err.contains("not a readable Collada file"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Issue 53: a NaN or a 3e38 m vertex, a 1e30 or NaN scale were "flat or degenerate" or
    /// loaded as a hull of that size; each is refused naming the vertex or the scale.
    #[test]
    fn vertices_that_are_not_numbers_or_too_far_and_bad_scales_are_refused() {
        let dir = std::env::temp_dir().join(format!("mesh-bounds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let obj = |name: &str, far: &str| {
            let path = dir.join(name);
            std::fs::write(
                &path,
                format!("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv {far} 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"),
            )
            .unwrap();
            path
        };
        for (name, far, scale, expect) in [
            ("nan.obj", "nan", [1.0; 3], "vertex 3 is at [NaN"),
            ("far.obj", "3e38", [1.0; 3], "more than 100 m"),
            ("scaled.obj", "0", [1e30, 1.0, 1.0], "more than 100 m"),
            ("nan_scale.obj", "0", [f64::NAN, 1.0, 1.0], "must be three finite"),
        ] {
            let e = read_mesh("obstacle \"o\": mesh", &obj(name, far), scale).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains(expect), "{name}: {e}");
        }
        assert_eq!(read_mesh("ok", &obj("ok.obj", "0"), [1.0; 3]).unwrap().vertices.len(), 4);
        std::fs::remove_dir_all(&dir).ok();
    }
}
