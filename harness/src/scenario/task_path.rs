//! The task path of `[task]` for every kind but the circle (which `super::circle` reads):
//! `line`, `arc`, `segments` and `file`, their blends, speed profile and tool rule. Each
//! error names the file, the line and the key, or the piece or corner of the path.

use std::path::Path;

use anyhow::{anyhow, bail};
use nalgebra::{Rotation3, Vector3};
use planner::path::{Leg, PathPart, PathSpec, PiecewisePath, ToolRule};

use super::circle::TASK_EXTENT_M;
use super::schema::{PathName, TaskSection, ToolAxisName};

/// The `[task]` keys that describe a path's geometry, and the kinds each belongs to.
const SHAPE_KEYS: &[(&str, &[PathName])] = &[
    ("p1_m", &[PathName::Circle, PathName::Arc]),
    ("p2_m", &[PathName::Circle]),
    ("p3_m", &[PathName::Circle, PathName::Arc]),
    ("centre_m", &[PathName::Circle, PathName::Arc]),
    ("radius_m", &[PathName::Circle]),
    ("normal", &[PathName::Circle]),
    ("start_angle_rad", &[PathName::Circle]),
    ("from_m", &[PathName::Line]),
    ("to_m", &[PathName::Line]),
    ("via_m", &[PathName::Arc]),
    ("start_m", &[PathName::Segments]),
    ("segments", &[PathName::Segments]),
    ("file", &[PathName::File]),
    ("blend_radius_m", &[PathName::Segments, PathName::File]),
    ("closed", &[PathName::Segments, PathName::File]),
    ("accel_m_s2", &[PathName::Line, PathName::Arc, PathName::Segments, PathName::File]),
    ("teaching_points_at", &[PathName::Line, PathName::Arc, PathName::Segments, PathName::File]),
];

/// The name `[task] path` gives the kind.
pub fn kind_name(kind: PathName) -> &'static str {
    match kind {
        PathName::Circle => "circle",
        PathName::Line => "line",
        PathName::Arc => "arc",
        PathName::Segments => "segments",
        PathName::File => "file",
    }
}

/// Whether `[task]` gives `key`.
fn given(t: &TaskSection, key: &str) -> bool {
    match key {
        "p1_m" => t.p1_m.is_some(),
        "p2_m" => t.p2_m.is_some(),
        "p3_m" => t.p3_m.is_some(),
        "centre_m" => t.centre_m.is_some(),
        "radius_m" => t.radius_m.is_some(),
        "normal" => t.normal.is_some(),
        "start_angle_rad" => t.start_angle_rad.is_some(),
        "from_m" => t.from_m.is_some(),
        "to_m" => t.to_m.is_some(),
        "via_m" => t.via_m.is_some(),
        "start_m" => t.start_m.is_some(),
        "segments" => t.segments.is_some(),
        "file" => t.file.is_some(),
        "blend_radius_m" => t.blend_radius_m.is_some(),
        "closed" => t.closed.is_some(),
        "accel_m_s2" => t.accel_m_s2.is_some(),
        "teaching_points_at" => t.teaching_points_at.is_some(),
        _ => false,
    }
}

/// Refuses a shape key of another kind, and a tool key of another rule.
///
/// # Errors
/// The first such key, named with its file and line.
pub fn check_keys(t: &TaskSection, at: &dyn Fn(&str) -> String) -> anyhow::Result<()> {
    let kind = kind_name(t.path);
    for (key, kinds) in SHAPE_KEYS {
        if given(t, key) && !kinds.contains(&t.path) {
            let owners: Vec<&str> = kinds.iter().map(|k| kind_name(*k)).collect();
            bail!("{}: belongs to path = {:?}, not to this {kind} path", at(key), owners.join("\" or \""));
        }
    }
    if t.path != PathName::Circle && t.radius_scale.0 != [1.0] {
        bail!("{}: scales the circle only; this is a {kind} path", at("radius_scale"));
    }
    let rule = t.tool_axis.unwrap_or(ToolAxisName::Fixed);
    if t.tool_rpy_rad.is_some() && rule != ToolAxisName::Fixed {
        bail!("{}: belongs to tool_axis = \"fixed\"", at("tool_rpy_rad"));
    }
    for key in ["surface_normal_m", "work_angle_rad", "travel_angle_rad"] {
        let has = match key {
            "surface_normal_m" => t.surface_normal_m.is_some(),
            "work_angle_rad" => t.work_angle_rad.is_some(),
            _ => t.travel_angle_rad.is_some(),
        };
        if has && rule != ToolAxisName::Seam {
            bail!("{}: belongs to tool_axis = \"seam\"", at(key));
        }
    }
    let segments = t.segments.as_deref().unwrap_or_default();
    if let Some(i) =
        segments.iter().position(|s| s.surface_normal_m.is_some()).filter(|_| rule != ToolAxisName::Seam)
    {
        bail!("{} (segment {}): surface_normal_m belongs to tool_axis = \"seam\"", at("segments"), i + 1);
    }
    Ok(())
}

/// A point of `[task]`, checked finite and within reach of a task.
fn point(
    p: Option<[f64; 3]>,
    key: &str,
    kind: &str,
    at: &dyn Fn(&str) -> String,
) -> anyhow::Result<Vector3<f64>> {
    let p = p.ok_or_else(|| anyhow!("{}: missing; a {kind} path needs it", at(key)))?;
    if !p.iter().all(|v| v.is_finite() && v.abs() <= TASK_EXTENT_M) {
        bail!("{}: {p:?} must be finite coordinates within {TASK_EXTENT_M} m of the base", at(key));
    }
    Ok(Vector3::from(p))
}

/// A blend radius, checked.
fn radius(r: Option<f64>, key: &str, at: &dyn Fn(&str) -> String) -> anyhow::Result<f64> {
    let r = r.unwrap_or(0.0);
    if !(r.is_finite() && (0.0..=TASK_EXTENT_M).contains(&r)) {
        bail!("{}: {r} must be a length of 0 or more", at(key));
    }
    Ok(r)
}

/// The start, legs, corner radii (and whether each was given for its corner alone) of `t`,
/// and the file's orientations.
type Shape = (Vector3<f64>, Vec<Leg>, Vec<(f64, bool)>, Option<Vec<Rotation3<f64>>>);

fn shape_of(t: &TaskSection, dir: &Path, at: &dyn Fn(&str) -> String) -> anyhow::Result<Shape> {
    let kind = kind_name(t.path);
    let blend = radius(t.blend_radius_m, "blend_radius_m", at)?;
    Ok(match t.path {
        PathName::Line => (
            point(t.from_m, "from_m", kind, at)?,
            vec![Leg::Line { to: point(t.to_m, "to_m", kind, at)? }],
            vec![],
            None,
        ),
        PathName::Arc => {
            let p1 = point(t.p1_m, "p1_m", kind, at)?;
            let p3 = point(t.p3_m, "p3_m", kind, at)?;
            let leg = match (t.via_m, t.centre_m) {
                (Some(_), Some(_)) => {
                    bail!("{}: an arc is given by via_m or by centre_m, not both", at("centre_m"))
                }
                (None, None) => {
                    bail!("{}: missing; an arc needs via_m (a point on it) or centre_m", at("via_m"))
                }
                (Some(_), None) => Leg::ArcVia { via: point(t.via_m, "via_m", kind, at)?, to: p3 },
                (None, Some(_)) => {
                    Leg::ArcCentre { centre: point(t.centre_m, "centre_m", kind, at)?, to: p3 }
                }
            };
            (p1, vec![leg], vec![], None)
        }
        PathName::Segments => {
            let start = point(t.start_m, "start_m", kind, at)?;
            let segments = t.segments.as_deref().unwrap_or_default();
            if segments.is_empty() {
                bail!("{}: missing; a segments path needs at least one [[task.segments]]", at("segments"));
            }
            let mut legs = Vec::with_capacity(segments.len());
            let mut radii = Vec::with_capacity(segments.len());
            for (i, s) in segments.iter().enumerate() {
                let here = |what: &str| format!("{} (segment {}: {what})", at("segments"), i + 1);
                let to = point(Some(s.to_m), "to_m", kind, &|k| here(k))?;
                legs.push(match (s.line, s.arc_via_m, s.arc_centre_m) {
                    (Some(true), None, None) => Leg::Line { to },
                    (None, Some(via), None) => {
                        Leg::ArcVia { via: point(Some(via), "arc_via_m", kind, &|k| here(k))?, to }
                    }
                    (None, None, Some(c)) => {
                        Leg::ArcCentre { centre: point(Some(c), "arc_centre_m", kind, &|k| here(k))?, to }
                    }
                    _ => {
                        bail!("{}: give exactly one of line = true, arc_via_m or arc_centre_m", here("kind"))
                    }
                });
                radii.push(match s.blend_radius_m {
                    Some(r) => (radius(Some(r), "blend_radius_m", &|k| here(k))?, true),
                    None => (blend, false),
                });
            }
            (start, legs, radii, None)
        }
        PathName::File => {
            let name = t.file.as_deref().ok_or_else(|| anyhow!("{}: missing", at("file")))?;
            let file = dir.join(name);
            let shown = format!("{}: {name}", at("file"));
            let points = super::path_file::read(&file, &shown)?;
            let legs = points.points[1..].iter().map(|p| Leg::Line { to: *p }).collect::<Vec<_>>();
            let radii = vec![(blend, false); legs.len() + 1];
            (points.points[0], legs, radii, points.rotations)
        }
        PathName::Circle => bail!("{}: the circle is read by its own rules", at("path")),
    })
}

/// The tool rule of `t` on a path of `kind`.
fn tool_of(
    t: &TaskSection,
    rotations: Option<Vec<Rotation3<f64>>>,
    at: &dyn Fn(&str) -> String,
) -> anyhow::Result<ToolRule> {
    if let Some(r) = rotations {
        if t.tool_axis.is_some() {
            bail!(
                "{}: the path's file gives the tool's orientation at every point; leave tool_axis out",
                at("tool_axis")
            );
        }
        return Ok(ToolRule::AtPoints(r.into_iter().enumerate().collect()));
    }
    Ok(match t.tool_axis.unwrap_or(ToolAxisName::Fixed) {
        ToolAxisName::Fixed => {
            let [r, p, y] = t.tool_rpy_rad.unwrap_or([std::f64::consts::PI, 0.0, 0.0]);
            if ![r, p, y].iter().all(|v| v.is_finite()) {
                bail!("{}: must be finite angles", at("tool_rpy_rad"));
            }
            ToolRule::Fixed(Rotation3::from_euler_angles(r, p, y))
        }
        ToolAxisName::Normal => ToolRule::Normal,
        ToolAxisName::Radial => ToolRule::Radial,
        ToolAxisName::Seam => {
            let (w, v) = (t.work_angle_rad.unwrap_or(0.0), t.travel_angle_rad.unwrap_or(0.0));
            if ![w, v].iter().all(|x| x.is_finite()) {
                bail!("{}: the work and travel angles must be finite", at("work_angle_rad"));
            }
            ToolRule::Seam(seam_normals(t, at)?, w, v)
        }
    })
}

/// The seam's surface normals: `[task] surface_normal_m` for the whole path, or one per leg
/// when a segment gives its own (the others take the task's).
fn seam_normals(t: &TaskSection, at: &dyn Fn(&str) -> String) -> anyhow::Result<Vec<Vector3<f64>>> {
    let check = |n: [f64; 3], place: String| {
        if !n.iter().all(|x| x.is_finite()) || Vector3::from(n).norm() < 1e-12 {
            bail!("{place}: the surface normal must be finite and not zero");
        }
        Ok(Vector3::from(n))
    };
    let segments = t.segments.as_deref().unwrap_or_default();
    if !segments.iter().any(|s| s.surface_normal_m.is_some()) {
        let n = t
            .surface_normal_m
            .ok_or_else(|| anyhow!("{}: missing; tool_axis = \"seam\" needs it", at("surface_normal_m")))?;
        return Ok(vec![check(n, at("surface_normal_m"))?]);
    }
    segments
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let place = format!("{} (segment {}: surface_normal_m)", at("segments"), i + 1);
            let n = s.surface_normal_m.or(t.surface_normal_m).ok_or_else(|| {
                anyhow!("{place}: missing; give it, or [task] surface_normal_m for the segments without one")
            })?;
            check(n, place)
        })
        .collect()
}

/// The path of `t` at `speed_m_s` and `accel_m_s2`; `dir` is the scenario's folder (for
/// `file`), `at(key)` names a `[task]` key's file and line.
///
/// # Errors
/// A key of another kind or rule, a missing key, a degenerate piece, a blend that does not
/// fit, a rule undefined on the path: each naming its key and, from the planner, its piece or
/// corner.
pub fn path_of(
    t: &TaskSection,
    dir: &Path,
    speed_m_s: f64,
    accel_m_s2: Option<f64>,
    at: &dyn Fn(&str) -> String,
) -> anyhow::Result<PiecewisePath> {
    check_keys(t, at)?;
    let (start, legs, radii, rotations) = shape_of(t, dir, at)?;
    let (blend_radii_m, blend_required) = radii.into_iter().unzip();
    let closed = t.closed.unwrap_or(false);
    if accel_m_s2.is_none() && !closed {
        bail!(
            "{}: missing; an open path starts and ends at rest, and its speed profile needs an acceleration",
            at("accel_m_s2")
        );
    }
    if t.tool_axis == Some(ToolAxisName::Radial) && t.path != PathName::Arc {
        bail!(
            "{}: \"radial\" points the tool at an arc's centre; a {} path has none (give \"fixed\", \"normal\" or \"seam\")",
            at("tool_axis"),
            kind_name(t.path)
        );
    }
    let tool = tool_of(t, rotations, at)?;
    let spec = PathSpec {
        kind: kind_name(t.path),
        start,
        legs,
        blend_radii_m,
        blend_required,
        closed,
        speed_m_s,
        accel_m_s2,
        tool,
        tool_roll_rad: t.tool_roll_rad.unwrap_or(0.0),
        knots_at_pieces: t.teaching_points_at == Some(super::schema::TeachingAt::Pieces),
    };
    // The planner names the piece or corner and which part of the description is at fault;
    // the key says where in [task] that part is written.
    let shape_key = match t.path {
        PathName::Segments => "segments",
        PathName::File => "file",
        PathName::Line => "to_m",
        PathName::Arc => "p3_m",
        PathName::Circle => "path",
    };
    let path = PiecewisePath::new(&spec).map_err(|e| match e {
        planner::Error::InvalidPath { part, what } => {
            let key = match part {
                PathPart::Shape => shape_key,
                PathPart::Blend if t.blend_radius_m.is_some() => "blend_radius_m",
                PathPart::Blend => shape_key,
                PathPart::Tool => "tool_axis",
                PathPart::Speed => "speed_m_s",
                PathPart::Acceleration => "accel_m_s2",
            };
            anyhow!("{}: {what}", at(key))
        }
        other => anyhow!("{}: {other}", at(shape_key)),
    })?;
    let fewest = path.min_teaching_points();
    if let Some(n) = t.teaching_points.0.iter().find(|n| **n < fewest) {
        bail!(
            "{}: {n} with teaching_points_at = \"pieces\": the path has {fewest} pieces, each of whose ends is a teaching point; give at least {fewest}",
            at("teaching_points")
        );
    }
    Ok(path)
}
