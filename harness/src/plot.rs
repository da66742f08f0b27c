//! Figures of a sweep (DESIGN 6.5): the paper's plots as PNG and SVG next to the tables, and
//! an `index.html` that shows them with the Table-5 tables, readable without a server.
//!
//! Reads only the sweep's outputs (`summary.json`, `series/`, `table5.csv`) and the scenario
//! files they name, so `harness plot OUT` works on any finished sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, anyhow};
use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use crate::report::{Figure, TablePages, table_stem};
use crate::scenario::Scenario;

static FONT: Once = Once::new();

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_err() {
            panic!("the embedded DejaVu Sans font does not parse");
        }
    });
}

/// One run's time series as read back from `series/<run>.csv`.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Time [s].
    pub t: Vec<f64>,
    /// Target and actual tool positions [m].
    pub target: Vec<Vector3<f64>>,
    /// Measured tool positions [m].
    pub actual: Vec<Vector3<f64>>,
    /// Position error [mm].
    pub err_mm: Vec<f64>,
    /// Joint positions [rad].
    pub q: Vec<[f64; planner::DOF]>,
    /// Joint velocities [rad/s].
    pub qdot: Vec<[f64; planner::DOF]>,
    /// Clearance [mm] (NaN without obstacles).
    pub clearance_mm: Vec<f64>,
}

/// Reads a series CSV.
///
/// # Errors
/// Unreadable file or missing columns.
pub fn read_series(path: &Path) -> anyhow::Result<Series> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = r.headers()?.clone();
    let col = |name: &str| {
        h.iter().position(|c| c == name).ok_or_else(|| anyhow!("{}: no column {name}", path.display()))
    };
    let (t, tx, ax, err, clear) =
        (col("t_s")?, col("target_x_m")?, col("actual_x_m")?, col("err_mm")?, col("clearance_mm")?);
    let qd = col("qdot1_rad_s")?;
    let q0 = col("q1_rad")?;
    let mut s = Series::default();
    for rec in r.records() {
        let rec = rec?;
        let f = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
        s.t.push(f(t));
        s.target.push(Vector3::new(f(tx), f(tx + 1), f(tx + 2)));
        s.actual.push(Vector3::new(f(ax), f(ax + 1), f(ax + 2)));
        s.err_mm.push(f(err));
        s.q.push(std::array::from_fn(|i| f(q0 + i)));
        s.qdot.push(std::array::from_fn(|i| f(qd + i)));
        s.clearance_mm.push(f(clear));
    }
    Ok(s)
}

/// A run as listed in `summary.json`.
#[derive(Clone, Debug)]
struct RunInfo {
    scenario: String,
    layout: String,
    label: String,
    plant: String,
    period: Option<f64>,
    /// The `drive_gain_scale` of the run's variant, when it varies.
    gain_scale: Option<f64>,
    series: PathBuf,
    err_max_mm: Option<f64>,
}

/// Colour of the k-th series.
pub(crate) fn colour(k: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    PALETTE[k % PALETTE.len()]
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-9);
    (lo - pad * span)..(hi + pad * span)
}

/// The short line that stands for a series in a legend.
fn legend_mark(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style)
}

pub(crate) type Err = anyhow::Error;
pub(crate) fn de<E: std::fmt::Debug>(e: E) -> Err {
    anyhow!("drawing failed: {e:?}")
}

/// Everything the figures of one (scenario, layout, mode, step period) show.
#[derive(Debug)]
pub struct GroupData<'a> {
    /// Title.
    pub title: String,
    /// (label, series) per method, in table order.
    pub runs: Vec<(String, &'a Series)>,
    /// The scenario, for the teaching points, the circle and the obstacles.
    pub scenario: Option<&'a Scenario>,
    /// The layout's name.
    pub layout: String,
    /// Safety distance [mm].
    pub safety_mm: f64,
}

fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let cross =
        |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Every `k`-th point of `points` (and the last), at most `max` of them: the path figures draw
/// smooth curves, and their SVGs stay small.
fn thin<T: Copy>(points: &[T], max: usize) -> Vec<T> {
    let k = points.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<T> = points.iter().step_by(k).copied().collect();
    if let Some(last) = points.last()
        && !(points.len() - 1).is_multiple_of(k)
    {
        out.push(*last);
    }
    out
}

/// Points drawn per curve of a path figure.
const PATH_POINTS: usize = 400;

/// The outline of an obstacle part projected on the base axes `a`, `b`: the convex hull of its
/// corners.
pub(crate) fn part_outline(part: &planner::obstacles::Part, a: usize, b: usize) -> Vec<(f64, f64)> {
    let corners: Vec<(f64, f64)> = (0..8)
        .map(|k| {
            let s = Vector3::new(
                if k & 1 == 0 { -1.0 } else { 1.0 },
                if k & 2 == 0 { -1.0 } else { 1.0 },
                if k & 4 == 0 { -1.0 } else { 1.0 },
            );
            let c = part.centre + part.rotation * part.half_extents.component_mul(&s);
            (c[a], c[b])
        })
        .collect();
    convex_hull(corners)
}

/// Target and actual tool path: three orthogonal projections and the circle's plane (radial
/// deviation magnified 50 times), teaching points and obstacles drawn (paper Figs. 13, 16, 17).
pub fn draw_path<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, g: &GroupData<'_>) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (title, rest) = root.split_vertically(40);
    title.titled(&format!("Tool path: {}", g.title), ("sans-serif", 22)).map_err(de)?;
    let panels = rest.split_evenly((2, 2));
    let Some((_, first)) = g.runs.first() else { return Ok(()) };
    let parts: Vec<&planner::obstacles::Part> = g
        .scenario
        .and_then(|s| s.layouts.get(&g.layout))
        .map(|o| o.iter().flat_map(|o| o.parts.iter()).collect())
        .unwrap_or_default();
    let teaching: Vec<Vector3<f64>> = g
        .scenario
        .map(|s| {
            s.path_circle
                .teaching_times(s.first_task().teaching_points)
                .iter()
                .map(|t| s.path_circle.sample(*t).pose.translation.vector)
                .collect()
        })
        .unwrap_or_default();
    let projections: [(&str, &str, usize, usize); 3] =
        [("x [m]", "y [m]", 0, 1), ("x [m]", "z [m]", 0, 2), ("y [m]", "z [m]", 1, 2)];
    for (panel, (xl, yl, a, b)) in panels.iter().zip(projections) {
        let xs = first.target.iter().map(|p| p[a]);
        let ys = first.target.iter().map(|p| p[b]);
        let (xr, yr) = (range(xs, 0.25), range(ys, 0.25));
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(56)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(de)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .x_desc(xl)
            .y_desc(yl)
            .light_line_style(WHITE)
            .draw()
            .map_err(de)?;
        for part in &parts {
            let hull = part_outline(part, a, b);
            chart
                .draw_series(std::iter::once(Polygon::new(hull, RGBColor(200, 200, 200).mix(0.5).filled())))
                .map_err(de)?;
        }
        chart
            .draw_series(LineSeries::new(
                thin(&first.target, PATH_POINTS).iter().map(|p| (p[a], p[b])),
                BLACK.stroke_width(1),
            ))
            .map_err(de)?
            .label("target")
            .legend(legend_mark(BLACK.into()));
        for (k, (label, s)) in g.runs.iter().enumerate() {
            let c = colour(k);
            chart
                .draw_series(LineSeries::new(
                    thin(&s.actual, PATH_POINTS).iter().map(|p| (p[a], p[b])),
                    c.stroke_width(2),
                ))
                .map_err(de)?
                .label(label.as_str())
                .legend(legend_mark(c.stroke_width(2)));
        }
        chart
            .draw_series(teaching.iter().map(|p| Circle::new((p[a], p[b]), 4, BLACK.filled())))
            .map_err(de)?;
        if a == 0 && b == 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(de)?;
        }
    }
    // The circle's plane, radial deviation x50.
    let panel = &panels[3];
    if let Some(sc) = g.scenario {
        let c = &sc.path_circle;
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
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .caption("circle plane, radial deviation x50 (clipped at +-0.6 R)", ("sans-serif", 14))
            .x_label_area_size(32)
            .y_label_area_size(56)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(de)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .x_desc("X1 [m]")
            .y_desc("Y1 [m]")
            .light_line_style(WHITE)
            .draw()
            .map_err(de)?;
        // Obstacle sections with the circle's plane (frame: x = X1, y = normal, z = -Y1).
        let plane = planner::Pose::from_parts(
            c.centre.into(),
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x1, z1, -y1])),
        );
        for part in &parts {
            if let Some(poly) = planner::clearance::section(part, 0.0, &plane) {
                let pts: Vec<(f64, f64)> = poly.iter().map(|p: &Vector2<f64>| (p.x, -p.y)).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        pts,
                        RGBColor(200, 200, 200).mix(0.7).filled(),
                    )))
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
        chart
            .draw_series(teaching.iter().map(|p| Circle::new(to_plane(p), 4, BLACK.filled())))
            .map_err(de)?;
    }
    root.present().map_err(de)?;
    Ok(())
}

fn teaching_instants(g: &GroupData<'_>) -> Vec<f64> {
    g.scenario.map(|s| s.path_circle.teaching_times(s.first_task().teaching_points)).unwrap_or_default()
}

/// Position error against time, one line per method, teaching instants marked (Figs. 14, 15).
pub fn draw_error<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, g: &GroupData<'_>) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let t_end = g.runs.iter().flat_map(|(_, s)| s.t.last().copied()).fold(1.0, f64::max);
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
        .build_cartesian_2d(0.0..t_end, (1e-4f64..e_max * 2.0).log_scale())
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("time [s]")
        .y_desc("|s(t) - x(t)| [mm]")
        .draw()
        .map_err(de)?;
    for t in teaching_instants(g) {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(t, 1e-4), (t, e_max * 2.0)], BLACK.mix(0.3))))
            .map_err(de)?;
    }
    for (k, (label, s)) in g.runs.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(
                s.t.iter().zip(&s.err_mm).map(|(t, e)| (*t, e.max(1e-4))),
                c.stroke_width(2),
            ))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(de)?;
    root.present().map_err(de)?;
    Ok(())
}

/// Joint velocities of `cp` and `cp-opt` against time, one panel each (Fig. 18).
pub fn draw_joint_velocities<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    g: &GroupData<'_>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let chosen: Vec<&(String, &Series)> = g.runs.iter().filter(|(l, _)| l == "cp" || l == "cp-opt").collect();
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
        for j in 0..planner::DOF {
            let c = colour(j);
            chart
                .draw_series(LineSeries::new(
                    s.t.iter().zip(&s.qdot).map(|(t, q)| (*t, q[j])),
                    c.stroke_width(1),
                ))
                .map_err(de)?
                .label(format!("J{}", j + 1))
                .legend(legend_mark(c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(de)?;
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
        .fold(g.safety_mm * 2.0, f64::max);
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
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, g.safety_mm), (t_end, g.safety_mm)],
            BLACK.stroke_width(2),
        )))
        .map_err(de)?
        .label("safety distance")
        .legend(legend_mark(BLACK.stroke_width(2)));
    for (k, (label, s)) in g.runs.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(
                s.t.iter().zip(&s.clearance_mm).filter(|(_, v)| v.is_finite()).map(|(t, v)| (*t, *v)),
                c.stroke_width(2),
            ))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(de)?;
    root.present().map_err(de)?;
    Ok(())
}

/// Largest error against the step period, one line per method, log scale.
pub fn draw_err_vs_period<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Err> {
    draw_err_against(
        root,
        &format!("Largest error against the step period: {title}"),
        "step period T [s]",
        lines,
    )
}

/// Largest error against the drive gain scale (K and D of the impedance drive, Kv and Ki of
/// the velocity loop, times the scale), one line per method, log scale.
pub fn draw_err_vs_stiffness<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Err> {
    draw_err_against(
        root,
        &format!("Largest error against drive stiffness: {title}"),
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
    chart.configure_mesh().max_light_lines(1).x_desc(x_desc).y_desc("err_max [mm]").draw().map_err(de)?;
    for (k, (label, pts)) in lines.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(de)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(de)?;
    root.present().map_err(de)?;
    Ok(())
}

/// Renders `draw` to `<stem>.png` (size `size`) and `<stem>.svg`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn render(
    stem: &Path,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), Err>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), Err>,
) -> anyhow::Result<()> {
    register_font();
    // Not with_extension: stems carry step periods like "T0.75_path".
    let png = PathBuf::from(format!("{}.png", stem.display()));
    let svg = PathBuf::from(format!("{}.svg", stem.display()));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw(&root).with_context(|| format!("drawing {}", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_svg(&root).with_context(|| format!("drawing {}", svg.display()))?;
    }
    Ok(())
}

macro_rules! both {
    ($stem:expr, $size:expr, $f:ident, $($arg:expr),*) => {
        render($stem, $size, |r| $f(r, $($arg),*), |r| $f(r, $($arg),*))
    };
}

pub(crate) fn safe(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' }).collect()
}

/// Draws every figure of the sweep in `out` into `out/figures/` and writes `out/index.html`.
/// Returns the number of figures.
///
/// # Errors
/// Missing `summary.json`, unreadable series, drawing or I/O errors.
pub fn plot(out: &Path) -> anyhow::Result<usize> {
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json"))
            .with_context(|| format!("{} has no summary.json: run `harness sweep` first", out.display()))?,
    )?;
    let mut scenarios: BTreeMap<String, Scenario> = BTreeMap::new();
    for s in summary["scenarios"].as_array().into_iter().flatten() {
        let (Some(name), Some(path)) = (s["name"].as_str(), s["path"].as_str()) else { continue };
        if let Ok(sc) = Scenario::load(Path::new(path)) {
            scenarios.insert(name.to_string(), sc);
        }
    }
    let runs: Vec<RunInfo> = summary["runs"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|r| r["error"].is_null())
        .map(|r| {
            let method = r["method"].as_str().unwrap_or_default().to_string();
            let variant = r["variant"].as_str().unwrap_or_default();
            RunInfo {
                scenario: r["scenario"].as_str().unwrap_or_default().to_string(),
                layout: r["layout"].as_str().unwrap_or_default().to_string(),
                label: if variant.is_empty() { method.clone() } else { format!("{method} [{variant}]") },
                plant: r["plant"].as_str().or_else(|| r["mode"].as_str()).unwrap_or_default().to_string(),
                gain_scale: variant
                    .split(',')
                    .find_map(|kv| kv.strip_prefix("drive_gain_scale="))
                    .and_then(|v| v.parse().ok()),
                period: r["step_period_s"].as_f64(),
                series: out.join(r["series"].as_str().unwrap_or_default()),
                err_max_mm: r["metrics"]["err_max_mm"].as_f64(),
            }
        })
        .collect();
    // Generated layouts get the family figures, not figures of their own.
    let is_member = |r: &RunInfo| {
        scenarios.get(&r.scenario).map_or(r.layout.contains('#'), |sc| sc.family_of(&r.layout).is_some())
    };
    let (members, runs): (Vec<RunInfo>, Vec<RunInfo>) = runs.into_iter().partition(|r| is_member(r));
    let mut series: BTreeMap<PathBuf, Series> = BTreeMap::new();
    for r in &runs {
        if !series.contains_key(&r.series) {
            series.insert(r.series.clone(), read_series(&r.series)?);
        }
    }
    let mut figures: Vec<Figure> = Vec::new();
    let mut pages: Vec<TablePages> = Vec::new();
    crate::report::replay::write_assets(out)?;
    // Groups by scenario, layout and plant; common runs join every step period.
    let mut keys: Vec<(String, String, String)> =
        runs.iter().map(|r| (r.scenario.clone(), r.layout.clone(), r.plant.clone())).collect();
    keys.sort();
    keys.dedup();
    for (scenario, layout, mode) in keys {
        let mine: Vec<&RunInfo> =
            runs.iter().filter(|r| r.scenario == scenario && r.layout == layout && r.plant == mode).collect();
        let mut periods: Vec<f64> = mine.iter().filter_map(|r| r.period).collect();
        periods.sort_by(|a, b| b.total_cmp(a));
        periods.dedup();
        let sc = scenarios.get(&scenario);
        let safety_mm = 20.0;
        let section = format!("{scenario}, layout {layout}, {mode}");
        let dir = out.join("figures").join(safe(&scenario)).join(safe(&layout)).join(safe(&mode));
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let has_obstacles = sc.and_then(|s| s.layouts.get(&layout)).is_some_and(|o| !o.is_empty());
        for t in periods.iter().copied().chain(if periods.is_empty() { Some(f64::NAN) } else { None }) {
            let mut group: Vec<&RunInfo> =
                mine.iter().copied().filter(|r| r.period.is_none() || r.period == Some(t)).collect();
            group.sort_by(|a, b| a.label.cmp(&b.label));
            let data = GroupData {
                title: if t.is_nan() {
                    format!("{scenario}, {layout}, {mode}")
                } else {
                    format!("{scenario}, {layout}, {mode}, T = {} s", crate::sweep::fmt_period(t))
                },
                runs: group.iter().map(|r| (r.label.clone(), &series[&r.series])).collect(),
                scenario: sc,
                layout: layout.clone(),
                safety_mm,
            };
            let tag =
                if t.is_nan() { "all".to_string() } else { format!("T{}", crate::sweep::fmt_period(t)) };
            let rel = |name: &str| {
                format!("figures/{}/{}/{}/{tag}_{name}", safe(&scenario), safe(&layout), safe(&mode))
            };
            both!(&dir.join(format!("{tag}_path")), (1200, 900), draw_path, &data)?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("path"),
                caption: format!("Target vs actual tool path, {}", data.title),
            });
            both!(&dir.join(format!("{tag}_error")), (1100, 500), draw_error, &data)?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("error"),
                caption: format!("Position error vs time, {}", data.title),
            });
            if data.runs.iter().any(|(l, _)| l == "cp" || l == "cp-opt") {
                both!(
                    &dir.join(format!("{tag}_joint_velocities")),
                    (1100, 700),
                    draw_joint_velocities,
                    &data
                )?;
                figures.push(Figure {
                    section: section.clone(),
                    file: rel("joint_velocities"),
                    caption: format!("Joint velocities of cp and cp-opt, {}", data.title),
                });
            }
            if has_obstacles {
                both!(&dir.join(format!("{tag}_clearance")), (1100, 500), draw_clearance, &data)?;
                figures.push(Figure {
                    section: section.clone(),
                    file: rel("clearance"),
                    caption: format!("Clearance vs time, {}", data.title),
                });
            }
            // The table's 3D replay and static strip.
            if let (Some(sc), false) = (sc, t.is_nan()) {
                let stem = table_stem(&scenario, &layout, &mode, &tag);
                let replay_file = format!("replay/{stem}.html");
                let view = crate::report::TableView {
                    title: data.title.clone(),
                    scenario: sc,
                    layout: &layout,
                    runs: data.runs.clone(),
                };
                crate::report::replay::write_page(out, &replay_file, "../assets", &view)?;
                crate::report::strip::write_strip(out, &stem, &view)?;
                pages.push(TablePages {
                    scenario: scenario.clone(),
                    layout: layout.clone(),
                    plant: mode.clone(),
                    period: crate::sweep::fmt_period(t),
                    replay: replay_file,
                    strip: format!("strips/{stem}"),
                });
            }
        }
        // Largest error against the step period.
        let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for r in &mine {
            let Some(e) = r.err_max_mm else { continue };
            match r.period {
                Some(t) => lines.entry(r.label.clone()).or_default().push((t, e)),
                None => {
                    let pts = lines.entry(r.label.clone()).or_default();
                    pts.extend(periods.iter().map(|t| (*t, e)));
                }
            }
        }
        if periods.len() > 1 {
            let lines: Vec<(String, Vec<(f64, f64)>)> = lines
                .into_iter()
                .map(|(l, mut p)| {
                    p.sort_by(|a, b| a.0.total_cmp(&b.0));
                    (l, p)
                })
                .collect();
            let title = format!("{scenario}, {layout}, {mode}");
            both!(&dir.join("err_vs_period"), (1000, 550), draw_err_vs_period, &title, &lines)?;
            figures.push(Figure {
                section: section.clone(),
                file: format!("figures/{}/{}/{}/err_vs_period", safe(&scenario), safe(&layout), safe(&mode)),
                caption: format!("Largest error against the step period, {title}"),
            });
        }
        // Largest error against the drive stiffness, per step period, when the gains vary.
        for t in &periods {
            let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for r in mine.iter().filter(|r| r.period.is_none() || r.period == Some(*t)) {
                let (Some(scale), Some(e)) = (r.gain_scale, r.err_max_mm) else { continue };
                let label = r.label.split(" [").next().unwrap_or_default().to_string();
                let rest: Vec<&str> = r
                    .label
                    .split_once(" [")
                    .map(|(_, v)| {
                        v.trim_end_matches(']')
                            .split(',')
                            .filter(|kv| !kv.starts_with("drive_gain_scale="))
                            .collect()
                    })
                    .unwrap_or_default();
                let label = if rest.is_empty() { label } else { format!("{label} [{}]", rest.join(",")) };
                lines.entry(label).or_default().push((scale, e));
            }
            if lines.values().any(|p| p.len() > 1) {
                let lines: Vec<(String, Vec<(f64, f64)>)> = lines
                    .into_iter()
                    .map(|(l, mut p)| {
                        p.sort_by(|a, b| a.0.total_cmp(&b.0));
                        (l, p)
                    })
                    .collect();
                let tag = format!("T{}", crate::sweep::fmt_period(*t));
                let title = format!("{scenario}, {layout}, {mode}, T = {} s", crate::sweep::fmt_period(*t));
                both!(
                    &dir.join(format!("{tag}_err_vs_stiffness")),
                    (1000, 550),
                    draw_err_vs_stiffness,
                    &title,
                    &lines
                )?;
                figures.push(Figure {
                    section: section.clone(),
                    file: format!(
                        "figures/{}/{}/{}/{tag}_err_vs_stiffness",
                        safe(&scenario),
                        safe(&layout),
                        safe(&mode)
                    ),
                    caption: format!("Largest error against drive stiffness, {title}"),
                });
            }
        }
    }
    family_figures(out, &members, &scenarios, &mut figures)?;
    crate::report::write_index(out, &figures, &pages)?;
    Ok(figures.len() * 2)
}

/// Per scenario, family, plant and step period: the empirical CDF of `err_max_mm` per method
/// over the layouts, and the paired scatter of `common` against `cp-opt` per layout.
fn family_figures(
    out: &Path,
    members: &[RunInfo],
    scenarios: &BTreeMap<String, Scenario>,
    figures: &mut Vec<Figure>,
) -> anyhow::Result<()> {
    let family = |r: &RunInfo| r.layout.split('#').next().unwrap_or_default().to_string();
    let mut keys: Vec<(String, String, String)> =
        members.iter().map(|r| (r.scenario.clone(), family(r), r.plant.clone())).collect();
    keys.sort();
    keys.dedup();
    for (scenario, fam, plant) in keys {
        let mine: Vec<&RunInfo> = members
            .iter()
            .filter(|r| r.scenario == scenario && family(r) == fam && r.plant == plant)
            .collect();
        let mut periods: Vec<f64> = match scenarios.get(&scenario) {
            Some(sc) => sc.step_periods_s(),
            None => mine.iter().filter_map(|r| r.period).collect(),
        };
        periods.sort_by(|a, b| b.total_cmp(a));
        periods.dedup();
        let dir =
            out.join("figures").join(safe(&scenario)).join(safe(&format!("family-{fam}"))).join(safe(&plant));
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let section = format!("{scenario}, family {fam}, {plant}");
        for t in periods {
            let at_t: Vec<&&RunInfo> =
                mine.iter().filter(|r| r.period.is_none() || r.period == Some(t)).collect();
            let mut by_method: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
            for r in &at_t {
                if let Some(e) = r.err_max_mm {
                    by_method.entry(r.label.clone()).or_default().insert(r.layout.clone(), e);
                }
            }
            let tag = format!("T{}", crate::sweep::fmt_period(t));
            let title = format!("{scenario}, family {fam}, {plant}, T = {} s", crate::sweep::fmt_period(t));
            let lines: Vec<(String, Vec<f64>)> = by_method
                .iter()
                .map(|(m, v)| {
                    let mut e: Vec<f64> = v.values().copied().collect();
                    e.sort_by(f64::total_cmp);
                    (m.clone(), e)
                })
                .collect();
            let rel = |name: &str| {
                format!(
                    "figures/{}/{}/{}/{tag}_{name}",
                    safe(&scenario),
                    safe(&format!("family-{fam}")),
                    safe(&plant)
                )
            };
            both!(&dir.join(format!("{tag}_ecdf")), (1000, 550), draw_ecdf, &title, &lines)?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("ecdf"),
                caption: format!("Empirical CDF of the largest error over the layouts, {title}"),
            });
            if let (Some(common), Some(opt)) = (by_method.get("common"), by_method.get("cp-opt")) {
                let points: Vec<(f64, f64)> =
                    opt.iter().filter_map(|(layout, e)| common.get(layout).map(|c| (*e, *c))).collect();
                both!(&dir.join(format!("{tag}_paired")), (700, 650), draw_paired, &title, &points)?;
                figures.push(Figure {
                    section: section.clone(),
                    file: rel("paired"),
                    caption: format!("common against cp-opt per layout, {title}"),
                });
            }
        }
    }
    Ok(())
}

/// Empirical CDF of each method's largest error over a family's layouts, log x.
pub fn draw_ecdf<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    lines: &[(String, Vec<f64>)],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (lo, hi) = lines
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo / 1.5, hi * 1.5) } else { (1e-3, 1.0) };
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("Largest error over the layouts: {title}"), ("sans-serif", 18))
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.0)
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("err_max [mm]")
        .y_desc("fraction of layouts")
        .draw()
        .map_err(de)?;
    for (k, (label, v)) in lines.iter().enumerate() {
        let c = colour(k);
        let n = v.len().max(1) as f64;
        let mut pts = Vec::with_capacity(2 * v.len());
        for (i, e) in v.iter().enumerate() {
            let e = e.max(lo);
            pts.push((e, i as f64 / n));
            pts.push((e, (i + 1) as f64 / n));
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(de)?
            .label(format!("{label} ({} layouts)", v.len()))
            .legend(legend_mark(c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(de)?;
    root.present().map_err(de)?;
    Ok(())
}

/// `common`'s largest error against `cp-opt`'s on the same layout, log-log, with the
/// diagonal: points above it are layouts where cp-opt wins.
pub fn draw_paired<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    points: &[(f64, f64)],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (lo, hi) = points
        .iter()
        .flat_map(|(a, b)| [*a, *b])
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo / 1.5, hi * 1.5) } else { (1e-3, 1.0) };
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("Per layout: {title}"), ("sans-serif", 16))
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d((lo..hi).log_scale(), (lo..hi).log_scale())
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("cp-opt err_max [mm]")
        .y_desc("common err_max [mm]")
        .draw()
        .map_err(de)?;
    chart
        .draw_series(LineSeries::new([(lo, lo), (hi, hi)], BLACK.stroke_width(1)))
        .map_err(de)?
        .label("equal")
        .legend(legend_mark(BLACK.stroke_width(1)));
    let c = colour(0);
    chart
        .draw_series(points.iter().map(|(x, y)| Circle::new((x.max(lo), y.max(lo)), 4, c.filled())))
        .map_err(de)?
        .label(format!("{} layouts", points.len()))
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(de)?;
    root.present().map_err(de)?;
    Ok(())
}
