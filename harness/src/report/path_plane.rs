//! The fourth panel of the path figure off the circle: the path in its best-fit plane (the
//! plane of a planar seam or pick, the least-squares one of a spatial path), each method's
//! deviation from the nearest target point magnified (up to 50 times, as far as the panel
//! holds the largest, the factor in its title), the obstacles' sections with
//! that plane, the teaching points. The circle's own panel (`super::run_figures`) shows the
//! radial deviation in the circle's plane; this is its counterpart for any path.

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot_area::{Rect, View, chart, clip_polygon, clip_polyline, data_area};
use super::style::{Err, colour, de, thin};
use crate::run::series::Series;

/// Points drawn per curve.
const POINTS: usize = 400;

/// The most the deviation from the path is magnified: less when the largest deviation would
/// then reach past a quarter of the panel.
const MAGNIFY: f64 = 50.0;

/// The centroid and the frame (first principal direction, second, normal) of `points`.
fn best_fit(points: &[Vector3<f64>]) -> (Vector3<f64>, [Vector3<f64>; 3]) {
    let n = points.len().max(1) as f64;
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p) / n;
    let cov = points.iter().fold(Matrix3::zeros(), |a, p| a + (p - c) * (p - c).transpose()) / n;
    let eig = cov.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|a, b| eig.eigenvalues[*b].total_cmp(&eig.eigenvalues[*a]));
    let u = eig.eigenvectors.column(order[0]).into_owned();
    let mut normal = eig.eigenvectors.column(order[2]).into_owned();
    // A straight line has no plane of its own: any normal across it does.
    if normal.norm() < 0.5 {
        normal = u.cross(&Vector3::z()).try_normalize(1e-9).unwrap_or_else(Vector3::y);
    }
    if normal.z < 0.0 {
        normal = -normal;
    }
    let v = normal.cross(&u);
    (c, [u, v, normal])
}

/// A plot area in pixels: the x and the y range.
type PixelArea = (std::ops::Range<i32>, std::ops::Range<i32>);

/// Draws the panel for the runs' series `runs` (the first's target is the path); returns its
/// plot area in pixels and in metres.
pub(crate) fn draw_path_plane<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    runs: &[&Series],
    first: &Series,
    parts: &[&robot::obstacles::Part],
    teaching: &[Vector3<f64>],
) -> Result<(PixelArea, Rect), Err> {
    let target = thin(&first.target, POINTS);
    let (c, [u, v, normal]) = best_fit(&target);
    let flat = |p: &Vector3<f64>| ((p - c).dot(&u), (p - c).dot(&v));
    // Each actual point: its nearest target point and its deviation from it.
    let nearest = |actual: &[Vector3<f64>]| -> Vec<(Vector3<f64>, Vector3<f64>)> {
        thin(actual, POINTS)
            .iter()
            .map(|p| {
                let near =
                    target.iter().min_by(|a, b| (*a - p).norm().total_cmp(&(*b - p).norm())).unwrap_or(p);
                (*near, p - near)
            })
            .collect()
    };
    let runs: Vec<Vec<(Vector3<f64>, Vector3<f64>)>> = runs.iter().map(|s| nearest(&s.actual)).collect();
    let extent = target.iter().map(|p| (p - c).norm()).fold(0.01, f64::max) * 1.4;
    let largest = runs.iter().flatten().map(|(_, d)| d.norm()).fold(0.0, f64::max);
    let magnify = if largest > 0.0 { (0.25 * extent / largest).clamp(1.0, MAGNIFY).floor() } else { MAGNIFY };
    let body = panel
        .titled(&format!("path's best-fit plane, deviation x{magnify:.0}"), ("sans-serif", 14))
        .map_err(de)?;
    let view = View { centre: Vector3::zeros(), half_m: Vector3::new(extent, extent, extent) };
    let square: Rect = view.rect(0, 1, data_area(body.dim_in_pixel()));
    let mut chart = chart(&body, &square, ("u [m]", "v [m]"), None)?;
    let pixels = (chart.plotting_area().get_pixel_range(), square.clone());
    // Obstacle sections with the plane (frame: x = u, y = normal, z = -v, as the circle's).
    let plane = planner::Pose::from_parts(
        c.into(),
        Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[u, normal, -v])),
    );
    for part in parts {
        if let Some(poly) = planner::clearance::section(part, 0.0, &plane) {
            let pts: Vec<(f64, f64)> = poly.iter().map(|p: &Vector2<f64>| (p.x, -p.y)).collect();
            let pts = clip_polygon(&pts, &square);
            if pts.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        pts,
                        RGBColor(200, 200, 200).mix(0.7).filled(),
                    )))
                    .map_err(de)?;
            }
        }
    }
    for piece in clip_polyline(target.iter().map(flat), &square) {
        chart.draw_series(LineSeries::new(piece, BLACK.stroke_width(1))).map_err(de)?;
    }
    for (k, run) in runs.iter().enumerate() {
        let shown = run.iter().map(|(near, d)| flat(&(near + d * magnify)));
        for piece in clip_polyline(shown, &square) {
            chart.draw_series(LineSeries::new(piece, colour(k).stroke_width(2))).map_err(de)?;
        }
    }
    chart.draw_series(teaching.iter().map(|p| Circle::new(flat(p), 4, BLACK.filled()))).map_err(de)?;
    Ok(pixels)
}
