//! Where a figure's legend goes: the place inside the plotting area that covers the fewest of
//! the drawn lines, as matplotlib's `loc="best"` does. A fixed corner covered curves in the
//! error, clearance, joint-velocity and error-against-T figures (the legend in the lower right
//! sat on the smallest errors, which are the ones a reader compares).
//!
//! The legend box is measured as plotters lays it out (its labels in the legend font, a
//! 30 px mark area, 10 px margins, 5 px from the plotting area's edge), and the lines are walked
//! in pixels, every segment sampled at most 2 px apart, so that a sparse line (a few step
//! periods) counts where it crosses as much as a dense one (a time series).

use plotters::coord::CoordTranslate;
use plotters::prelude::*;
use plotters::style::IntoFont;

use super::style::{Err, de, legend};

/// The places tried, in the order that wins a tie (the lower right first: where every figure
/// had its legend before).
const PLACES: [SeriesLabelPosition; 8] = [
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::MiddleRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerLeft,
    SeriesLabelPosition::MiddleLeft,
    SeriesLabelPosition::UpperMiddle,
    SeriesLabelPosition::LowerMiddle,
];

/// plotters' legend geometry (`SeriesLabelStyle`): mark area, margin, gap to the edge [px];
/// its default label size; its line height in font sizes.
const MARK_AREA_PX: i32 = 30;
const MARGIN_PX: i32 = 10;
const EDGE_PX: i32 = 5;
const DEFAULT_FONT_PX: u32 = 12;
const LINE_HEIGHT: f64 = 1.25;

/// Draws the legend of `labels` (those of the series drawn, in order) at the place that covers
/// the fewest points of `lines` (the drawn lines, in the chart's coordinates), with labels at
/// `font_size` (plotters' default when `None`).
///
/// # Errors
/// Drawing errors, or a label the font cannot measure.
pub(crate) fn legend_clear_of<'a, DB, CT, L>(
    chart: &mut ChartContext<'a, DB, CT>,
    labels: &[&str],
    lines: &[L],
    font_size: Option<u32>,
) -> Result<(), Err>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
    L: AsRef<[(f64, f64)]>,
{
    let size = legend_size(labels, font_size.unwrap_or(DEFAULT_FONT_PX))?;
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let area = ((xs.start, ys.start), (xs.end - xs.start, ys.end - ys.start));
    let spec = chart.as_coord_spec();
    let pixels: Vec<Vec<(i32, i32)>> = lines
        .iter()
        .map(|l| {
            l.as_ref()
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|p| spec.translate(p))
                .collect()
        })
        .collect();
    let place = best_place(area, size, &pixels);
    legend(chart, Some(place), font_size)
}

/// The legend box's width and height [px], as plotters computes them.
fn legend_size(labels: &[&str], font_px: u32) -> Result<(i32, i32), Err> {
    let font = ("sans-serif", font_px).into_font();
    let (mut width, mut height) = (0i32, 0i32);
    for (k, label) in labels.iter().enumerate() {
        let (w, h) = font.box_size(label).map_err(de)?;
        let top = (k as f64 * f64::from(font_px) * LINE_HEIGHT).round() as i32;
        width = width.max(w as i32);
        height = height.max(top + h as i32);
    }
    Ok((width + MARK_AREA_PX + 2 * MARGIN_PX, height + 2 * MARGIN_PX))
}

/// The top-left corner of a `size` box at `place` in a plotting area of `dim` [px, relative].
fn corner(place: SeriesLabelPosition, size: (i32, i32), dim: (i32, i32)) -> (i32, i32) {
    use SeriesLabelPosition::*;
    let x = match place {
        UpperLeft | MiddleLeft | LowerLeft => EDGE_PX,
        UpperMiddle | MiddleMiddle | LowerMiddle => (dim.0 - size.0) / 2,
        _ => dim.0 - size.0 - EDGE_PX,
    };
    let y = match place {
        UpperLeft | UpperMiddle | UpperRight => EDGE_PX,
        MiddleLeft | MiddleMiddle | MiddleRight => (dim.1 - size.1) / 2,
        _ => dim.1 - size.1 - EDGE_PX,
    };
    (x, y)
}

/// The place among [`PLACES`] whose box covers the fewest samples of `lines` (absolute
/// pixels; consecutive points joined) in the plotting area at `origin` of size `dim`.
fn best_place(
    (origin, dim): ((i32, i32), (i32, i32)),
    size: (i32, i32),
    lines: &[Vec<(i32, i32)>],
) -> SeriesLabelPosition {
    let boxes: Vec<(i32, i32, i32, i32)> = PLACES
        .iter()
        .map(|p| {
            let (x, y) = corner(p.clone(), size, dim);
            (origin.0 + x, origin.1 + y, origin.0 + x + size.0, origin.1 + y + size.1)
        })
        .collect();
    let mut covered = vec![0usize; PLACES.len()];
    let mut count = |x: f64, y: f64| {
        for (k, b) in boxes.iter().enumerate() {
            if x >= f64::from(b.0) && x <= f64::from(b.2) && y >= f64::from(b.1) && y <= f64::from(b.3) {
                covered[k] += 1;
            }
        }
    };
    for line in lines {
        if let [only] = line.as_slice() {
            count(f64::from(only.0), f64::from(only.1));
        }
        for w in line.windows(2) {
            let (a, b) = (w[0], w[1]);
            let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 2).max(1);
            for s in 0..steps {
                let f = f64::from(s) / f64::from(steps);
                count(f64::from(a.0) + f * f64::from(b.0 - a.0), f64::from(a.1) + f * f64::from(b.1 - a.1));
            }
        }
        if let (Some(last), true) = (line.last(), line.len() > 1) {
            count(f64::from(last.0), f64::from(last.1));
        }
    }
    let best = (0..PLACES.len()).min_by_key(|k| (covered[*k], *k)).unwrap_or(0);
    PLACES[best].clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    const AREA: ((i32, i32), (i32, i32)) = ((100, 50), (800, 400));

    fn place(lines: &[Vec<(i32, i32)>]) -> SeriesLabelPosition {
        best_place(AREA, (200, 120), lines)
    }

    #[test]
    fn an_empty_figure_keeps_the_lower_right() {
        assert_eq!(place(&[]), SeriesLabelPosition::LowerRight);
    }

    #[test]
    fn a_line_along_the_bottom_sends_the_legend_up() {
        // A horizontal line 20 px above the plotting area's bottom edge, across its width.
        let bottom = vec![(100, 430), (900, 430)];
        assert_eq!(place(&[bottom]), SeriesLabelPosition::UpperRight);
    }

    #[test]
    fn lines_along_the_top_and_the_bottom_leave_the_middle() {
        // Like the error-against-T figure: a few lines high up, a few low down, two points each.
        let lines =
            vec![vec![(100, 70), (900, 70)], vec![(100, 140), (900, 140)], vec![(100, 430), (900, 430)]];
        assert_eq!(place(&lines), SeriesLabelPosition::MiddleRight);
    }

    #[test]
    fn a_sparse_line_counts_where_it_crosses() {
        // A diagonal drawn from its two ends only, both outside every box, places the legend
        // as the same diagonal drawn from 800 points does.
        let sparse = vec![(100, 450), (900, 50)];
        let dense: Vec<(i32, i32)> = (0..=800).map(|i| (100 + i, 450 - i / 2)).collect();
        assert_eq!(place(&[sparse]), place(std::slice::from_ref(&dense)));
        assert!(!matches!(place(&[dense]), SeriesLabelPosition::LowerLeft | SeriesLabelPosition::UpperRight));
    }

    #[test]
    fn the_box_is_measured_from_its_labels() {
        crate::report::style::register_font();
        let (w1, h1) = legend_size(&["cp"], 12).unwrap();
        let (w2, h2) = legend_size(&["cp", "diffik [control_tick_s = 0.25]"], 12).unwrap();
        assert!(w2 > w1 + 100 && h2 >= h1 + 14, "{w1}x{h1} -> {w2}x{h2}");
    }
}
