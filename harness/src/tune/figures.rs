//! The tune's figures (PNG and SVG under `figures/`) and its `index.html`: the optimisation
//! history with the running best, the Pareto front on the training and the test runs (with
//! one objective, each validated setting's training value against its test value), and one
//! slice per parameter; the page opens with the answer to "what should I set, and how much
//! does it buy on layouts the search never saw". Does not: compute any number (`super::validate`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::checked::Checked;
use super::space::Domain;
use super::spec::TuneSpec;
use super::trials::TrialResult;
use crate::report::style::{Err, both, colour, de, esc, legend, legend_mark, range, safe};

const RED: RGBColor = RGBColor(214, 39, 40);

fn history<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &TuneSpec,
    results: &[TrialResult],
    defaults: Option<f64>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let o = &spec.objectives[0];
    let ys = results.iter().filter_map(|t| t.objectives[0]).chain(defaults);
    // Headroom above the points for the legend.
    let yr = range(ys, 0.08);
    let yr = yr.start..yr.end + 0.35 * (yr.end - yr.start);
    let n = results.len().max(2) as f64;
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(
            format!("Optimisation history: {} ({})", o.column(), spec.sampler.name()),
            ("sans-serif", 18),
        )
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(-0.5..n - 0.5, yr)
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("trial")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc(o.column())
        .draw()
        .map_err(de)?;
    let c = colour(0);
    let feasible: Vec<(f64, f64)> = results
        .iter()
        .filter(|t| t.feasible)
        .filter_map(|t| t.objectives[0].map(|v| (t.trial as f64, v)))
        .collect();
    chart
        .draw_series(feasible.iter().map(|p| Circle::new(*p, 4, c.filled())))
        .map_err(de)?
        .label("feasible trial")
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
    let infeasible: Vec<(f64, f64)> = results
        .iter()
        .filter(|t| !t.feasible)
        .filter_map(|t| t.objectives[0].map(|v| (t.trial as f64, v)))
        .collect();
    chart
        .draw_series(infeasible.iter().map(|p| Cross::new(*p, 5, RED.stroke_width(2))))
        .map_err(de)?
        .label("breaks a constraint")
        .legend(move |(x, y)| Cross::new((x + 9, y), 5, RED.stroke_width(2)));
    let mut best = f64::INFINITY;
    let mut steps = Vec::new();
    for t in results {
        if t.feasible
            && let Some(v) = t.objectives[0]
        {
            best = best.min(o.signed(v));
        }
        if best.is_finite() {
            steps.push((t.trial as f64, o.signed(best)));
        }
    }
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(2)))
        .map_err(de)?
        .label("running best")
        .legend(legend_mark(BLACK.stroke_width(2)));
    if let Some(d) = defaults {
        let g = RGBColor(127, 127, 127);
        chart
            .draw_series(DashedLineSeries::new([(-0.5, d), (n - 0.5, d)], 6, 4, g.stroke_width(1)))
            .map_err(de)?
            .label("defaults")
            .legend(legend_mark(g.stroke_width(1)));
    }
    legend(&mut chart, Some(SeriesLabelPosition::UpperRight), None)?;
    root.present().map_err(de)
}

fn front<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &TuneSpec,
    results: &[TrialResult],
    front: &[&TrialResult],
    checked: &[Checked],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let (a, b) = (&spec.objectives[0], &spec.objectives[1]);
    let pt = |t: &TrialResult| t.objectives[0].zip(t.objectives[1]);
    let all: Vec<(f64, f64)> = results.iter().filter(|t| t.feasible).filter_map(pt).collect();
    let tests: Vec<(f64, f64)> = checked.iter().filter_map(|c| pt(&c.test)).collect();
    let trains: Vec<(f64, f64)> = checked.iter().filter_map(|c| pt(&c.train)).collect();
    let every = || all.iter().chain(&tests).chain(&trains);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption("Pareto front, training and test runs", ("sans-serif", 18))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(range(every().map(|p| p.0), 0.08), range(every().map(|p| p.1), 0.08))
        .map_err(de)?;
    chart.configure_mesh().max_light_lines(1).x_desc(a.column()).y_desc(b.column()).draw().map_err(de)?;
    let grey = RGBColor(170, 170, 170);
    chart
        .draw_series(all.iter().map(|p| Circle::new(*p, 3, grey.filled())))
        .map_err(de)?
        .label("feasible trials (train)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, grey.filled()));
    let mut line: Vec<(f64, f64)> = front.iter().filter_map(|t| pt(t)).collect();
    line.sort_by(|p, q| p.0.total_cmp(&q.0));
    let c = colour(0);
    chart
        .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))
        .map_err(de)?
        .label("front (train)")
        .legend(legend_mark(c.stroke_width(2)));
    chart.draw_series(line.iter().map(|p| Circle::new(*p, 4, c.filled()))).map_err(de)?;
    let t = colour(1);
    chart
        .draw_series(tests.iter().skip(1).map(|p| TriangleMarker::new(*p, 6, t.filled())))
        .map_err(de)?
        .label("front points on the test runs")
        .legend(move |(x, y)| TriangleMarker::new((x + 9, y), 6, t.filled()));
    if let (Some(dtrain), Some(dtest)) = (trains.first(), tests.first()) {
        chart
            .draw_series([Rectangle::new(
                [(dtrain.0, dtrain.1), (dtrain.0, dtrain.1)],
                BLACK.stroke_width(6),
            )])
            .map_err(de)?
            .label("defaults (train)")
            .legend(|(x, y)| Rectangle::new([(x + 6, y - 3), (x + 12, y + 3)], BLACK.filled()));
        chart
            .draw_series([TriangleMarker::new(*dtest, 6, BLACK.filled())])
            .map_err(de)?
            .label("defaults (test)")
            .legend(|(x, y)| TriangleMarker::new((x + 9, y), 6, BLACK.filled()));
    }
    legend(&mut chart, Some(SeriesLabelPosition::UpperRight), None)?;
    root.present().map_err(de)
}

fn train_test<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &TuneSpec,
    checked: &[Checked],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let o = &spec.objectives[0];
    let pts: Vec<(String, f64, f64)> = checked
        .iter()
        .filter_map(|c| c.train.objectives[0].zip(c.test.objectives[0]).map(|(a, b)| (c.label.clone(), a, b)))
        .collect();
    let r = range(pts.iter().flat_map(|p| [p.1, p.2]), 0.1);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("{}: training against held-out test runs", o.column()), ("sans-serif", 18))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(r.clone(), r.clone())
        .map_err(de)?;
    chart
        .configure_mesh()
        .max_light_lines(1)
        .x_desc("training runs")
        .y_desc("test runs")
        .draw()
        .map_err(de)?;
    chart
        .draw_series(LineSeries::new([(r.start, r.start), (r.end, r.end)], BLACK.stroke_width(1)))
        .map_err(de)?
        .label("equal")
        .legend(legend_mark(BLACK.stroke_width(1)));
    for (k, (label, a, b)) in pts.iter().enumerate() {
        let c = if k == 0 { BLACK } else { colour(k - 1) };
        chart
            .draw_series([Circle::new((*a, *b), 6, c.filled())])
            .map_err(de)?
            .label(label.clone())
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, c.filled()));
    }
    legend(&mut chart, Some(SeriesLabelPosition::LowerRight), None)?;
    root.present().map_err(de)
}

fn slice<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &TuneSpec,
    k: usize,
    results: &[TrialResult],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let p = &spec.space[k];
    let o = &spec.objectives[0];
    let x = |t: &TrialResult| {
        let v = p.number(&t.params[k]);
        if p.is_log() { v.log10() } else { v }
    };
    let pts: Vec<(f64, f64, bool)> =
        results.iter().filter_map(|t| t.objectives[0].map(|v| (x(t), v, t.feasible))).collect();
    let xr = match &p.domain {
        Domain::Range { min, max, log: true, .. } => {
            let (a, b) = (min.log10(), max.log10());
            (a - 0.04 * (b - a))..(b + 0.04 * (b - a))
        }
        Domain::Range { min, max, .. } => (min - 0.04 * (max - min))..(max + 0.04 * (max - min)),
        Domain::Choices(c) => -0.5..c.len() as f64 - 0.5,
    };
    let xdesc = if p.is_log() {
        format!("log10 {}", p.key)
    } else if matches!(p.domain, Domain::Choices(_)) {
        format!("{} (choice index)", p.key)
    } else {
        p.key.clone()
    };
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("{} against {}", o.column(), p.key), ("sans-serif", 16))
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(xr, {
            let r = range(pts.iter().map(|p| p.1), 0.08);
            r.start..r.end + 0.35 * (r.end - r.start)
        })
        .map_err(de)?;
    chart.configure_mesh().max_light_lines(1).x_desc(xdesc).y_desc(o.column()).draw().map_err(de)?;
    let c = colour(0);
    chart
        .draw_series(pts.iter().filter(|p| p.2).map(|p| Circle::new((p.0, p.1), 4, c.filled())))
        .map_err(de)?
        .label("feasible")
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
    chart
        .draw_series(pts.iter().filter(|p| !p.2).map(|p| Cross::new((p.0, p.1), 5, RED.stroke_width(2))))
        .map_err(de)?
        .label("breaks a constraint")
        .legend(move |(x, y)| Cross::new((x + 9, y), 5, RED.stroke_width(2)));
    legend(&mut chart, Some(SeriesLabelPosition::UpperRight), None)?;
    root.present().map_err(de)
}

/// The validation's markdown as HTML: headings, paragraphs, tables and code blocks (the only
/// things `super::validate` writes).
fn md_to_html(md: &str) -> String {
    let mut html = String::new();
    let mut in_code = false;
    let mut in_table = false;
    for line in md.lines() {
        if line.starts_with("```") {
            html.push_str(if in_code { "</pre>\n" } else { "<pre>" });
            in_code = !in_code;
            continue;
        }
        if in_code {
            let _ = writeln!(html, "{}", esc(line));
            continue;
        }
        if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
            if !in_table {
                html.push_str("<table>\n<tr>");
                for c in cells {
                    let _ = write!(html, "<th>{}</th>", esc(c));
                }
                html.push_str("</tr>\n");
                in_table = true;
            } else {
                html.push_str("<tr>");
                for c in cells {
                    let _ = write!(html, "<td>{}</td>", esc(c));
                }
                html.push_str("</tr>\n");
            }
            continue;
        }
        if in_table {
            html.push_str("</table>\n");
            in_table = false;
        }
        if let Some(h) = line.strip_prefix("## ") {
            let _ = writeln!(html, "<h2>{}</h2>", esc(h));
        } else if let Some(h) = line.strip_prefix("# ") {
            let _ = writeln!(html, "<h1>{}</h1>", esc(h));
        } else if !line.trim().is_empty() {
            let text = esc(line).replace("**", "");
            let _ = writeln!(html, "<p>{text}</p>");
        }
    }
    if in_table {
        html.push_str("</table>\n");
    }
    html
}

/// Writes the figures and `index.html` into `out`.
///
/// # Errors
/// Drawing or I/O errors.
pub fn write(
    out: &Path,
    spec: &TuneSpec,
    results: &[TrialResult],
    front_trials: &[&TrialResult],
    checked: &[Checked],
    validation_md: &str,
) -> anyhow::Result<()> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut figures: Vec<(String, String)> = Vec::new();
    let defaults_train = checked.first().and_then(|c| c.train.objectives[0]);
    both!(&dir.join("history"), (1000, 520), true, history, spec, results, defaults_train)?;
    figures.push((
        "figures/history.svg".into(),
        "Objective per trial, feasible and not, with the running best and the defaults".into(),
    ));
    if spec.objectives.len() >= 2 {
        both!(&dir.join("front"), (900, 650), true, front, spec, results, front_trials, checked)?;
        figures.push(("figures/front.svg".into(), "The Pareto front of the first two objectives on the training runs, its points and the defaults on the test runs".into()));
    } else {
        both!(&dir.join("train_test"), (700, 650), true, train_test, spec, checked)?;
        figures.push((
            "figures/train_test.svg".into(),
            "The defaults and the best setting: training value against held-out test value".into(),
        ));
    }
    for k in 0..spec.space.len() {
        let stem = format!("slice_{}", safe(&spec.space[k].key));
        both!(&dir.join(&stem), (700, 450), true, slice, spec, k, results)?;
        figures.push((
            format!("figures/{stem}.svg"),
            format!("{} against {}", spec.objectives[0].column(), spec.space[k].key),
        ));
    }
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>harness tune</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em}table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:2px 6px}pre{background:#f4f4f4;padding:8px}img{max-width:100%}figure{margin:1em 0}</style>\n</head>\n<body>\n",
    );
    html.push_str(&md_to_html(validation_md));
    html.push_str("<h2>Figures</h2>\n");
    for (file, caption) in &figures {
        let _ = writeln!(
            html,
            "<figure><img src=\"{file}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
            esc(caption),
            esc(caption)
        );
    }
    html.push_str("<p>Data: <a href=\"trials.csv\">trials.csv</a>, <a href=\"pareto.csv\">pareto.csv</a>, <a href=\"validation.csv\">validation.csv</a>, <a href=\"best.toml\">best.toml</a>, <a href=\"timing.csv\">timing.csv</a>, <a href=\"journal.jsonl\">journal.jsonl</a>.</p>\n</body>\n</html>\n");
    std::fs::write(out.join("index.html"), html)
        .with_context(|| format!("cannot write {}", out.join("index.html").display()))?;
    Ok(())
}
