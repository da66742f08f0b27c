//! The figures of a sensitivity study (`study.csv`, `super::study`): per study scenario and
//! context, common's largest error over cp's and over cp-opt's against the study's axis, with
//! the paper's claimed range ("six to nine times") drawn as two lines, so that where the
//! reproduction meets the paper's number, and how far our default is from it, is seen at once.
//! A numeric axis is drawn to scale (radius, teaching points, step period); a named one (via
//! rule, layout, plant) as evenly spaced categories.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::legend_clear_of;
use super::pages::Figure;
use super::style::{Err, both, colour, de, legend_mark, safe};

/// One line of `study.csv` as the figures need it.
#[derive(Clone, Debug)]
struct Point {
    value: String,
    ratios: [Option<f64>; 2],
}

/// One figure: a study scenario in one context.
struct StudyPlot {
    title: String,
    points: Vec<Point>,
    numeric: bool,
    paper: Option<[f64; 2]>,
    axis: String,
}

/// Draws one study figure: common's ratios against the axis on a log scale, with the
/// paper's claimed range.
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &StudyPlot) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let xs: Vec<f64> = p.points.iter().enumerate().map(|(k, pt)| x_of(p.numeric, k, pt)).collect();
    let (xlo, xhi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
    let pad = if p.numeric { ((xhi - xlo) * 0.08).max(1e-3) } else { 0.5 };
    let ys = p
        .points
        .iter()
        .flat_map(|pt| pt.ratios.iter().flatten().copied())
        .chain(p.paper.into_iter().flatten());
    let (ylo, yhi) = ys.filter(|v| *v > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (ylo, yhi) = if ylo.is_finite() { (ylo / 1.5, yhi * 1.5) } else { (0.1, 100.0) };
    let names: Vec<String> = p.points.iter().map(|pt| pt.value.clone()).collect();
    // Ticks at 1, 2, 5 times the powers of ten, and at the paper's claim.
    let mut ticks: Vec<f64> = (-3..4)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .chain(p.paper.into_iter().flatten())
        .filter(|v| *v >= ylo && *v <= yhi)
        .collect();
    ticks.sort_by(f64::total_cmp);
    ticks.dedup();
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(&p.title, ("sans-serif", 20))
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((xlo - pad)..(xhi + pad), (ylo..yhi).log_scale().with_key_points(ticks))
        .map_err(de)?;
    let category = |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            names.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    let ratio_label = |v: &f64| {
        let text = if *v >= 10.0 { format!("{v:.0}") } else { format!("{v:.1}") };
        format!("{}x", text.trim_end_matches(".0"))
    };
    mesh.max_light_lines(1)
        .x_desc(p.axis.as_str())
        .y_desc("common's largest error / the method's")
        .y_label_formatter(&ratio_label);
    let number = |x: &f64| crate::sweep::plan::fmt_period(*x);
    if p.numeric {
        mesh.x_label_formatter(&number);
    } else {
        mesh.x_labels(names.len() * 4 + 1).x_label_formatter(&category);
    }
    mesh.draw().map_err(de)?;
    draw_ratio_lines(&mut chart, p, (xlo - pad, xhi + pad))?;
    root.present().map_err(de)
}

/// Where a point sits on the x axis: its value on a numeric axis, its index on a named one.
fn x_of(numeric: bool, k: usize, pt: &Point) -> f64 {
    if numeric { pt.value.parse::<f64>().unwrap_or(k as f64) } else { k as f64 }
}

/// The paper's claimed range as two lines across `x0..x1`, then common's ratios over cp and
/// cp-opt (lines on a numeric axis, points alone on a named one), and the legend where it
/// covers least of them.
fn draw_ratio_lines<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    p: &StudyPlot,
    (x0, x1): (f64, f64),
) -> Result<(), Err>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    let mut drawn: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    if let Some([lo, hi]) = p.paper {
        for (v, name, shade) in
            [(lo, format!("the paper: {lo}x"), 0.35), (hi, format!("the paper: {hi}x"), 0.7)]
        {
            let line = vec![(x0, v), (x1, v)];
            let style = BLACK.mix(shade).stroke_width(2);
            chart
                .draw_series(LineSeries::new(line.clone(), style))
                .map_err(de)?
                .label(name.as_str())
                .legend(legend_mark(style));
            drawn.push(line);
            labels.push(name);
        }
    }
    for (k, name) in ["common / cp", "common / cp-opt"].iter().enumerate() {
        let c = colour(k);
        let pts: Vec<(f64, f64)> = p
            .points
            .iter()
            .enumerate()
            .filter_map(|(i, pt)| pt.ratios[k].map(|r| (x_of(p.numeric, i, pt), r)))
            .collect();
        let style = c.stroke_width(2);
        if p.numeric {
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(de)?
                .label(*name)
                .legend(legend_mark(style));
        } else {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(de)?
                .label(*name)
                .legend(legend_mark(style));
        }
        chart.draw_series(pts.iter().map(|q| Circle::new(*q, 5, c.filled()))).map_err(de)?;
        drawn.push(pts);
        labels.push(name.to_string());
    }
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    let drawn: Vec<&[(f64, f64)]> = drawn.iter().map(Vec::as_slice).collect();
    legend_clear_of(chart, &labels, &drawn, None)
}

/// Draws the study figures of `out/study.csv` (if the sweep had studies) into
/// `out/figures/study/`, adding them to `figures`. `paper` gives each study scenario's claimed
/// range and axis (from the scenario files).
///
/// # Errors
/// An unreadable `study.csv`, drawing or I/O errors.
pub fn study_figures(
    out: &Path,
    svg: bool,
    studies: &BTreeMap<String, (String, Option<[f64; 2]>)>,
    figures: &mut Vec<Figure>,
) -> anyhow::Result<()> {
    let path = out.join("study.csv");
    if !path.exists() {
        return Ok(());
    }
    let mut reader =
        csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let header = reader.headers()?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name}", path.display()))
    };
    let (sc, choice, value, ctx, a, b) = (
        col("scenario")?,
        col("choice")?,
        col("value")?,
        col("context")?,
        col("common_over_cp")?,
        col("common_over_cp_opt")?,
    );
    let mut plots: BTreeMap<(String, String), (String, Vec<Point>)> = BTreeMap::new();
    for row in reader.records() {
        let row = row?;
        let ratio = |k: usize| row[k].parse::<f64>().ok();
        let entry = plots
            .entry((row[sc].to_string(), row[ctx].to_string()))
            .or_insert_with(|| (row[choice].to_string(), Vec::new()));
        entry.1.push(Point { value: row[value].to_string(), ratios: [ratio(a), ratio(b)] });
    }
    let dir = out.join("figures").join("study");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for ((scenario, context), (choice, points)) in plots {
        let (axis, paper) = studies.get(&scenario).cloned().unwrap_or_default();
        let numeric = points.iter().all(|p| p.value.parse::<f64>().is_ok());
        let words: Vec<String> =
            safe(&context).split('_').filter(|w| !w.is_empty()).map(str::to_string).collect();
        let stem = format!("{}_{}", safe(&scenario), words.join("_"));
        let plot = StudyPlot { title: format!("{choice}: {context}"), points, numeric, paper, axis };
        both!(&dir.join(&stem), (1000, 550), svg, draw, &plot)?;
        figures.push(Figure {
            section: "Reproduction study".into(),
            file: format!("figures/study/{stem}"),
            caption: format!(
                "common's error over cp's and cp-opt's against {}, {context} ({scenario})",
                plot.axis
            ),
        });
    }
    Ok(())
}
