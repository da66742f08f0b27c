//! Collada (.dae) collision meshes, which most ROS description packages ship.
//!
//! A document's geometries are read by openrr's mesh-loader (its `<triangles>`, `<polylist>`,
//! `<polygons>` and their inputs); where they are in the link frame is read here, from the
//! visual scene, as assimp places them: every `<instance_geometry>` of the scene's node tree
//! (and of the `<library_nodes>` an `<instance_node>` names), under the product of its nodes'
//! transforms from the root down (`<matrix>`, `<translate>`, `<rotate>`, `<scale>`, each
//! node's in the order written), then scaled by the document's `<unit meter>`. `<up_axis>` is
//! not applied: MoveIt's and RViz's loaders and coal (Pinocchio's) ignore it, because a robot's
//! meshes are drawn in the link frame whatever axis the exporter wrote (assimp alone would turn
//! every `Z_UP` file onto y). A document without a visual scene is its geometries as written.
//!
//! Why not mesh-loader's own placement (0.1.13): it composes a node's transform with its
//! parents' in the reverse order and scales the coordinates but not the nodes' translations by
//! the unit; the geometries are therefore parsed from the document without its visual scenes.

use std::collections::HashMap;

use nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use parry3d_f64::math::Vector as V3;

type Result<T> = std::result::Result<T, String>;

/// A mesh's vertices [m] and triangles (indices into them).
pub type Triangles = (Vec<V3>, Vec<[u32; 3]>);

/// The mesh of the Collada document `text`: every instanced geometry placed, in metres.
///
/// # Errors
/// A document that is not XML or not Collada, a transform that is not numbers, a node
/// instancing a geometry the document does not have, a non-finite vertex.
pub fn read(text: &str) -> Result<Triangles> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not a readable Collada file ({e})"))?;
    let root = doc.root_element();
    if !root.has_tag_name("COLLADA") {
        return Err(format!("not a Collada file (its root element is <{}>)", root.tag_name().name()));
    }
    let unit = unit_of(root)?;
    let geometries = geometries(text, &doc)?;
    let placed = match scene_of(root) {
        Some(scene) => {
            let mut out = Vec::new();
            let library = library_nodes(root);
            walk(scene, &Matrix4::identity(), &library, 0, &mut out)?;
            out
        }
        None => geometries.keys().map(|id| (id.clone(), Matrix4::identity())).collect(),
    };
    let mut mesh: Triangles = (Vec::new(), Vec::new());
    for (id, transform) in placed {
        let g = geometries
            .get(&id)
            .ok_or_else(|| format!("a node instances geometry {id:?}, which it does not have"))?;
        append(&mut mesh, g, &(Matrix4::new_scaling(unit) * transform))?;
    }
    Ok(mesh)
}

/// The document's `<asset><unit meter>` [m] (1 without one).
fn unit_of(root: roxmltree::Node<'_, '_>) -> Result<f64> {
    let meter = root
        .children()
        .filter(|n| n.has_tag_name("asset"))
        .flat_map(|a| a.children())
        .find(|n| n.has_tag_name("unit"))
        .and_then(|n| n.attribute("meter"));
    let Some(meter) = meter else { return Ok(1.0) };
    match meter.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("<unit meter=\"{meter}\"> must be a positive length [m]")),
    }
}

/// Every geometry of the document by id, as mesh-loader reads it from the document without
/// its visual scenes (so that it places none of them).
fn geometries(text: &str, doc: &roxmltree::Document<'_>) -> Result<HashMap<String, mesh_loader::Mesh>> {
    let mut bare = text.to_string();
    let mut scenes: Vec<std::ops::Range<usize>> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("library_visual_scenes"))
        .map(|n| n.range())
        .collect();
    scenes.sort_by_key(|r| std::cmp::Reverse(r.start));
    for r in scenes {
        bare.replace_range(r, "");
    }
    // The parser panics on some malformed documents (an index past its source): a panic is
    // an unreadable file here, not the end of the run.
    let scene = std::panic::catch_unwind(|| mesh_loader::collada::from_str(&bare))
        .map_err(|_| "not a readable Collada file (its parser failed on it)".to_string())?
        .map_err(|e| format!("not a readable Collada file ({e})"))?;
    Ok(scene.meshes.into_iter().map(|m| (m.name.clone(), m)).collect())
}

/// The visual scene the document's `<scene>` instances (else its first), if any.
fn scene_of<'a, 'i>(root: roxmltree::Node<'a, 'i>) -> Option<roxmltree::Node<'a, 'i>> {
    let scenes: Vec<roxmltree::Node<'a, 'i>> = root
        .children()
        .filter(|n| n.has_tag_name("library_visual_scenes"))
        .flat_map(|l| l.children())
        .filter(|n| n.has_tag_name("visual_scene"))
        .collect();
    let wanted = root
        .children()
        .find(|n| n.has_tag_name("scene"))
        .and_then(|s| s.children().find(|n| n.has_tag_name("instance_visual_scene")))
        .and_then(|i| i.attribute("url"))
        .and_then(|u| u.strip_prefix('#'));
    wanted
        .and_then(|id| scenes.iter().copied().find(|s| s.attribute("id") == Some(id)))
        .or(scenes.first().copied())
}

/// The `<library_nodes>` nodes by id, for `<instance_node>`.
fn library_nodes<'a, 'i>(root: roxmltree::Node<'a, 'i>) -> HashMap<&'a str, roxmltree::Node<'a, 'i>> {
    root.children()
        .filter(|n| n.has_tag_name("library_nodes"))
        .flat_map(|l| l.children())
        .filter(|n| n.has_tag_name("node"))
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect()
}

/// Deepest node nesting followed (an `<instance_node>` loop ends here).
const MAX_DEPTH: usize = 64;

/// Collects `(geometry id, transform)` of every `<instance_geometry>` under `node` (a visual
/// scene or a node), `parent` the product of the transforms above it.
fn walk(
    node: roxmltree::Node<'_, '_>,
    parent: &Matrix4<f64>,
    library: &HashMap<&str, roxmltree::Node<'_, '_>>,
    depth: usize,
    out: &mut Vec<(String, Matrix4<f64>)>,
) -> Result<()> {
    if depth > MAX_DEPTH {
        return Err(format!("its nodes nest deeper than {MAX_DEPTH} (an <instance_node> loop?)"));
    }
    let mut here = *parent;
    for child in node.children().filter(roxmltree::Node::is_element) {
        if let Some(m) = transform_of(child)? {
            here *= m;
        }
    }
    for child in node.children().filter(roxmltree::Node::is_element) {
        match child.tag_name().name() {
            "node" => walk(child, &here, library, depth + 1, out)?,
            "instance_geometry" => {
                let url = child.attribute("url").unwrap_or_default();
                out.push((url.strip_prefix('#').unwrap_or(url).to_string(), here));
            }
            "instance_node" => {
                let url = child.attribute("url").unwrap_or_default();
                let id = url.strip_prefix('#').unwrap_or(url);
                let target =
                    library.get(id).ok_or_else(|| format!("<instance_node url=\"{url}\"> names no node"))?;
                walk(*target, &here, library, depth + 1, out)?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// The matrix of a transform element (`None` for an element that is not one).
fn transform_of(e: roxmltree::Node<'_, '_>) -> Result<Option<Matrix4<f64>>> {
    let name = e.tag_name().name();
    if !matches!(name, "matrix" | "translate" | "rotate" | "scale" | "lookat" | "skew") {
        return Ok(None);
    }
    let values: Vec<f64> = e
        .text()
        .unwrap_or_default()
        .split_whitespace()
        .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| format!("<{name}> holds something that is not a finite number"))?;
    let need = |n: usize| {
        if values.len() == n {
            Ok(())
        } else {
            Err(format!("<{name}> needs {n} numbers, has {}", values.len()))
        }
    };
    let m = match name {
        "matrix" => {
            need(16)?;
            Matrix4::from_row_slice(&values)
        }
        "translate" => {
            need(3)?;
            Matrix4::new_translation(&Vector3::new(values[0], values[1], values[2]))
        }
        "rotate" => {
            need(4)?;
            let axis = Unit::try_new(Vector3::new(values[0], values[1], values[2]), 1e-12)
                .ok_or_else(|| "<rotate> has a zero axis".to_string())?;
            Rotation3::from_axis_angle(&axis, values[3].to_radians()).to_homogeneous()
        }
        "scale" => {
            need(3)?;
            Matrix4::new_nonuniform_scaling(&Vector3::new(values[0], values[1], values[2]))
        }
        other => {
            return Err(format!(
                "<{other}> transforms are not read (matrix, translate, rotate and scale are)"
            ));
        }
    };
    Ok(Some(m))
}

/// Appends geometry `g` placed by `transform` to `mesh`, merging coincident vertices (the
/// parser gives three per triangle).
fn append(mesh: &mut Triangles, g: &mesh_loader::Mesh, transform: &Matrix4<f64>) -> Result<()> {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    for face in &g.faces {
        let mut triangle = [0u32; 3];
        for (k, &i) in face.iter().enumerate() {
            let v = *g.vertices.get(i as usize).ok_or_else(|| {
                format!(
                    "not a readable Collada file (geometry {:?} indexes vertex {i} of {})",
                    g.name,
                    g.vertices.len()
                )
            })?;
            let p = transform.transform_point(&nalgebra::Point3::new(v[0].into(), v[1].into(), v[2].into()));
            if !p.iter().all(|c| c.is_finite()) {
                return Err(format!("geometry {:?} has a vertex that is not finite: {v:?}", g.name));
            }
            let next = mesh.0.len() as u32;
            triangle[k] = *index.entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).or_insert_with(|| {
                mesh.0.push(V3::new(p.x, p.y, p.z));
                next
            });
        }
        mesh.1.push(triangle);
    }
    Ok(())
}
