//! The robot's collision geometry as `harness robot` shows it (every link's shapes, the mesh
//! files, the hulls' added volume, the allowed pairs) and the `[collision]` table that
//! `harness robot --write-settings` writes.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use robot::geometry::{GeometryOptions, RobotGeometry, ShapeSource};
use serde_json::{Value, json};

/// The geometry of the URDF at `urdf` for `model`, with the package folders, SRDF and settings
/// file given on the command line; `model`'s link model is fitted to it as a scenario's is
/// (`RobotGeometry::fit_link_model`: the inferred radius, the covering capsules), so that
/// `harness robot` and the scenarios describe the same methods' model.
///
/// # Errors
/// A mesh that cannot be found or read, a bad SRDF or settings table.
pub fn load(
    urdf: &Path,
    model: &mut planner::Model,
    package_paths: &[PathBuf],
    srdf: Option<&Path>,
    settings: Option<&Path>,
) -> anyhow::Result<RobotGeometry> {
    let options = GeometryOptions {
        package_paths: package_paths.to_vec(),
        srdf: srdf.map(Path::to_owned),
        settings_file: settings.map(Path::to_owned),
    };
    let geometry = RobotGeometry::load(urdf, model.chain(), &options)
        .with_context(|| format!("collision geometry of {}", urdf.display()))?;
    if geometry.links.iter().any(robot::geometry::Link::moves) {
        planner::link_fit::fit_link_model(&geometry, model, true);
    }
    Ok(geometry)
}

/// What `harness robot` is asked.
#[derive(Clone, Copy, Debug)]
pub struct RobotArgs<'a> {
    /// The URDF.
    pub urdf: &'a std::path::Path,
    /// Its planner settings file, when not beside it.
    pub settings: Option<&'a std::path::Path>,
    /// Write the settings file beside the URDF.
    pub write_settings: bool,
    /// Folders of package folders, for `package://` meshes.
    pub package_paths: &'a [std::path::PathBuf],
    /// An SRDF to take the allowed pairs from.
    pub srdf: Option<&'a std::path::Path>,
}

/// `harness robot`: the robot as the harness reads it, with its collision geometry (and its
/// settings file written on request, commented where the chain is ambiguous).
///
/// # Errors
/// A URDF or settings file that does not load (exit code 2), a settings file that cannot be
/// written.
pub fn describe_command(args: &RobotArgs<'_>) -> Result<Value, super::Failure> {
    let input = |e: anyhow::Error| (2, e);
    let loaded = super::load_robot_with(args.urdf, args.settings);
    let mut model = match loaded {
        Ok(m) => m,
        Err(e) if args.write_settings => {
            let path = super::robot::write_partial_settings(args.urdf, &e).map_err(input)?;
            eprintln!(
                "wrote {} with the ambiguous keys commented: uncomment one base_link and tip_link pair and run again",
                path.display()
            );
            return Err(input(e));
        }
        Err(e) => return Err(input(e)),
    };
    let geometry = load(args.urdf, &mut model, args.package_paths, args.srdf, args.settings);
    if args.write_settings {
        write_settings_with_pairs(args.urdf, &model, geometry.as_ref()).map_err(input)?;
    }
    let (description, warning) = robot_with_collision(&model, &geometry);
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    Ok(description)
}

/// `harness robot`'s description of `model` (loaded from `urdf`) with its `collision` entry:
/// the geometry's description, or `{"error": ...}` when it cannot be loaded (the error is
/// also returned, for a warning). Also the Python package's `robot`.
pub fn robot_with_collision(
    model: &planner::Model,
    geometry: &anyhow::Result<RobotGeometry>,
) -> (Value, Option<String>) {
    let mut description = super::robot::robot(model);
    let (collision, warning) = match geometry {
        Ok(g) => (describe(g, model), None),
        Err(e) => (json!({ "error": format!("{e:#}") }), Some(format!("{e:#}"))),
    };
    description["collision"] = collision;
    (description, warning)
}

/// The `collision` object of `harness robot`'s JSON.
pub fn describe(geometry: &RobotGeometry, model: &planner::Model) -> Value {
    let links: Vec<Value> = geometry
        .links
        .iter()
        .map(|l| {
            let shapes: Vec<Value> = l.shapes.iter().map(|s| shape_json(&s.source)).collect();
            json!({
                "link": l.name,
                "moves": l.moves(),
                "shapes": shapes,
            })
        })
        .collect();
    let allowed: Vec<Value> =
        geometry.allowed.iter().map(|(a, b, r)| json!({ "links": [a, b], "reason": r.name() })).collect();
    json!({
        "model": "urdf",
        "links": links,
        "mesh_files": geometry.mesh_files().iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "off_chain_joints": geometry.off_chain_joints.iter().map(|(n, v)| json!({ "joint": n, "value": v })).collect::<Vec<_>>(),
        "allowed_pairs": allowed,
        "acm": geometry.acm.to_string(),
        "self_pairs_checked": geometry.self_pairs().count(),
        "body_pairs_checked": geometry.body_pairs().count(),
        "notes": geometry.notes,
        // How far each moving link reaches from the chain's link segments: the methods'
        // capsules of radius link_radius_m cover it when needed_radius_m is not larger, and
        // a covering capsule of its own does otherwise (uncovered_m: what is left, <= 0).
        "capsule_coverage": planner::link_fit::coverage(geometry, model).iter().map(|c| json!({
            "link": c.link,
            "on_chain": c.on_chain,
            "needed_radius_m": c.needed_radius_m,
            "uncovered_m": c.uncovered_m,
        })).collect::<Vec<_>>(),
        // The links the methods see with their own shapes (checked in 3D), because the
        // segments' capsules leave them uncovered.
        "covered_links": model.covers().iter().map(|c| json!({
            "link": c.link,
            "body": model.joints()[c.body].child.link,
            "pieces": c.pieces.len(),
        })).collect::<Vec<_>>(),
        "body_links": geometry.body_obstacles().unwrap_or_default().iter().map(|o| json!({
            "link": o.name,
            "pieces": o.parts.len(),
        })).collect::<Vec<_>>(),
    })
}

/// The `collision` object as `harness robot --pretty` prints it: every link's shapes with what
/// the checks add to them (volume, and the largest gap to the mesh), the methods' model, the
/// allowed pairs' source and the notes.
pub fn pretty(c: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    if let Some(e) = c["error"].as_str() {
        let _ =
            writeln!(o, "\nCollision geometry: not loaded ({e}); the verdict checks the methods' capsules");
        return o;
    }
    let _ = writeln!(
        o,
        "\nCollision geometry (the verdict's; meshes as hulls or convex pieces, pairs nearer than 50 mm measured on the meshes):"
    );
    let _ = writeln!(
        o,
        "    {:<28} {:<6} {:<30} {:>6} {:>10} {:>10}",
        "link", "moves", "shape", "parts", "adds %", "excess mm"
    );
    for l in c["links"].as_array().into_iter().flatten() {
        for s in l["shapes"].as_array().into_iter().flatten() {
            let num = |k: &str| s[k].as_f64().map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
            let _ = writeln!(
                o,
                "    {:<28} {:<6} {:<30} {:>6} {:>10} {:>10}",
                l["link"].as_str().unwrap_or_default(),
                if l["moves"].as_bool() == Some(true) { "yes" } else { "no" },
                s["kind"].as_str().unwrap_or_default(),
                s["parts"].as_u64().map_or_else(|| "-".to_string(), |n| n.to_string()),
                num("shape_adds_percent"),
                num("shape_excess_mm"),
            );
        }
    }
    let names = |k: &str| -> String {
        let v: Vec<&str> = c[k].as_array().into_iter().flatten().filter_map(|e| e["link"].as_str()).collect();
        if v.is_empty() { "none".into() } else { v.join(", ") }
    };
    let _ =
        writeln!(o, "  the robot's body, obstacles of every layout for the methods: {}", names("body_links"));
    let _ = writeln!(
        o,
        "  links the methods see by their own shapes (the capsules leave them uncovered): {}",
        names("covered_links")
    );
    let _ = writeln!(
        o,
        "  allowed pairs: {} ({}); checked: {} self pairs, {} body pairs",
        c["allowed_pairs"].as_array().map_or(0, Vec::len),
        c["acm"].as_str().unwrap_or_default(),
        c["self_pairs_checked"],
        c["body_pairs_checked"]
    );
    for n in c["notes"].as_array().into_iter().flatten().filter_map(Value::as_str) {
        let _ = writeln!(o, "  note: {n}");
    }
    o
}

fn shape_json(source: &ShapeSource) -> Value {
    match source {
        ShapeSource::Primitive(kind) => json!({ "kind": kind }),
        ShapeSource::Mesh {
            filename,
            path,
            vertices,
            hull_vertices,
            mesh_volume_m3,
            hull_volume_m3,
            parts,
            shape_volume_m3,
            excess_m,
        } => json!({
            "kind": if *parts > 1 { "mesh (convex decomposition)" } else { "mesh (convex hull)" },
            "filename": filename,
            "file": path.display().to_string(),
            "vertices": vertices,
            "hull_vertices": hull_vertices,
            "parts": parts,
            "mesh_volume_cm3": mesh_volume_m3.map(|v| v * 1e6),
            "hull_volume_cm3": hull_volume_m3 * 1e6,
            "shape_volume_cm3": shape_volume_m3 * 1e6,
            "shape_adds_percent": mesh_volume_m3.map(|v| 100.0 * (shape_volume_m3 / v - 1.0)),
            // How far beyond the mesh the convex checks see it (its largest gap to the mesh):
            // the verdict measures pairs nearer than 50 mm on the mesh itself.
            "shape_excess_mm": excess_m * 1e3,
        }),
    }
}

/// `harness robot --write-settings`: a new settings file with what was inferred and, when the
/// geometry loaded, the allowed pairs; an existing file gets the pairs it lacks and keeps
/// everything else. Says on stderr what it wrote.
///
/// # Errors
/// An existing file that already lists pairs, or whose pairs cannot be computed (the
/// geometry did not load: its error is given); a file that cannot be written.
pub fn write_settings_with_pairs(
    urdf: &Path,
    model: &planner::Model,
    geometry: Result<&RobotGeometry, &anyhow::Error>,
) -> anyhow::Result<()> {
    let path = robot::settings::settings_path_for(urdf);
    if !path.exists() {
        super::robot::write_settings(urdf, model)?;
        match geometry {
            Ok(g) => write_allowed(&path, g)?,
            Err(e) => eprintln!("warning: {} has no [collision] allowed: {e:#}", path.display()),
        }
    } else {
        let g = geometry.map_err(|e| {
            anyhow::anyhow!(
                "{}: exists; not overwritten, and its allowed pairs cannot be computed: {e:#}",
                path.display()
            )
        })?;
        write_allowed(&path, g)?;
    }
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Adds the allowed pairs to the settings file `path` as its `[collision] allowed` (a new
/// file, a file without them, or one whose `[collision]` table has other keys); refuses when
/// the file already lists pairs.
///
/// # Errors
/// A file that already has `allowed`, or that cannot be read or written.
pub fn write_allowed(path: &Path, geometry: &RobotGeometry) -> anyhow::Result<()> {
    let text = if path.exists() {
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?
    } else {
        String::new()
    };
    let mut in_collision = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            in_collision = line == "[collision]";
        } else if in_collision && line.starts_with("allowed") {
            bail!(
                "{}: [collision] allowed exists; not overwritten (remove it to compute the pairs again)",
                path.display()
            );
        }
    }
    let block = format!(
        "# The pairs of links allowed to touch (never checked), computed as MoveIt's Setup Assistant\n\
         # does: {}.\n{}",
        geometry.allowed.summary(),
        geometry.allowed.to_toml()
    );
    let new = match text.lines().position(|l| l.trim() == "[collision]") {
        Some(at) => {
            let mut lines: Vec<&str> = text.lines().collect();
            lines.insert(at + 1, block.trim_end());
            lines.join("\n") + "\n"
        }
        None => format!(
            "{text}{}\n[collision]\n{block}",
            if text.is_empty() || text.ends_with('\n') { "" } else { "\n" }
        ),
    };
    std::fs::write(path, new).with_context(|| format!("cannot write {}", path.display()))
}
