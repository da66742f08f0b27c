//! The figures of one table (scenario, layout, plant, step period): the tool path in three
//! projections and in the circle's plane, the error against time, the joint velocities, the
//! clearance, and the error against the step period or the drive stiffness (paper Figs.
//! 13-18).

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::legend_clear_of;
use super::plot_area::{
    Chart, PROJECTIONS, Rect, View, chart, clip_polygon, clip_polyline, contains, data_area,
};
use super::style::{Err, colour, de, legend_mark, part_corners, part_outline, range, thin};
use crate::run::series::Series;
use crate::scenario::Scenario;

/// A polyline in data coordinates.
type Polyline = Vec<(f64, f64)>;

/// A plot area in pixels: the x and the y range.
pub(crate) type PixelArea = (std::ops::Range<i32>, std::ops::Range<i32>);

/// Everything the figures of one (scenario, layout, mode, step period) show.
#[derive(Debug)]
pub struct GroupData<'a> {
    /// Title.
    pub title: String,
    /// (label, series) per method, in table order.
    pub runs: Vec<(String, &'a Series)>,
    /// Where each run's start transient ends [s] (`runs`' order; 0: none).
    pub start_transient_s: Vec<f64>,
    /// The scenario, for the teaching points, the circle and the obstacles.
    pub scenario: Option<&'a Scenario>,
    /// The layout's name.
    pub layout: String,
    /// The safety distances the group's runs keep [mm], each once, increasing (empty when
    /// none of its methods keeps one).
    pub safety_mm: Vec<f64>,
}

/// Points drawn per curve of a path figure.
const PATH_POINTS: usize = 400;

/// Target and actual tool path: three orthogonal projections and the circle's plane (radial
/// deviation magnified 50 times), teaching points and obstacles drawn (paper Figs. 13, 16, 17).
pub fn draw_path<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, g: &GroupData<'_>) -> Result<(), Err> {
    draw_path_areas(root, g).map(|_| ())
}

/// [`draw_path`], returning its plot areas in pixels and in metres: the three projections,
/// then the circle's plane. Nothing of the data is drawn outside them.
pub(crate) fn draw_path_areas<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    g: &GroupData<'_>,
) -> Result<Vec<(PixelArea, Rect)>, Err> {
    let mut areas = Vec::new();
    root.fill(&WHITE).map_err(de)?;
    let (title, rest) = root.split_vertically(40);
    title.titled(&format!("Tool path: {}", g.title), ("sans-serif", 22)).map_err(de)?;
    let panels = rest.split_evenly((2, 2));
    let Some((_, first)) = g.runs.first() else { return Ok(areas) };
    let parts = layout_parts(g);
    let teaching = teaching_positions(g);
    let corners: Vec<Vector3<f64>> = parts.iter().flat_map(|p| part_corners(p)).collect();
    let focus: Vec<Vector3<f64>> = first.target.iter().chain(&teaching).copied().collect();
    let view = View::around(&focus, &corners, 0.25);
    for (panel, projection) in panels.iter().zip(PROJECTIONS) {
        areas.push(draw_projection(panel, &view, projection, g, first, &parts, &teaching)?);
    }
    // The circle's plane, radial deviation x50; another path's best-fit plane.
    let panel = &panels[3];
    match g.scenario.map(|sc| sc.task_path.circle()) {
        Some(Some(circle)) => areas.push(draw_circle_plane(panel, circle, g, first, &parts, &teaching)?),
        Some(None) => {
            let runs: Vec<&Series> = g.runs.iter().map(|(_, s)| *s).collect();
            areas.push(super::path_plane::draw_path_plane(panel, &runs, first, &parts, &teaching)?);
        }
        None => {}
    }
    root.present().map_err(de)?;
    Ok(areas)
}

/// The obstacle parts of the group's layout, so that every panel draws the same ones (none
/// without a scenario).
fn layout_parts<'a>(g: &GroupData<'a>) -> Vec<&'a robot::obstacles::Part> {
    g.scenario
        .and_then(|s| s.layouts.get(&g.layout))
        .map(|o| o.iter().flat_map(|o| o.parts.iter()).collect())
        .unwrap_or_default()
}

/// The teaching points' positions on the circle [m], marked in every panel (none without a
/// scenario).
fn teaching_positions(g: &GroupData<'_>) -> Vec<Vector3<f64>> {
    g.scenario
        .map(|s| {
            s.task_path
                .teaching_times(s.first_task().teaching_points)
                .iter()
                .map(|t| s.task_path.sample(*t).pose.translation.vector)
                .collect()
        })
        .unwrap_or_default()
}

/// One axis-plane projection of the path figure: obstacles, target and actual paths clipped to
/// the panel's range, teaching points, and (top view only) the legend; returns the panel's
/// plot area in pixels and in metres.
fn draw_projection<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    view: &View,
    (xl, yl, a, b): (&str, &str, usize, usize),
    g: &GroupData<'_>,
    first: &Series,
    parts: &[&robot::obstacles::Part],
    teaching: &[Vector3<f64>],
) -> Result<(PixelArea, Rect), Err> {
    let area = data_area(panel.dim_in_pixel());
    let r = view.rect(a, b, area);
    let mut chart = chart(panel, &r, (xl, yl), None)?;
    let pixels = (chart.plotting_area().get_pixel_range(), r.clone());
    for part in parts {
        let hull = clip_polygon(&part_outline(part, a, b), &r);
        if hull.len() > 2 {
            chart
                .draw_series(std::iter::once(Polygon::new(hull, RGBColor(200, 200, 200).mix(0.5).filled())))
                .map_err(de)?;
        }
    }
    let project =
        |points: &[Vector3<f64>]| clip_polyline(thin(points, PATH_POINTS).iter().map(|p| (p[a], p[b])), &r);
    let mut lines: Vec<(String, ShapeStyle, Vec<Polyline>)> =
        vec![("target".to_string(), BLACK.stroke_width(1), project(&first.target))];
    for (k, (label, s)) in g.runs.iter().enumerate() {
        lines.push((label.clone(), colour(k).stroke_width(2), project(&s.actual)));
    }
    for (label, style, pieces) in &lines {
        // The first piece carries the legend entry (an empty one when the line is nowhere
        // inside the panel, so that the legend still names every run).
        let first = pieces.first().map_or(&[][..], Vec::as_slice);
        chart
            .draw_series(LineSeries::new(first.iter().copied(), *style))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(*style));
        for piece in pieces.iter().skip(1) {
            chart.draw_series(LineSeries::new(piece.iter().copied(), *style)).map_err(de)?;
        }
    }
    chart
        .draw_series(
            teaching
                .iter()
                .map(|p| (p[a], p[b]))
                .filter(|p| contains(&r, *p))
                .map(|p| Circle::new(p, 4, BLACK.filled())),
        )
        .map_err(de)?;
    if a == 0 && b == 1 {
        legend_clear_of_path(&mut chart, &lines, parts, teaching, &r)?;
    }
    Ok(pixels)
}

/// The top view's legend, placed where it covers least of what is drawn: the paths, the
/// obstacles' outlines and the teaching points (a point counts as much as a short stretch of
/// line).
fn legend_clear_of_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    lines: &[(String, ShapeStyle, Vec<Polyline>)],
    parts: &[&robot::obstacles::Part],
    teaching: &[Vector3<f64>],
    r: &Rect,
) -> Result<(), Err> {
    let (a, b) = (0, 1);
    let hulls: Vec<Polyline> = parts
        .iter()
        .map(|part| clip_polygon(&part_outline(part, a, b), r))
        .filter_map(|mut hull| {
            hull.push(*hull.first()?);
            Some(hull)
        })
        .collect();
    let shown: Vec<(f64, f64)> = teaching.iter().map(|p| (p[a], p[b])).filter(|p| contains(r, *p)).collect();
    let drawn: Vec<&[(f64, f64)]> = lines
        .iter()
        .flat_map(|(_, _, pieces)| pieces.iter().map(Vec::as_slice))
        .chain(hulls.iter().map(Vec::as_slice))
        .chain(shown.iter().flat_map(|p| std::iter::repeat_n(std::slice::from_ref(p), 10)))
        .collect();
    let labels: Vec<&str> = lines.iter().map(|(l, _, _)| l.as_str()).collect();
    legend_clear_of(chart, &labels, &drawn, Some(13))
}

/// The fourth panel: the paths in the circle's plane with the radial deviation magnified 50
/// times, and the obstacles' sections with that plane; returns its plot area in pixels and in
/// metres.
fn draw_circle_plane<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    c: &planner::path::Circle,
    g: &GroupData<'_>,
    first: &Series,
    parts: &[&robot::obstacles::Part],
    teaching: &[Vector3<f64>],
) -> Result<(PixelArea, Rect), Err> {
    let (x1, y1, z1) =
        (c.frame.column(0).into_owned(), c.frame.column(1).into_owned(), c.frame.column(2).into_owned());
    let to_plane = |p: &Vector3<f64>| {
        let d = p - c.centre;
        let (u, v) = (d.dot(&x1), d.dot(&y1));
        let rho = (u * u + v * v).sqrt().max(1e-12);
        // Deviations beyond +-0.6 R after magnification sit on the edge rings.
        let scaled = (c.radius_m + 50.0 * (rho - c.radius_m)).clamp(0.4 * c.radius_m, 1.6 * c.radius_m);
        (u / rho * scaled, v / rho * scaled)
    };
    let lim = c.radius_m * 1.6;
    // The caption above, then the same metres per pixel on both axes (a square range on
    // a wide panel drew the circle as an ellipse).
    let body = panel
        .titled("circle plane, radial deviation x50 (clipped at +-0.6 R)", ("sans-serif", 14))
        .map_err(de)?;
    let plane_view = View { centre: Vector3::zeros(), half_m: Vector3::new(lim, lim, lim) };
    let square: Rect = plane_view.rect(0, 1, data_area(body.dim_in_pixel()));
    let mut chart = chart(&body, &square, ("X1 [m]", "Y1 [m]"), None)?;
    let pixels = (chart.plotting_area().get_pixel_range(), square.clone());
    // Obstacle sections with the circle's plane (frame: x = X1, y = normal, z = -Y1).
    let plane = planner::Pose::from_parts(
        c.centre.into(),
        Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x1, z1, -y1])),
    );
    for part in parts {
        if let Some(poly) = planner::clearance::section(part, 0.0, &plane) {
            let pts: Vec<(f64, f64)> = poly.iter().map(|p: &Vector2<f64>| (p.x, -p.y)).collect();
            let pts = clip_polygon(&pts, &square);
            if pts.len() < 3 {
                continue;
            }
            chart
                .draw_series(std::iter::once(Polygon::new(pts, RGBColor(200, 200, 200).mix(0.7).filled())))
                .map_err(de)?;
        }
    }
    chart
        .draw_series(LineSeries::new(
            thin(&first.target, PATH_POINTS).iter().map(to_plane),
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
    for (k, (_, s)) in g.runs.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                thin(&s.actual, PATH_POINTS).iter().map(to_plane),
                colour(k).stroke_width(2),
            ))
            .map_err(de)?;
    }
    chart.draw_series(teaching.iter().map(|p| Circle::new(to_plane(p), 4, BLACK.filled()))).map_err(de)?;
    Ok(pixels)
}

fn teaching_instants(g: &GroupData<'_>) -> Vec<f64> {
    g.scenario.map(|s| s.task_path.teaching_times(s.first_task().teaching_points)).unwrap_or_default()
}

/// Position error against time, one line per method, teaching instants marked (Figs. 14, 15).
pub fn draw_error<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, g: &GroupData<'_>) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    // Against time on the circle (the paper's figures), against arc length on another path
    // (where a welding engineer reads a seam's error: at which point of it).
    let along = g.scenario.map(|s| &s.task_path).filter(|p| p.circle().is_none());
    let x = |t: f64| along.map_or(t, |p| p.arc_length_at(t));
    let t_end = g.runs.iter().flat_map(|(_, s)| s.t.last().copied()).fold(1.0, f64::max);
    let x_end = if along.is_some() { x(t_end).max(1e-3) } else { t_end };
    let e_max = g
        .runs
        .iter()
        .flat_map(|(_, s)| s.err_mm.iter().copied())
        .filter(|v| v.is_finite())
        .fold(1e-3, f64::max);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("Position error: {}", g.title), ("sans-serif", 20))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x_end, (1e-4f64..e_max * 2.0).log_scale())
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc(if along.is_some() { "arc length along the path [m]" } else { "time [s]" })
        .y_desc("|s(t) - x(t)| [mm]")
        .draw()
        .map_err(de)?;
    for t in teaching_instants(g).into_iter().map(x) {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(t, 1e-4), (t, e_max * 2.0)], BLACK.mix(0.3))))
            .map_err(de)?;
    }
    // Where each run's start transient (the drive's settling) ends: err_max_after_start_mm
    // counts from there.
    for (k, t) in g.start_transient_s.iter().enumerate() {
        if *t > 0.0 {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x(*t), 1e-4), (x(*t), e_max * 2.0)],
                    colour(k).mix(0.7).stroke_width(1),
                )))
                .map_err(de)?;
        }
    }
    let mut drawn = Vec::new();
    for (k, (label, s)) in g.runs.iter().enumerate() {
        let c = colour(k);
        let line: Vec<(f64, f64)> = s.t.iter().zip(&s.err_mm).map(|(t, e)| (x(*t), e.max(1e-4))).collect();
        chart
            .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
        drawn.push(line);
    }
    let labels: Vec<&str> = g.runs.iter().map(|(l, _)| l.as_str()).collect();
    legend_clear_of(&mut chart, &labels, &drawn, None)?;
    root.present().map_err(de)
}

/// Joint velocities of `cp` and `cp-opt` against time, one panel each (Fig. 18): the first row
/// of each that is the paper's method (no "(ours" in its label).
pub fn draw_joint_velocities<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    g: &GroupData<'_>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let papers = |method: &str| {
        g.runs.iter().find(|(l, _)| l.split(' ').next() == Some(method) && !l.contains("(ours"))
    };
    let chosen: Vec<&(String, &Series)> = ["cp", "cp-opt"].into_iter().filter_map(papers).collect();
    if chosen.is_empty() {
        root.present().map_err(de)?;
        return Ok(());
    }
    let panels = root.split_evenly((chosen.len(), 1));
    let v_max = chosen
        .iter()
        .flat_map(|(_, s)| s.qdot.iter().flat_map(|q| q.iter().map(|v| v.abs())))
        .filter(|v| v.is_finite())
        .fold(1e-3, f64::max);
    for (panel, (label, s)) in panels.iter().zip(chosen) {
        let t_end = s.t.last().copied().unwrap_or(1.0);
        let mut chart = ChartBuilder::on(panel)
            .margin(10)
            .caption(format!("Joint velocities, {label}: {}", g.title), ("sans-serif", 18))
            .x_label_area_size(34)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_end, -v_max * 1.1..v_max * 1.1)
            .map_err(de)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .x_desc("time [s]")
            .y_desc("qdot [rad/s]")
            .draw()
            .map_err(de)?;
        let mut drawn = Vec::new();
        let names: Vec<String> = (1..=planner::DOF).map(|j| format!("J{j}")).collect();
        for (j, name) in names.iter().enumerate() {
            let c = colour(j);
            let line: Vec<(f64, f64)> = s.t.iter().zip(&s.qdot).map(|(t, q)| (*t, q[j])).collect();
            chart
                .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(1)))
                .map_err(de)?
                .label(name.as_str())
                .legend(legend_mark(c.stroke_width(2)));
            drawn.push(line);
        }
        let labels: Vec<&str> = names.iter().map(String::as_str).collect();
        legend_clear_of(&mut chart, &labels, &drawn, Some(12))?;
    }
    root.present().map_err(de)?;
    Ok(())
}

/// Clearance against time per method, with the safety distance drawn.
pub fn draw_clearance<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    g: &GroupData<'_>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let t_end = g.runs.iter().flat_map(|(_, s)| s.t.last().copied()).fold(1.0, f64::max);
    let c_max = g
        .runs
        .iter()
        .flat_map(|(_, s)| s.clearance_mm.iter().copied())
        .filter(|v| v.is_finite())
        .fold(g.safety_mm.iter().copied().fold(10.0, f64::max) * 2.0, f64::max);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("Clearance to the obstacles: {}", g.title), ("sans-serif", 20))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end, 0.0..c_max * 1.05)
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("time [s]")
        .y_desc("link-obstacle distance [mm]")
        .draw()
        .map_err(de)?;
    // Each safety distance the runs keep, as they kept it (a list of them is an axis).
    let mut drawn = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    for &d in &g.safety_mm {
        let label = if g.safety_mm.len() == 1 {
            "safety distance".to_string()
        } else {
            format!("safety distance {d} mm")
        };
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(0.0, d), (t_end, d)], BLACK.stroke_width(2))))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(BLACK.stroke_width(2)));
        drawn.push(vec![(0.0, d), (t_end, d)]);
        labels.push(label);
    }
    for (k, (label, s)) in g.runs.iter().enumerate() {
        let c = colour(k);
        let line: Vec<(f64, f64)> =
            s.t.iter().zip(&s.clearance_mm).filter(|(_, v)| v.is_finite()).map(|(t, v)| (*t, *v)).collect();
        chart
            .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
        drawn.push(line);
    }
    let labels: Vec<&str> =
        labels.iter().map(String::as_str).chain(g.runs.iter().map(|(l, _)| l.as_str())).collect();
    legend_clear_of(&mut chart, &labels, &drawn, None)?;
    root.present().map_err(de)
}

/// Largest error after the start transient (Table 5's `max after start`) against the step
/// period, one line per method, log scale.
pub fn draw_err_vs_period<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Err> {
    draw_err_against(
        root,
        &format!("Largest error after the start transient against the step period: {title}"),
        "step period T [s]",
        lines,
    )
}

/// Largest error after the start transient against the drive gain scale (K and D of the impedance drive, Kv and Ki of
/// the velocity loop, times the scale), one line per method, log scale.
pub fn draw_err_vs_stiffness<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Err> {
    draw_err_against(
        root,
        &format!("Largest error after the start transient against drive stiffness: {title}"),
        "drive_gain_scale (x the robot's K, D)",
        lines,
    )
}

/// Largest error (log scale) against a swept quantity `x_desc`, one line per method.
fn draw_err_against<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    x_desc: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let xs = lines.iter().flat_map(|(_, p)| p.iter().map(|x| x.0));
    let xr = range(xs, 0.1);
    let (lo, hi) = lines
        .iter()
        .flat_map(|(_, p)| p.iter().map(|x| x.1))
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo / 2.0, hi * 2.0) } else { (1e-3, 1.0) };
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(caption, ("sans-serif", 20))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(xr, (lo..hi).log_scale())
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc(x_desc)
        .y_desc("err_max after start [mm]")
        .draw()
        .map_err(de)?;
    for (k, (label, pts)) in lines.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(de)?;
    }
    let labels: Vec<&str> = lines.iter().map(|(l, _)| l.as_str()).collect();
    let drawn: Vec<&[(f64, f64)]> = lines.iter().map(|(_, p)| p.as_slice()).collect();
    legend_clear_of(&mut chart, &labels, &drawn, None)?;
    root.present().map_err(de)
}

#[cfg(test)]
mod tests;
