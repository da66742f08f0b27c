//! The static strip of one table, for papers: every method's arm at the teaching points and at
//! its moment of smallest clearance, in a side view (x-z) and a top view (x-y), with the
//! obstacles and the target circle, drawn with plotters as SVG (vector, for papers; a PNG of
//! every table would double the report's size). At most [`MAX_ROWS`] methods of a table.

use nalgebra::Vector3;
use planner::JointVector;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::pages::TableView;
use super::style::{Err, colour, de, part_outline};
use crate::run::series::Series;
use crate::scenario::Scenario;

/// The link polyline of the arm at `q` in the base frame: the base origin, then every link
/// segment's end points.
fn arm_polyline(sc: &Scenario, q: &JointVector) -> Vec<Vector3<f64>> {
    let chain = sc.model.chain();
    let poses = chain.body_poses(q);
    let mut pts = vec![Vector3::zeros()];
    for s in chain.link_segments() {
        let p = &poses[s.body];
        for e in [s.start_body, s.end_body] {
            let w = p.rotation * e + p.translation.vector;
            if pts.last().is_none_or(|l| (l - w).norm() > 1e-9) {
                pts.push(w);
            }
        }
    }
    pts.push(sc.model.fk(q).translation.vector);
    pts
}

/// Methods drawn per strip (the first of the table).
pub const MAX_ROWS: usize = 8;

/// Draws the strip: one row per method, side and top view.
///
/// # Errors
/// Drawing errors.
pub fn draw_strip<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    strip: &TableView<'_>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (title, rest) = root.split_vertically(36);
    title
        .titled(
            &format!(
                "Arm at the teaching points (grey) and at its smallest clearance (colour): {}",
                strip.title
            ),
            ("sans-serif", 18),
        )
        .map_err(de)?;
    let sc = strip.scenario;
    let parts: Vec<&robot::obstacles::Part> = sc
        .layouts
        .get(strip.layout)
        .map(|o| o.iter().flat_map(|o| o.parts.iter()).collect())
        .unwrap_or_default();
    let circle = &sc.task_path;
    let ring: Vec<Vector3<f64>> = (0..=120)
        .map(|k| circle.sample(circle.duration_s() * k as f64 / 120.0).pose.translation.vector)
        .collect();
    let teaching = circle.teaching_times(sc.first_task().teaching_points);
    let shown = &strip.runs[..strip.runs.len().min(MAX_ROWS)];
    let rows = rest.split_evenly((shown.len().max(1), 2));
    for (k, (label, series)) in shown.iter().enumerate() {
        let arms = RowArms::of(sc, series, &teaching);
        for (view, (a, b, xl, yl)) in
            [(0, 2, "x [m]", "z [m]"), (0, 1, "x [m]", "y [m]")].into_iter().enumerate()
        {
            let panel = &rows[2 * k + view];
            let caption = match (&arms.closest, view) {
                (Some((_, c, t)), 0) => {
                    format!("{label}: side; smallest clearance {c:.1} mm at t = {t:.1} s")
                }
                (None, 0) => format!("{label}: side"),
                _ => format!("{label}: top"),
            };
            draw_view(panel, caption, (a, b, xl, yl), &parts, &ring, &arms, colour(k))?;
        }
    }
    root.present().map_err(de)?;
    Ok(())
}

/// The arm polylines of one method's row: at each teaching point, and at its moment of
/// smallest clearance with that clearance [mm] and time [s] (none when no clearance is finite).
struct RowArms {
    poses: Vec<Vec<Vector3<f64>>>,
    closest: Option<(Vec<Vector3<f64>>, f64, f64)>,
}

impl RowArms {
    /// The arms of `series` at the `teaching` instants (the first sample at or after each) and
    /// at its smallest finite clearance.
    fn of(sc: &Scenario, series: &Series, teaching: &[f64]) -> Self {
        let at = |t: f64| {
            let i = series.t.iter().position(|s| *s >= t - 1e-9).unwrap_or(series.t.len().saturating_sub(1));
            JointVector::from(series.q[i])
        };
        let poses: Vec<Vec<Vector3<f64>>> = teaching.iter().map(|t| arm_polyline(sc, &at(*t))).collect();
        let closest = series
            .clearance_mm
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, c)| (arm_polyline(sc, &JointVector::from(series.q[i])), *c, series.t[i]));
        RowArms { poses, closest }
    }
}

/// One view of a row onto axes `a`, `b`: its range fitted to the arms and the circle, the
/// obstacles, the circle, the arms at the teaching points in grey and the closest one in
/// `colour`.
fn draw_view<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    caption: String,
    (a, b, xl, yl): (usize, usize, &str, &str),
    parts: &[&robot::obstacles::Part],
    ring: &[Vector3<f64>],
    arms: &RowArms,
    colour: RGBColor,
) -> Result<(), Err> {
    let all =
        arms.poses.iter().flatten().chain(ring.iter()).chain(arms.closest.iter().flat_map(|c| c.0.iter()));
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in all {
        for (i, axis) in [a, b].into_iter().enumerate() {
            lo[i] = lo[i].min(p[axis]);
            hi[i] = hi[i].max(p[axis]);
        }
    }
    let pad = 0.08;
    let mut chart = ChartBuilder::on(panel)
        .margin(6)
        .caption(caption, ("sans-serif", 14))
        .x_label_area_size(28)
        .y_label_area_size(44)
        .build_cartesian_2d(lo[0] - pad..hi[0] + pad, lo[1] - pad..hi[1] + pad)
        .map_err(de)?;
    chart.configure_mesh().disable_mesh().x_desc(xl).y_desc(yl).draw().map_err(de)?;
    for part in parts {
        chart
            .draw_series(std::iter::once(Polygon::new(
                part_outline(part, a, b),
                RGBColor(160, 120, 60).mix(0.35).filled(),
            )))
            .map_err(de)?;
    }
    chart
        .draw_series(LineSeries::new(ring.iter().map(|p| (p[a], p[b])), BLACK.stroke_width(1)))
        .map_err(de)?;
    for pose in &arms.poses {
        chart
            .draw_series(LineSeries::new(
                pose.iter().map(|p| (p[a], p[b])),
                RGBColor(150, 150, 150).stroke_width(2),
            ))
            .map_err(de)?;
    }
    if let Some((pose, _, _)) = &arms.closest {
        chart
            .draw_series(LineSeries::new(pose.iter().map(|p| (p[a], p[b])), colour.stroke_width(3)))
            .map_err(de)?;
    }
    Ok(())
}

/// Writes the strip of `view` to `out/strips/<stem>.svg`, sized to its rows.
///
/// # Errors
/// The folder cannot be created or the drawing fails (the message names the file).
pub fn write_strip(out: &std::path::Path, stem: &str, view: &TableView<'_>) -> anyhow::Result<()> {
    use anyhow::Context;
    let dir = out.join("strips");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let rows = view.runs.len().clamp(1, MAX_ROWS) as u32;
    let svg = dir.join(format!("{stem}.svg"));
    let root = SVGBackend::new(&svg, (1100, 40 + 240 * rows)).into_drawing_area();
    draw_strip(&root, view).with_context(|| format!("drawing {}", svg.display()))?;
    Ok(())
}
