//! Where a figure's data goes on the page: equal-aspect views of 3D points in the three
//! axis-plane projections, tick labels with as many decimals as it takes to tell them apart,
//! and clipping of lines and polygons to the plot area.
//!
//! Why: a path figure took each projection's range from the target alone, so a horizontal
//! circle's x-z panel spanned micrometres (every tick read "0.35", the actual path's noise
//! filled the panel), and plotters draws whatever lies outside the axes into the labels and
//! the title; an obstacle outside that micrometre window was in no panel. One view box for
//! all three projections, the same metres per pixel on both axes of a panel, and clipping
//! here make the figure right for a circle in any orientation.

use std::ops::Range;

use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::style::{Err, de};

/// A plot area in data coordinates: the x and the y range.
pub type Rect = (Range<f64>, Range<f64>);

/// The axis-plane projections of a 3D figure: axis labels and the indices of the coordinates
/// on the horizontal and the vertical axis.
pub const PROJECTIONS: [(&str, &str, usize, usize); 3] =
    [("x [m]", "y [m]", 0, 1), ("x [m]", "z [m]", 0, 2), ("y [m]", "z [m]", 1, 2)];

/// Tick labels per axis.
pub const TICKS: usize = 6;

/// A chart of metres on both axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Margin and label areas of a panel [px].
const MARGIN_PX: u32 = 8;
const X_LABELS_PX: u32 = 32;
const Y_LABELS_PX: u32 = 56;

/// The data area a panel of `px` pixels leaves inside its margin and label areas [px], what
/// [`View::rect`] fits to.
pub(crate) fn data_area(px: (u32, u32)) -> (u32, u32) {
    (px.0.saturating_sub(2 * MARGIN_PX + Y_LABELS_PX), px.1.saturating_sub(2 * MARGIN_PX + X_LABELS_PX))
}

/// A chart of `r` on `panel` with its mesh drawn: axis labels `xl`, `yl`, [`TICKS`] ticks each
/// with the decimals that tell them apart, one light line per tick, and `caption` above.
///
/// # Errors
/// Drawing errors.
pub(crate) fn chart<'a, DB: DrawingBackend>(
    panel: &'a DrawingArea<DB, Shift>,
    r: &Rect,
    (xl, yl): (&str, &str),
    caption: Option<&str>,
) -> Result<Chart<'a, DB>, Err> {
    let (dx, dy) = (decimals(&r.0, TICKS), decimals(&r.1, TICKS));
    let mut builder = ChartBuilder::on(panel);
    builder.margin(MARGIN_PX).x_label_area_size(X_LABELS_PX).y_label_area_size(Y_LABELS_PX);
    if let Some(c) = caption {
        builder.caption(c, ("sans-serif", 14));
    }
    let mut chart = builder.build_cartesian_2d(r.0.clone(), r.1.clone()).map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_label_formatter(&|v| tick_label(*v, dx))
        .y_label_formatter(&|v| tick_label(*v, dy))
        .x_desc(xl)
        .y_desc(yl)
        .light_line_style(WHITE)
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// The smallest half-extent of a view [m]: a view of one point still spans 2 mm.
const MIN_HALF_M: f64 = 1e-3;

/// How far the context (obstacles) may widen a view beyond its focus (the path): a box a
/// metre away shows as a box at the edge rather than shrinking a 10 cm circle to a dot.
const CONTEXT_REACH: f64 = 3.0;

/// An axis-aligned box in the base frame that every projection of a figure shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Centre [m].
    pub centre: Vector3<f64>,
    /// Half-extent along x, y and z [m].
    pub half_m: Vector3<f64>,
}

impl View {
    /// The box around the `focus` points (the path, which must be shown whole) grown to hold
    /// the `context` points (obstacle corners) as far as three times the focus's
    /// largest half-extent from its centre, then padded by the fraction `pad`. Non-finite
    /// points are ignored; with no finite focus point the view is the unit box at the origin.
    pub fn around(focus: &[Vector3<f64>], context: &[Vector3<f64>], pad: f64) -> Self {
        let finite = |p: &&Vector3<f64>| p.iter().all(|v| v.is_finite());
        let bounds = |points: &mut dyn Iterator<Item = Vector3<f64>>| {
            points.fold(None, |acc: Option<(Vector3<f64>, Vector3<f64>)>, p| {
                Some(acc.map_or((p, p), |(lo, hi)| (lo.inf(&p), hi.sup(&p))))
            })
        };
        let Some((lo, hi)) = bounds(&mut focus.iter().filter(finite).copied()) else {
            return Self { centre: Vector3::zeros(), half_m: Vector3::repeat(0.5) };
        };
        let (centre, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        let reach = half.max().max(MIN_HALF_M) * CONTEXT_REACH;
        let window = |p: Vector3<f64>| centre + (p - centre).map(|d| d.clamp(-reach, reach));
        let (lo, hi) = bounds(&mut context.iter().filter(finite).map(|p| window(*p)))
            .map_or((lo, hi), |(clo, chi)| (lo.inf(&clo), hi.sup(&chi)));
        let (centre, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        Self { centre, half_m: half.map(|h| (h * (1.0 + pad)).max(MIN_HALF_M)) }
    }

    /// The ranges of projection (`a`, `b`) on a plot area of `px` pixels (width, height):
    /// the same metres per pixel on both axes, the box's extent in both fitting.
    pub fn rect(&self, a: usize, b: usize, px: (u32, u32)) -> Rect {
        let (w, h) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
        let per_px = (2.0 * self.half_m[a] / w).max(2.0 * self.half_m[b] / h);
        let (hx, hy) = (per_px * w / 2.0, per_px * h / 2.0);
        ((self.centre[a] - hx)..(self.centre[a] + hx), (self.centre[b] - hy)..(self.centre[b] + hy))
    }
}

/// The ticks plotters puts on an axis of `range` with at most `n` labels.
pub fn ticks(range: &Range<f64>, n: usize) -> Vec<f64> {
    RangedCoordf64::from(range.clone()).key_points(n)
}

/// The fewest decimals (up to 9) that tell the ticks of `range` apart.
pub fn decimals(range: &Range<f64>, n: usize) -> usize {
    let points = ticks(range, n);
    (0..=9)
        .find(|d| {
            let labels: Vec<String> = points.iter().map(|v| tick_label(*v, *d)).collect();
            labels.windows(2).all(|w| w[0] != w[1])
        })
        .unwrap_or(9)
}

/// A tick's label with `d` decimals (`-0.00` written `0.00`).
pub fn tick_label(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

/// Whether `(x, y)` lies in `r`.
pub fn contains(r: &Rect, (x, y): (f64, f64)) -> bool {
    r.0.start <= x && x <= r.0.end && r.1.start <= y && y <= r.1.end
}

/// The parts of a polyline inside `r` (Liang-Barsky per segment): a line that leaves the area
/// ends at its edge and goes on where it comes back; a non-finite point breaks the line.
pub fn clip_polyline(points: impl IntoIterator<Item = (f64, f64)>, r: &Rect) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<(f64, f64)> = None;
    for p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            last = None;
            continue;
        }
        match last {
            None if contains(r, p) => {
                if !current.is_empty() {
                    pieces.push(std::mem::take(&mut current));
                }
                current.push(p);
            }
            None => {}
            Some(q) => match clip_segment(q, p, r) {
                Some((a, b)) => {
                    if current.last() != Some(&a) {
                        if current.len() > 1 {
                            pieces.push(std::mem::take(&mut current));
                        }
                        current = vec![a];
                    }
                    current.push(b);
                }
                None => {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                }
            },
        }
        last = Some(p);
    }
    pieces.push(current);
    pieces.retain(|piece| piece.len() > 1);
    pieces
}

/// The part of segment `p`-`q` inside `r`, if any (Liang-Barsky).
fn clip_segment(p: (f64, f64), q: (f64, f64), r: &Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    // Each edge as (direction along it, distance inside it): x >= start, x <= end, y likewise.
    for (den, dist) in
        [(-dx, p.0 - r.0.start), (dx, r.0.end - p.0), (-dy, p.1 - r.1.start), (dy, r.1.end - p.1)]
    {
        if den == 0.0 {
            if dist < 0.0 {
                return None;
            }
            continue;
        }
        let t = dist / den;
        if den < 0.0 {
            t0 = t0.max(t);
        } else {
            t1 = t1.min(t);
        }
        if t0 > t1 {
            return None;
        }
    }
    // The ends themselves where they are inside (p + 1 * (q - p) need not be q in floating
    // point, and a polyline whose pieces do not meet exactly would be cut at every point).
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// `poly` clipped to `r` (Sutherland-Hodgman; a convex or simple polygon stays one polygon,
/// possibly empty).
pub fn clip_polygon(poly: &[(f64, f64)], r: &Rect) -> Vec<(f64, f64)> {
    type Inside = fn(&Rect, (f64, f64)) -> bool;
    type Cross = fn(&Rect, (f64, f64), (f64, f64)) -> (f64, f64);
    let edges: [(Inside, Cross); 4] = [
        (|r, p| p.0 >= r.0.start, |r, a, b| (r.0.start, a.1 + (b.1 - a.1) * (r.0.start - a.0) / (b.0 - a.0))),
        (|r, p| p.0 <= r.0.end, |r, a, b| (r.0.end, a.1 + (b.1 - a.1) * (r.0.end - a.0) / (b.0 - a.0))),
        (|r, p| p.1 >= r.1.start, |r, a, b| (a.0 + (b.0 - a.0) * (r.1.start - a.1) / (b.1 - a.1), r.1.start)),
        (|r, p| p.1 <= r.1.end, |r, a, b| (a.0 + (b.0 - a.0) * (r.1.end - a.1) / (b.1 - a.1), r.1.end)),
    ];
    let mut out: Vec<(f64, f64)> = poly.to_vec();
    for (inside, cross) in edges {
        let input = std::mem::take(&mut out);
        for (i, &p) in input.iter().enumerate() {
            let prev = input[(i + input.len() - 1) % input.len()];
            match (inside(r, prev), inside(r, p)) {
                (true, true) => out.push(p),
                (true, false) => out.push(cross(r, prev, p)),
                (false, true) => {
                    out.push(cross(r, prev, p));
                    out.push(p);
                }
                (false, false) => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: Rect = (0.0..1.0, 0.0..1.0);

    #[test]
    fn a_line_leaving_the_area_ends_at_its_edge_and_resumes_where_it_returns() {
        let pieces = clip_polyline(
            [(0.5, 0.5), (0.5, 3.0), (0.7, 0.5), (f64::NAN, 0.0), (0.2, 0.2), (0.3, 0.3)],
            &UNIT,
        );
        let rounded: Vec<Vec<(f64, f64)>> = pieces
            .iter()
            .map(|p| p.iter().map(|(x, y)| ((x * 1e9).round() / 1e9, (y * 1e9).round() / 1e9)).collect())
            .collect();
        // (0.5, 3) -> (0.7, 0.5) comes back through y = 1 at x = 0.66.
        assert_eq!(
            rounded,
            vec![vec![(0.5, 0.5), (0.5, 1.0)], vec![(0.66, 1.0), (0.7, 0.5)], vec![(0.2, 0.2), (0.3, 0.3)]]
        );
        assert!(clip_polyline([(2.0, 2.0), (3.0, 3.0)], &UNIT).is_empty());
        // A line wholly inside is one piece, whatever its points' rounding.
        let wobbly: Vec<(f64, f64)> =
            (0..200).map(|k| (0.1 + f64::from(k) * 0.003, 0.35 + 1e-17 * f64::from(k % 3))).collect();
        assert_eq!(clip_polyline(wobbly.clone(), &UNIT), vec![wobbly]);
    }

    #[test]
    fn a_polygon_is_cut_at_the_edges() {
        let square = [(0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5)];
        let cut = clip_polygon(&square, &UNIT);
        let area: f64 = (0..cut.len())
            .map(|i| {
                let (a, b) = (cut[i], cut[(i + 1) % cut.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 0.25).abs() < 1e-12, "{cut:?}");
        assert!(clip_polygon(&[(2.0, 2.0), (3.0, 2.0), (3.0, 3.0)], &UNIT).is_empty());
    }

    #[test]
    fn ticks_get_the_decimals_that_tell_them_apart() {
        assert_eq!(decimals(&(0.3..0.4), TICKS), 2);
        let tiny = 0.35..0.350004;
        let d = decimals(&tiny, TICKS);
        let labels: Vec<String> = ticks(&tiny, TICKS).iter().map(|v| tick_label(*v, d)).collect();
        assert!(labels.windows(2).all(|w| w[0] != w[1]), "{labels:?}");
        assert_eq!(tick_label(-0.0001, 2), "0.00");
    }

    #[test]
    fn a_view_holds_the_path_and_near_obstacles_but_not_the_far_ones_whole() {
        let path = [Vector3::new(0.4, -0.1, 0.3), Vector3::new(0.6, 0.1, 0.3)];
        let near = View::around(&path, &[Vector3::new(0.8, 0.0, 0.3)], 0.0);
        assert!((near.centre.x - 0.6).abs() < 1e-12 && (near.half_m.x - 0.2).abs() < 1e-12, "{near:?}");
        let far = View::around(&path, &[Vector3::new(9.0, 0.0, 0.3)], 0.0);
        assert!((far.centre.x + far.half_m.x - (0.5 + 0.3)).abs() < 1e-12, "reach 3 x 0.1 m: {far:?}");
        assert_eq!(near.half_m.z, MIN_HALF_M, "a flat path keeps a minimal thickness");
        let (x, y) = near.rect(0, 2, (400, 200));
        assert!(((x.end - x.start) / 400.0 - (y.end - y.start) / 200.0).abs() < 1e-12);
    }
}
