//! The figures of a layout family: the empirical CDF of the largest error per method over the
//! layouts, and the paired scatter of `common` against `cp-opt` per layout.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::legend_clear_of;
use super::pages::{Figure, RunInfo};
use super::style::{Err, both, colour, de, legend_mark, log_range, safe};
use crate::scenario::Scenario;

/// Per scenario, family, plant and step period: the empirical CDF of `err_max_mm` per method
/// over the layouts, and the paired scatter of `common` against `cp-opt` per layout.
pub fn family_figures(
    out: &Path,
    svg: bool,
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
            let tag = format!("T{}", crate::sweep::plan::fmt_period(t));
            let title =
                format!("{scenario}, family {fam}, {plant}, T = {} s", crate::sweep::plan::fmt_period(t));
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
            both!(&dir.join(format!("{tag}_ecdf")), (1000, 550), svg, draw_ecdf, &title, &lines)?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("ecdf"),
                caption: format!("Empirical CDF of the largest error over the layouts, {title}"),
            });
            if let (Some(common), Some(opt)) = (by_method.get("common"), by_method.get("cp-opt")) {
                let points: Vec<(f64, f64)> =
                    opt.iter().filter_map(|(layout, e)| common.get(layout).map(|c| (*e, *c))).collect();
                both!(&dir.join(format!("{tag}_paired")), (700, 650), svg, draw_paired, &title, &points)?;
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
    let (lo, hi) = log_range(lines.iter().flat_map(|(_, v)| v.iter().copied()));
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
    let (mut labels, mut drawn) = (Vec::new(), Vec::new());
    for (k, (label, v)) in lines.iter().enumerate() {
        let c = colour(k);
        let n = v.len().max(1) as f64;
        let mut pts = Vec::with_capacity(2 * v.len());
        for (i, e) in v.iter().enumerate() {
            let e = e.max(lo);
            pts.push((e, i as f64 / n));
            pts.push((e, (i + 1) as f64 / n));
        }
        labels.push(format!("{label} ({} layouts)", v.len()));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(labels[k].as_str())
            .legend(legend_mark(c.stroke_width(2)));
        drawn.push(pts);
    }
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    legend_clear_of(&mut chart, &labels, &drawn, None)?;
    root.present().map_err(de)
}

/// `common`'s largest error against `cp-opt`'s on the same layout, log-log, with the
/// diagonal: points above it are layouts where cp-opt wins.
pub fn draw_paired<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    points: &[(f64, f64)],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (lo, hi) = log_range(points.iter().flat_map(|(a, b)| [*a, *b]));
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
    let shown: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.max(lo), y.max(lo))).collect();
    let label = format!("{} layouts", points.len());
    chart
        .draw_series(shown.iter().map(|p| Circle::new(*p, 4, c.filled())))
        .map_err(de)?
        .label(label.as_str())
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    // The points one by one (not a line through them) and the diagonal.
    let diagonal = [(lo, lo), (hi, hi)];
    let drawn: Vec<&[(f64, f64)]> =
        shown.iter().map(std::slice::from_ref).chain(std::iter::once(&diagonal[..])).collect();
    legend_clear_of(&mut chart, &["equal", label.as_str()], &drawn, None)?;
    root.present().map_err(de)
}
