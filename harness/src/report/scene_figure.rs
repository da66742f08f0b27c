//! The scene figure of `harness scene`: the arm at one configuration (its link capsules drawn
//! at their true width), the circle with its teaching points and start, the obstacles with
//! their names, and the tool's trace so far, in the three axis-plane projections at equal
//! aspect; the fourth panel says what the picture cannot: the configuration and, per obstacle,
//! the nearest link and its distance. Made for placing a box by looking.

use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot_area::{
    Chart, PROJECTIONS, Rect, View, chart, clip_polygon, clip_polyline, contains, data_area,
};
use super::style::{Err, de, part_corners, part_outline};
use crate::scenario::Scenario;

/// What one scene shows.
#[derive(Debug)]
pub struct SceneData<'a> {
    /// Title.
    pub title: String,
    /// The scenario (robot, circle, layouts).
    pub scenario: &'a Scenario,
    /// The layout.
    pub layout: &'a str,
    /// Joint values of the arm drawn [rad].
    pub q: planner::JointVector,
    /// The tool's path until now (empty at the start).
    pub trace: Vec<Vector3<f64>>,
    /// Lines of the text panel (configuration, clearances).
    pub notes: Vec<String>,
}

const LINK: RGBColor = RGBColor(70, 110, 160);
/// The capsules, opaque (overlapping translucent capsules would darken where they meet).
const CAPSULE: RGBColor = RGBColor(178, 196, 220);
const OBSTACLE: RGBColor = RGBColor(170, 120, 70);
/// The robot's own body links (obstacles of every layout, for the methods and the verdict).
const BODY: RGBColor = RGBColor(120, 120, 120);
const TRACE: RGBColor = RGBColor(214, 39, 40);

/// Draws every `(part, colour, label)` in the projection onto axes `a`, `b`: its outline
/// clipped to `r`, filled, and its label (if any) at its centre when that is inside `r`.
fn draw_parts<'p, DB: DrawingBackend, CT: plotters::coord::CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    parts: impl Iterator<Item = (&'p robot::obstacles::Part, RGBColor, Option<&'p str>)>,
    (a, b): (usize, usize),
    r: &Rect,
) -> Result<(), Err> {
    for (part, colour, label) in parts {
        let hull = clip_polygon(&part_outline(part, a, b), r);
        if hull.len() > 2 {
            chart.draw_series(std::iter::once(Polygon::new(hull, colour.mix(0.35).filled()))).map_err(de)?;
        }
        let centre = (part.centre[a], part.centre[b]);
        if let Some(label) = label
            && contains(r, centre)
        {
            chart
                .draw_series(std::iter::once(Text::new(
                    label.to_string(),
                    centre,
                    ("sans-serif", 12).into_font().color(&BLACK),
                )))
                .map_err(de)?;
        }
    }
    Ok(())
}

/// Draws the scene: three projections and the text panel.
///
/// # Errors
/// Drawing errors.
pub fn draw_scene<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &SceneData<'_>) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (title, rest) = root.split_vertically(40);
    title.titled(&d.title, ("sans-serif", 20)).map_err(de)?;
    let panels = rest.split_evenly((2, 2));
    let (geometry, view) = scene_geometry(d);
    for (panel, projection) in panels.iter().take(3).zip(PROJECTIONS) {
        draw_scene_projection(panel, &view, projection, &geometry, &d.trace)?;
    }
    let text = &panels[3];
    let style = ("sans-serif", 13).into_font().color(&BLACK);
    for (k, line) in d.notes.iter().enumerate() {
        text.draw(&Text::new(line.clone(), (12, 16 + 18 * k as i32), style.clone())).map_err(de)?;
    }
    root.present().map_err(de)?;
    Ok(())
}

/// What the three projections of a scene draw, computed once for all of them.
struct SceneGeometry<'a> {
    /// The arm's kinematics at the scene's configuration.
    kin: planner::Kinematics,
    /// The circle, sampled.
    ring: Vec<Vector3<f64>>,
    /// The teaching points, P1 first.
    teaching: Vec<Vector3<f64>>,
    /// The layout's obstacle parts.
    parts: Vec<&'a robot::obstacles::Part>,
    /// The robot's body links, each labelled once (at its first piece).
    body: Vec<(&'a robot::obstacles::Part, Option<&'a str>)>,
    /// The link radius [m].
    radius: f64,
    /// The tool axis, drawn 6 cm long from the tip [m].
    tool_z: Vector3<f64>,
}

/// The scene's geometry and the box every projection shows: the circle and the arm's capsules
/// whole, grown to hold the obstacles and body links where they are near.
fn scene_geometry<'a>(d: &SceneData<'a>) -> (SceneGeometry<'a>, View) {
    let model = &d.scenario.model;
    let mut ws = planner::Kinematics::new(model);
    let kin = model.kinematics(&d.q, &mut ws).clone();
    let circle = &d.scenario.task_path;
    let ring: Vec<Vector3<f64>> = (0..=180)
        .map(|k| circle.sample(circle.duration_s() * f64::from(k) / 180.0).pose.translation.vector)
        .collect();
    let teaching: Vec<Vector3<f64>> = circle
        .teaching_times(d.scenario.first_task().teaching_points)
        .iter()
        .map(|t| circle.sample(*t).pose.translation.vector)
        .collect();
    let parts: Vec<&robot::obstacles::Part> =
        d.scenario.layouts.get(d.layout).into_iter().flatten().flat_map(|o| o.parts.iter()).collect();
    // The robot's body links, each labelled once (at its first piece).
    let body: Vec<(&robot::obstacles::Part, Option<&str>)> = d
        .scenario
        .body
        .iter()
        .flat_map(|o| o.parts.iter().enumerate().map(move |(k, p)| (p, (k == 0).then_some(o.name.as_str()))))
        .collect();
    let arm: Vec<Vector3<f64>> = std::iter::once(Vector3::zeros())
        .chain(kin.plane_points.iter().flatten().copied())
        .chain(kin.joint_points.iter().copied())
        .chain(std::iter::once(kin.tip.translation.vector))
        .collect();
    let radius = model.link_radius_m();
    // The capsules whole: every arm point grown by the link radius along each axis.
    let grown = arm
        .iter()
        .flat_map(|p| (0..3).flat_map(move |k| [-1.0, 1.0].map(|s| p + Vector3::ith(k, s * radius))));
    let focus: Vec<Vector3<f64>> = ring.iter().copied().chain(grown).collect();
    let corners: Vec<Vector3<f64>> =
        parts.iter().copied().chain(body.iter().map(|(p, _)| *p)).flat_map(part_corners).collect();
    let view = View::around(&focus, &corners, 0.1);
    let tool_z = kin.tip.rotation * Vector3::z() * 0.06;
    (SceneGeometry { kin, ring, teaching, parts, body, radius, tool_z }, view)
}

/// The projection of `points` onto axes `a`, `b`, clipped to `area`, as path elements in
/// `style` (a line leaving the area and coming back is two pieces).
fn clipped_lines(
    points: &[Vector3<f64>],
    (a, b): (usize, usize),
    style: ShapeStyle,
    area: &Rect,
) -> Vec<PathElement<(f64, f64)>> {
    clip_polyline(points.iter().map(|p: &Vector3<f64>| (p[a], p[b])), area)
        .into_iter()
        .map(|piece| PathElement::new(piece, style))
        .collect()
}

/// One axis-plane projection of the scene: the capsules, the obstacles and body links, the
/// circle, the trace, the links and joints, the tool axis and the teaching points.
fn draw_scene_projection<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    view: &View,
    (xl, yl, a, b): (&str, &str, usize, usize),
    g: &SceneGeometry<'_>,
    trace: &[Vector3<f64>],
) -> Result<(), Err> {
    let area = data_area(panel.dim_in_pixel());
    let r = view.rect(a, b, area);
    let mut chart = chart(panel, &r, (xl, yl), None)?;
    let p2 = |p: &Vector3<f64>| (p[a], p[b]);
    let metres_per_px = (r.0.end - r.0.start) / f64::from(area.0.max(1));
    let lines = |points: &[Vector3<f64>], style: ShapeStyle| clipped_lines(points, (a, b), style, &r);
    // Capsules at their width on the page: each segment by itself (a wide polyline's
    // mitred joins spike out at sharp angles), round ends where they lie wholly inside.
    let width = ((2.0 * g.radius / metres_per_px).round() as u32).max(2);
    let inner: Rect = (r.0.start + g.radius..r.0.end - g.radius, r.1.start + g.radius..r.1.end - g.radius);
    draw_capsules(&mut chart, &g.kin, (a, b), &inner, width)?;
    let drawn = g
        .body
        .iter()
        .map(|(p, label)| (*p, BODY, *label))
        .chain(g.parts.iter().map(|p| (*p, OBSTACLE, Some(p.name.as_str()))));
    draw_parts(&mut chart, drawn, (a, b), &r)?;
    // Segment by segment: a wide polyline folding back on itself (a circle seen edge-on)
    // fills hollow, and a 1-pixel one breaks into dots where it is nearly flat.
    for w in g.ring.windows(2) {
        chart.draw_series(lines(w, BLACK.stroke_width(2))).map_err(de)?;
    }
    chart.draw_series(lines(trace, TRACE.stroke_width(2))).map_err(de)?;
    for pts in &g.kin.plane_points {
        chart.draw_series(lines(pts, LINK.stroke_width(1))).map_err(de)?;
    }
    chart
        .draw_series(
            g.kin
                .joint_points
                .iter()
                .map(p2)
                .filter(|p| contains(&r, *p))
                .map(|p| Circle::new(p, 3, LINK.filled())),
        )
        .map_err(de)?;
    let tip = g.kin.tip.translation.vector;
    chart.draw_series(lines(&[tip, tip + g.tool_z], TRACE.stroke_width(2))).map_err(de)?;
    draw_teaching_marks(&mut chart, &g.teaching, (a, b), &r)
}

/// The link capsules at their true width: each segment by itself, its axis clipped to `inner`
/// (the area shrunk by the radius) so that nothing is drawn outside the axes, and round ends
/// where they lie wholly inside.
fn draw_capsules<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    kin: &planner::Kinematics,
    (a, b): (usize, usize),
    inner: &Rect,
    width: u32,
) -> Result<(), Err> {
    // A wide line reaches half its width beyond its axis: its axis is clipped to the area
    // shrunk by the radius, so that nothing is drawn outside the axes.
    for pts in &kin.plane_points {
        for w in pts.windows(2) {
            chart.draw_series(clipped_lines(w, (a, b), CAPSULE.stroke_width(width), inner)).map_err(de)?;
        }
        chart
            .draw_series(
                pts.iter()
                    .map(|p| (p[a], p[b]))
                    .filter(|p| contains(inner, *p))
                    .map(|p| Circle::new(p, width / 2, CAPSULE.filled())),
            )
            .map_err(de)?;
    }
    Ok(())
}

/// The teaching points inside `r`, P1 ringed and named beside its marker, and the base's
/// name at the origin when it is inside.
fn draw_teaching_marks<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    teaching: &[Vector3<f64>],
    (a, b): (usize, usize),
    r: &Rect,
) -> Result<(), Err> {
    let p2 = |p: &Vector3<f64>| (p[a], p[b]);
    chart
        .draw_series(
            teaching.iter().map(p2).filter(|p| contains(r, *p)).map(|p| Circle::new(p, 3, BLACK.filled())),
        )
        .map_err(de)?;
    if let Some(p1) = teaching.first().map(p2).filter(|p| contains(r, *p)) {
        chart.draw_series(std::iter::once(Circle::new(p1, 6, BLACK.stroke_width(2)))).map_err(de)?;
        // Beside the marker, not under it.
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(p1)
                    + Text::new("P1", (9, -18), ("sans-serif", 13).into_font().color(&BLACK)),
            ))
            .map_err(de)?;
    }
    if contains(r, (0.0, 0.0)) {
        chart
            .draw_series(std::iter::once(Text::new("base", (0.0, 0.0), ("sans-serif", 12).into_font())))
            .map_err(de)?;
    }
    Ok(())
}
