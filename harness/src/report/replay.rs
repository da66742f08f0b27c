//! The 3D replay page of one table (scenario, layout, plant, step period): a static HTML file
//! with its data inline (the chain's joint frames and link capsules, the obstacles, the circle,
//! every method's joint angles at 20 Hz) and two classic scripts beside the report, the
//! vendored three.js bundle and `replay.js`, so that it works from `file://` without network.
//! Forward kinematics runs in the page (`replay_fk.js`, held against `harness fk` in a test).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use serde_json::{Value, json};

use super::pages::TableView;
use crate::scenario::Scenario;

/// The vendored three.js bundle (three 0.170.0 with OrbitControls; `scripts/vendor_three.sh`).
pub const THREE_BUNDLE: &str = include_str!("../../assets/vendor/three/three-replay.min.js");
/// three.js's licence, shipped beside the bundle.
pub const THREE_LICENSE: &str = include_str!("../../assets/vendor/three/LICENSE");
/// The viewer.
pub const REPLAY_JS: &str = include_str!("../../assets/replay.js");
/// Forward kinematics of the page.
pub const REPLAY_FK_JS: &str = include_str!("../../assets/replay_fk.js");

/// Writes the scripts every replay page loads into `out/assets/`.
///
/// # Errors
/// I/O errors.
pub fn write_assets(out: &Path) -> anyhow::Result<()> {
    let dir = out.join("assets");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (name, text) in [
        ("three-replay.min.js", THREE_BUNDLE),
        ("three-LICENSE.txt", THREE_LICENSE),
        ("replay.js", REPLAY_JS),
        ("replay_fk.js", REPLAY_FK_JS),
    ] {
        std::fs::write(dir.join(name), text)
            .with_context(|| format!("cannot write {}", dir.join(name).display()))?;
    }
    Ok(())
}

/// `json` gzipped and in base64, as a page carries its data (`replay.js` inflates it with the
/// browser's DecompressionStream): lossless, and base64 holds no `</script>`.
fn packed(json: &str) -> anyhow::Result<String> {
    use base64::Engine as _;
    let gz = crate::sweep::store::gzip(json, flate2::Compression::best())?;
    Ok(base64::engine::general_purpose::STANDARD.encode(gz))
}

/// The data a replay page carries (`window.REPLAY_GZIP`, or an earlier page's plain
/// `window.REPLAY`), as JSON: what the page draws, for checks and tools.
///
/// # Errors
/// A page without the data, or data that does not inflate to JSON.
pub fn page_data(html: &str) -> anyhow::Result<Value> {
    use base64::Engine as _;
    if let Some(rest) = html.split("window.REPLAY_GZIP = \"").nth(1) {
        let b64 = rest.split('"').next().unwrap_or_default();
        let bytes = base64::engine::general_purpose::STANDARD.decode(b64)?;
        return Ok(serde_json::from_str(&crate::sweep::store::gunzip(
            &bytes,
            1 << 30,
            "replay page's data",
        )?)?);
    }
    let rest = html.split("window.REPLAY = ").nth(1).context("no replay data in the page")?;
    let json = rest.split(";</script>").next().unwrap_or_default().replace("<\\/", "</");
    Ok(serde_json::from_str(&json)?)
}

/// Resolution of the joint angles in a page [rad] (10 um at a metre of reach).
pub const Q_UNIT_RAD: f64 = 1e-5;
/// Resolution of the errors in a page [mm].
pub const ERR_UNIT_MM: f64 = 1e-4;

fn round(v: f64, decimals: i32) -> f64 {
    let s = 10f64.powi(decimals);
    (v * s).round() / s
}

/// Vertices as a flat list, to 10 um.
fn flat_vertices(v: &[parry3d_f64::math::Vector]) -> Value {
    json!(v.iter().flat_map(|p| [round(p.x, 5), round(p.y, 5), round(p.z, 5)]).collect::<Vec<f64>>())
}

/// A pose as the page reads it: 4x4, row-major.
fn matrix(p: &planner::Pose) -> Vec<f64> {
    let h = p.to_homogeneous();
    (0..4).flat_map(|r| (0..4).map(move |c| h[(r, c)])).collect()
}

/// The robot's collision shapes as the page draws them (what the verdict checks): each with
/// its link, the body it moves with (`null`: fixed in the base frame), its frame in that
/// body (or the base) and its triangles.
fn shapes_json(geometry: &robot::geometry::RobotGeometry) -> Vec<Value> {
    let mut out = Vec::new();
    for link in &geometry.links {
        let body = match link.anchor {
            robot::geometry::Anchor::Body(k) => json!(k),
            robot::geometry::Anchor::Base => Value::Null,
        };
        for s in &link.shapes {
            let Some((v, i)) = robot::geometry::triangles::triangles(&s.shape) else { continue };
            out.push(json!({
                "link": link.name,
                "body": body,
                "pose": matrix(&(link.anchor_from_link * s.link_from_shape)),
                "vertices": flat_vertices(&v),
                "indices": i.concat(),
            }));
        }
    }
    out
}

/// The chain as the page's forward kinematics reads it: every joint's frame in its parent body
/// (4x4, row-major) and axis, the tip's frame in the last body, the link capsules, and the
/// robot's collision shapes when the verdict checks them (`shapes`; the page then draws
/// those).
pub fn chain_json(sc: &Scenario) -> Value {
    let chain = sc.model.chain();
    json!({
        "shapes": sc.geometry.as_deref().map(shapes_json),
        "joints": chain.joints.iter().map(|j| json!({
            "name": j.name,
            "origin": matrix(&j.parent_from_joint),
            "axis": [j.axis.x, j.axis.y, j.axis.z],
            "prismatic": j.joint_type == planner::JointType::Prismatic,
        })).collect::<Vec<_>>(),
        "tip": matrix(&chain.last_body_from_tip),
        "radius": sc.model.link_radius_m(),
        "segments": chain.link_segments().iter().map(|s| json!({
            "body": s.body,
            "start": [s.start_body.x, s.start_body.y, s.start_body.z],
            "end": [s.end_body.x, s.end_body.y, s.end_body.z],
        })).collect::<Vec<_>>(),
    })
}

/// The layout's obstacle parts as the page draws them: each box by its centre, rotation and
/// half extents, a mesh piece by its own triangles (not the box the methods see).
fn obstacles_json(sc: &Scenario, layout: &str) -> Vec<Value> {
    sc.layouts
        .get(layout)
        .into_iter()
        .flatten()
        .flat_map(|o| o.parts.iter())
        .map(|p| {
            let mut part = json!({
                "name": p.name,
                "centre": [p.centre.x, p.centre.y, p.centre.z],
                "rotation": (0..3).flat_map(|r| (0..3).map(move |c| p.rotation[(r, c)])).collect::<Vec<f64>>(),
                "half_extents": [p.half_extents.x, p.half_extents.y, p.half_extents.z],
            });
            // A mesh piece is drawn as itself, not as the box the methods see.
            if p.is_mesh_piece() {
                let (pose, shape) = p.shape();
                if let Some((v, i)) = robot::geometry::triangles::triangles(shape) {
                    let placed: Vec<_> = v.iter().map(|x| pose * *x).collect();
                    part["vertices"] = flat_vertices(&placed);
                    part["indices"] = json!(i.concat());
                }
            }
            part
        })
        .collect()
}

/// The task path as the page draws it: 180 points along it (by time) and the teaching points,
/// rounded to the micrometre.
fn path_points(sc: &Scenario) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let path = &sc.task_path;
    let duration = path.duration_s();
    let at = |t: f64| {
        let x = path.sample(t).pose.translation.vector;
        [round(x.x, 6), round(x.y, 6), round(x.z, 6)]
    };
    // A closed path's loop closes itself; an open one ends at its end.
    let last = if path.closed() { 179 } else { 180 };
    let ring = (0..=last).map(|k| at(duration * k as f64 / 180.0)).collect();
    let teaching = path.teaching_times(sc.first_task().teaching_points).iter().map(|t| at(*t)).collect();
    (ring, teaching)
}

/// Writes the page to `out/<file>`; `assets` is the relative path from the page to
/// `out/assets/`, `report` the one to the report's index.html when the page belongs to one
/// (a `harness scene` page stands alone, and a link back would lead nowhere).
///
/// # Errors
/// I/O errors.
pub fn write_page(
    out: &Path,
    file: &str,
    assets: &str,
    report: Option<&str>,
    page: &TableView<'_>,
) -> anyhow::Result<()> {
    let sc = page.scenario;
    let obstacles = obstacles_json(sc, page.layout);
    let circle = &sc.task_path;
    let (ring, teaching) = path_points(sc);
    // The shortest series sets the frames (all runs of a table share the circle).
    let frames = page.runs.iter().map(|(_, s)| s.t.len()).min().unwrap_or(0);
    let t: Vec<f64> = page
        .runs
        .first()
        .map_or_else(Vec::new, |(_, s)| s.t[..frames].iter().map(|v| round(*v, 3)).collect());
    // Joint angles as whole multiples of 1e-5 rad, each frame the difference from the one
    // before (the first absolute): a third of the bytes of plain decimals; errors in 1e-4 mm.
    let methods: Vec<Value> = page
        .runs
        .iter()
        .map(|(label, s)| {
            let mut last = [0i64; planner::DOF];
            let mut deltas = Vec::with_capacity(frames * planner::DOF);
            for q in &s.q[..frames] {
                for j in 0..planner::DOF {
                    let v = (q[j] / Q_UNIT_RAD).round() as i64;
                    deltas.push(v - last[j]);
                    last[j] = v;
                }
            }
            json!({
                "label": label,
                "q_delta": deltas,
                "err": s.err_mm[..frames].iter().map(|v| (v / ERR_UNIT_MM).round() as i64).collect::<Vec<_>>(),
            })
        })
        .collect();
    let centre = circle.centre();
    let mut data = json!({
        "title": page.title,
        "chain": chain_json(sc),
        "obstacles": obstacles,
        "circle": ring,
        "centre": [centre.x, centre.y, centre.z],
        "teaching_points": teaching,
        "t": t,
        "q_unit_rad": Q_UNIT_RAD,
        "err_unit_mm": ERR_UNIT_MM,
        "methods": methods,
    });
    // Only an open path says so: a circle's page is as it was.
    if !circle.closed() {
        data["closed"] = json!(false);
    }
    let back = report.map_or_else(String::new, |r| format!("<a href=\"{r}\">&larr; report</a> &middot; "));
    let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n<style>\n\
         body {{ font-family: sans-serif; margin: 0; display: flex; flex-direction: column; height: 100vh; }}\n\
         header {{ padding: 0.5em 1em; background: #eee; }}\n\
         #view {{ flex: 1; width: 100%; min-height: 0; display: block; }}\n\
         .controls {{ display: flex; gap: 1em; align-items: center; flex-wrap: wrap; padding: 0.5em 1em; }}\n\
         #time {{ flex: 1; min-width: 300px; }}\n\
         </style>\n</head>\n<body>\n<header>{back}<strong>{title}</strong><br>\
         {arms}; obstacles brown; the target circle and its teaching points black; one tool trace per method. Drag to orbit, scroll to zoom.<br><span id=\"readout\"></span></header>\n\
         <canvas id=\"view\"></canvas>\n<div class=\"controls\">\n<button id=\"play\">play</button>\n\
         <label>speed <select id=\"speed\"><option value=\"1\">1x</option><option value=\"5\">5x</option><option value=\"10\" selected>10x</option><option value=\"30\">30x</option></select></label>\n\
         <input id=\"time\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\" aria-label=\"time\">\n\
         <label>method <select id=\"method\"><option value=\"all\">all (ghosts)</option></select></label>\n</div>\n\
         <script>window.REPLAY_GZIP = \"{data}\";</script>\n\
         <script src=\"{assets}/three-replay.min.js\"></script>\n<script src=\"{assets}/replay_fk.js\"></script>\n<script src=\"{assets}/replay.js\"></script>\n\
         </body>\n</html>\n",
        title = esc(&page.title),
        back = back,
        arms = if sc.geometry.is_some() {
            "Arms drawn as their URDF collision shapes (what the verdict checks)"
        } else {
            "Arms drawn as their link capsules"
        },
        data = packed(&serde_json::to_string(&data)?)?,
    );
    let path = out.join(file);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::write(&path, html).with_context(|| format!("cannot write {}", path.display()))
}
