//! The shared drawing style of every figure: the embedded font, the palette, axis ranges,
//! legend marks, thinning of long curves, obstacle outlines, file names, HTML escaping, and the one renderer
//! that writes a figure as PNG and SVG.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, anyhow};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: Once = Once::new();

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_err() {
            panic!("the embedded DejaVu Sans font does not parse");
        }
    });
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

pub(crate) fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-9);
    (lo - pad * span)..(hi + pad * span)
}

/// A log-scale axis range around the positive `values` (a factor 1.5 beyond them), or
/// 1e-3..1 when there are none.
pub(crate) fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| *v > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if lo.is_finite() { (lo / 1.5, hi * 1.5) } else { (1e-3, 1.0) }
}

/// Each line's points sorted by x.
pub(crate) fn sorted_lines(
    lines: std::collections::BTreeMap<String, Vec<(f64, f64)>>,
) -> Vec<(String, Vec<(f64, f64)>)> {
    lines
        .into_iter()
        .map(|(l, mut p)| {
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            (l, p)
        })
        .collect()
}

/// The short line that stands for a series in a legend.
pub(crate) fn legend_mark(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style)
}

/// The legend on a light box: at `position` (plotters' upper right when `None`), its labels
/// at `font_size` (the default when `None`).
///
/// # Errors
/// Drawing errors.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: Option<SeriesLabelPosition>,
    font_size: Option<u32>,
) -> Result<(), Err> {
    let mut labels = chart.configure_series_labels();
    labels.background_style(WHITE.mix(0.85)).border_style(BLACK);
    if let Some(p) = position {
        labels.position(p);
    }
    if let Some(size) = font_size {
        labels.label_font(("sans-serif", size));
    }
    labels.draw().map_err(de)
}

pub(crate) type Err = anyhow::Error;
pub(crate) fn de<E: std::fmt::Debug>(e: E) -> Err {
    anyhow!("drawing failed: {e:?}")
}

pub(crate) fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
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
pub(crate) fn thin<T: Copy>(points: &[T], max: usize) -> Vec<T> {
    let k = points.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<T> = points.iter().step_by(k).copied().collect();
    if let Some(last) = points.last()
        && !(points.len() - 1).is_multiple_of(k)
    {
        out.push(*last);
    }
    out
}

/// The outline of an obstacle part projected on the base axes `a`, `b`: the convex hull of its
/// corners, or of a mesh piece's own points (not the box the methods see).
pub(crate) fn part_outline(part: &robot::obstacles::Part, a: usize, b: usize) -> Vec<(f64, f64)> {
    let (pose, shape) = part.shape();
    match shape.as_convex_polyhedron().filter(|_| part.is_mesh_piece()) {
        Some(hull) => convex_hull(hull.points().iter().map(|p| pose * *p).map(|c| (c[a], c[b])).collect()),
        None => convex_hull(part_corners(part).iter().map(|c| (c[a], c[b])).collect()),
    }
}

/// The eight corners of a box part in the base frame [m].
pub(crate) fn part_corners(part: &robot::obstacles::Part) -> [Vector3<f64>; 8] {
    std::array::from_fn(|k| {
        let s = Vector3::new(
            if k & 1 == 0 { -1.0 } else { 1.0 },
            if k & 2 == 0 { -1.0 } else { 1.0 },
            if k & 4 == 0 { -1.0 } else { 1.0 },
        );
        part.centre + part.rotation * part.half_extents.component_mul(&s)
    })
}

/// Renders `draw` to `<stem>.png` (size `size`) and, when `svg`, to `<stem>.svg` too (the
/// sweep's report writes SVG on request only: each is as large as its PNG and shows the same).
///
/// # Errors
/// Drawing or I/O errors.
pub fn render(
    stem: &Path,
    size: (u32, u32),
    svg: bool,
    draw: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), Err>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), Err>,
) -> anyhow::Result<()> {
    register_font();
    // Not with_extension: stems carry step periods like "T0.75_path".
    let png = PathBuf::from(format!("{}.png", stem.display()));
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(&root).with_context(|| format!("drawing {}", png.display()))?;
        root.present().with_context(|| format!("drawing {}", png.display()))?;
    }
    write_png(&png, &pixels, size)?;
    if svg {
        let svg = PathBuf::from(format!("{}.svg", stem.display()));
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_svg(&root).with_context(|| format!("drawing {}", svg.display()))?;
    }
    Ok(())
}

/// Writes RGB `pixels` of `size` as a PNG at zlib's default compression with adaptive filters:
/// the same pixels as plotters' own `BitMapBackend::new` writes at its fast compression, in half
/// the bytes (the bundled sweep's 333 figures: 42.2 MB -> 20.2 MB; `harness plot` of that sweep
/// 23.5 -> 29.5 s; the best compression saves 1% more and takes 39 s).
///
/// # Errors
/// I/O errors, with the path.
fn write_png(path: &Path, pixels: &[u8], size: (u32, u32)) -> anyhow::Result<()> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let file = std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut out = std::io::BufWriter::new(file);
    PngEncoder::new_with_quality(&mut out, CompressionType::Default, FilterType::Adaptive)
        .write_image(pixels, size.0, size.1, image::ColorType::Rgb8)
        .with_context(|| format!("cannot write {}", path.display()))?;
    std::io::Write::flush(&mut out).with_context(|| format!("cannot write {}", path.display()))
}

/// Renders a figure drawn by `$f` with the same arguments to PNG, and to SVG when `$svg`.
macro_rules! both {
    ($stem:expr, $size:expr, $svg:expr, $f:ident, $($arg:expr),*) => {
        crate::report::style::render($stem, $size, $svg, |r| $f(r, $($arg),*), |r| $f(r, $($arg),*))
    };
}
pub(crate) use both;

/// `s` escaped for HTML text and attribute values.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

pub(crate) fn safe(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' }).collect()
}
