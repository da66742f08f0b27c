//! `index.html` with the answer first: a summary per robot and layout (the best method at the
//! table's command rate, the ratios to cp-opt, diffik at its servo tick as a reference, failed
//! and flagged runs, contacts) and the layout families' statistics, then a table of contents,
//! then one section per table (scenario, layout, plant, step period) with its Table-5 rows
//! beside its figures, failed and flagged runs and contacts highlighted with their messages, and
//! links to its 3D replay and its static strip; the provenance (git revision, command line,
//! date, machine) closes it. One static page, no scripts, relative links only.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::sweep::summary_file::{EffectEntry, ShardSection, SweepSummary};
use anyhow::Context;

use super::pages::{Figure, TablePages};
use super::style::{esc, safe};
use crate::run::summary::RunStatus;

/// A figure of the report: its PNG, linked to its SVG when the sweep drew one (`--svg`), to
/// itself otherwise.
fn figure_html(out: &Path, f: &Figure) -> String {
    let full = if out.join(format!("{}.svg", f.file)).exists() { "svg" } else { "png" };
    format!(
        "<figure><a href=\"{0}.{full}\"><img src=\"{0}.png\" alt=\"{1}\" loading=\"lazy\"></a><figcaption>{1}</figcaption></figure>\n",
        f.file,
        esc(&f.caption)
    )
}

fn anchor(parts: &[&str]) -> String {
    parts.iter().map(|p| safe(p)).collect::<Vec<_>>().join("-")
}

type Row = BTreeMap<String, String>;
/// (scenario, robot, layout, plant, step period) of a table.
type TableKey = (String, String, String, String, String);

fn read_csv(path: &Path) -> Vec<Row> {
    let Ok(mut r) = csv::Reader::from_path(path) else { return Vec::new() };
    let Ok(headers) = r.headers().cloned() else { return Vec::new() };
    r.records()
        .filter_map(Result::ok)
        .map(|rec| headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect())
        .collect()
}

fn num(r: &Row, key: &str) -> Option<f64> {
    r.get(key).and_then(|v| v.parse().ok())
}

fn cell(v: &str) -> String {
    if v.contains('.') {
        v.parse::<f64>().map_or_else(|_| v.to_string(), |x| format!("{x:.3}"))
    } else {
        v.to_string()
    }
}

/// The status a row's `status` cell states.
fn status_of(r: &Row) -> Option<RunStatus> {
    r.get("status").and_then(|s| RunStatus::of_cell(s))
}

fn is_ok(r: &Row) -> bool {
    status_of(r).is_some_and(RunStatus::is_result)
}

/// The method of a row label (`cp-opt [compensation_gain=0.5]` -> `cp-opt`).
fn method_of(label: &str) -> &str {
    label.split(" [").next().unwrap_or(label)
}

/// A row that does not command at its table's step period (resolved-rate control at a servo
/// tick of its own): the reference column, never a contender. table5.csv's `at_step_period`
/// says so, the same test that picks table5.md's bold rows; a Table 5 without that column
/// (an older sweep) falls back to the label.
fn is_reference(r: &Row) -> bool {
    match r.get("at_step_period").map(String::as_str) {
        Some("false") => true,
        Some(_) => false,
        None => method_of(&r["method"]) == "diffik" && !r["method"].contains("control_tick_s="),
    }
}

/// The reference row of `method` at the table's command rate: the first ok `common` row (the
/// heuristic via when several), `cp`, `cp-opt`, and `diffik` at the step period
/// (`diffik-at-T`) or at its servo tick (`diffik-servo`).
fn reference<'a>(rows: &[&'a Row], method: &str) -> Option<&'a Row> {
    let ok = || rows.iter().copied().filter(|r| is_ok(r));
    match method {
        "common" => ok()
            .find(|r| r["method"] == "common [via=heuristic]")
            .or_else(|| ok().find(|r| method_of(&r["method"]) == "common")),
        "diffik-at-T" => ok().find(|r| method_of(&r["method"]) == "diffik" && !is_reference(r)),
        "diffik-servo" => ok().find(|r| is_reference(r)),
        m => ok().find(|r| r["method"] == m).or_else(|| ok().find(|r| method_of(&r["method"]) == m)),
    }
}

/// The summary table: per table, the best method among those commanding at the step period
/// (cp, cp-opt, common, diffik at T) by the largest error after the start transient (the
/// whole-circle error beside it), ties named as ties, the ratios to cp-opt, and diffik at its
/// servo tick as a separate reference column; then the tunables without effect.
fn summary_table(groups: &[(TableKey, Vec<&Row>)], summary: Option<&SweepSummary>) -> String {
    let mut html = String::from(
        "<h2 id=\"summary\">Summary</h2>\n<p class=\"note\">Methods compared at the same command rate: every step period T (cp, cp-opt, common, diffik at T); resolved-rate control at a servo tick of its own (control_tick_s, 0.01 s by default) is the reference column; external planners at their servo tick are references too, shown in their rows. Headline: the largest error after the start transient (the start from rest at full path speed is the drive's, not the method's: it ends where the drive has settled after the start step, runs.csv start_transient_s; at once for exact integration); the whole-circle largest error in parentheses. Flagged runs (a contact with an obstacle, joint limits reached or left, IK branch jumps) and failed runs are never the best; marked runs (inside the safety distance, clamped commands, a planner's process that ended badly) are results with a note.</p>\n<table>\n<tr><th>scenario (robot)</th><th>layout</th><th>plant</th><th>T [s]</th><th>best at T</th><th>its err_max after the start (whole circle)</th><th>common / cp-opt</th><th>cp / cp-opt</th><th>diffik at T / cp-opt</th><th>diffik at its servo tick (reference)</th><th>failed</th><th>flagged</th><th>contacts</th><th>details</th></tr>\n",
    );
    let after = |r: &Row| num(r, "err_max_after_start_mm");
    let whole = |r: &Row| num(r, "err_max_mm");
    for ((sc, robot, layout, plant, period), rows) in groups {
        let candidates: Vec<&Row> = rows.iter().copied().filter(|r| is_ok(r) && !is_reference(r)).collect();
        let best_value = candidates.iter().filter_map(|r| after(r)).fold(f64::INFINITY, f64::min);
        let tied: Vec<&Row> = candidates
            .iter()
            .copied()
            .filter(|r| after(r).is_some_and(|v| v <= best_value + super::tunables::NO_EFFECT_MM))
            .collect();
        let best = match tied.as_slice() {
            [] => "-".to_string(),
            [one] => esc(&one["method"]),
            many => {
                let mut methods: Vec<&str> = many.iter().map(|r| method_of(&r["method"])).collect();
                methods.dedup();
                if methods.len() == 1 {
                    format!("{} ({} settings tie)", esc(methods[0]), many.len())
                } else {
                    format!(
                        "tie: {}",
                        esc(&many.iter().map(|r| r["method"].as_str()).collect::<Vec<_>>().join(" = "))
                    )
                }
            }
        };
        let best_cell = tied.first().map_or_else(
            || "-".to_string(),
            |r| format!("{:.3} ({:.3})", after(r).unwrap_or(f64::NAN), whole(r).unwrap_or(f64::NAN)),
        );
        let opt = reference(rows, "cp-opt");
        let ratio = |m: &str| match (reference(rows, m), opt) {
            (Some(a), Some(b)) => match (after(a), after(b), whole(a), whole(b)) {
                (Some(a1), Some(b1), Some(a2), Some(b2)) if b1 > 0.0 && b2 > 0.0 => {
                    format!("{:.2} ({:.2})", a1 / b1, a2 / b2)
                }
                _ => "-".into(),
            },
            _ => "-".into(),
        };
        let servo = reference(rows, "diffik-servo").map_or_else(
            || "-".to_string(),
            |r| format!("{:.3} ({:.3})", after(r).unwrap_or(f64::NAN), whole(r).unwrap_or(f64::NAN)),
        );
        let failed = rows.iter().filter(|r| status_of(r) == Some(RunStatus::Failed)).count();
        let flagged = rows.iter().filter(|r| status_of(r) == Some(RunStatus::Flagged)).count();
        let contacts: f64 = rows.iter().filter_map(|r| num(r, "contacts")).sum();
        let id = anchor(&[sc, layout, plant, period]);
        let class = if failed > 0 {
            " class=\"failed\""
        } else if flagged > 0 {
            " class=\"flagged\""
        } else if contacts > 0.0 {
            " class=\"contact\""
        } else {
            ""
        };
        let _ = writeln!(
            html,
            "<tr{class}><td class=\"text\">{} ({})</td><td class=\"text\">{}</td><td class=\"text\">{}</td><td>{}</td><td class=\"text\">{best}</td><td>{best_cell}</td><td>{}</td><td>{}</td><td>{}</td><td>{servo}</td><td>{failed}</td><td>{flagged}</td><td>{contacts}</td><td class=\"text\"><a href=\"#{id}\">table</a></td></tr>",
            esc(sc),
            esc(robot),
            esc(layout),
            esc(plant),
            esc(period),
            ratio("common"),
            ratio("cp"),
            ratio("diffik-at-T"),
        );
    }
    html.push_str("</table>\n");
    let none: Vec<&EffectEntry> =
        summary.into_iter().flat_map(|s| &s.tunables).filter(|e| e.effect == EffectEntry::NONE).collect();
    if !none.is_empty() {
        html.push_str("<p class=\"note\">Tunables without effect (their values give the same results; no setting of them is better):</p>\n<ul class=\"note\">\n");
        for e in none {
            let _ = writeln!(
                html,
                "<li><code>{}</code> ({}) on {} in {}</li>",
                esc(&e.key),
                esc(&e.values.join(", ")),
                esc(&e.method),
                esc(&e.scenario)
            );
        }
        html.push_str("</ul>\n");
    }
    html
}

/// The page's head, style and opening words.
const HEAD: &str = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>cp-harness report</title>\n<style>\n\
         body { font-family: sans-serif; margin: 2em; max-width: 1500px; }\n\
         table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.85em; }\n\
         th, td { border: 1px solid #bbb; padding: 0.2em 0.45em; text-align: right; }\n\
         th:first-child, td:first-child, td.text { text-align: left; }\n\
         tr.failed td { background: #f8d0d0; } tr.flagged td { background: #f3d9f7; } tr.contact td { background: #fde7c4; } tr.marked td { background: #fdf6c4; }\n\
         td.best { font-weight: bold; background: #e0f0e0; }\n\
         .section { display: flex; gap: 1.5em; align-items: flex-start; flex-wrap: wrap; border-top: 1px solid #ccc; padding-top: 0.5em; }\n\
         .section .table { flex: 0 1 auto; } .figs { flex: 1 1 500px; display: flex; flex-wrap: wrap; gap: 0.5em; }\n\
         figure { margin: 0; width: 48%; min-width: 320px; } figure img { width: 100%; border: 1px solid #ddd; }\n\
         figcaption { font-size: 0.8em; } nav { columns: 3; font-size: 0.85em; } .note { color: #555; font-size: 0.9em; }\n\
         footer { margin-top: 3em; color: #555; font-size: 0.85em; border-top: 1px solid #ccc; }\n\
         </style>\n</head>\n<body>\n<h1>Sweep report</h1>\n\
         <p class=\"note\">Errors in mm (time-synchronous |s(t) - x(t)|); ratios are each method's largest error over cp-opt's in the same table (above 1: cp-opt is better). \
         Tables: <a href=\"table5.md\">table5.md</a>, <a href=\"table5.csv\">table5.csv</a>, <a href=\"runs.csv\">runs.csv</a>, <a href=\"stats.md\">stats.md</a>, <a href=\"summary.json\">summary.json</a>.</p>\n";

/// Writes `index.html` for the sweep in `out` from its tables, `summary.json`, the figures and
/// the table pages.
///
/// # Errors
/// I/O errors.
pub fn write_index(out: &Path, figures: &[Figure], pages: &[TablePages]) -> anyhow::Result<()> {
    let table5 = read_csv(&out.join("table5.csv"));
    let stats = read_csv(&out.join("stats.csv"));
    // A folder whose summary cannot be read still gets its tables' page, without provenance.
    let summary = SweepSummary::read(out).ok();
    let groups = table_groups(&table5);
    let mut html = String::from(HEAD);
    // The answer first.
    html.push_str(&summary_table(&groups, summary.as_ref()));
    if !stats.is_empty() {
        html.push_str(&families_section(out, &stats, figures));
    }
    html.push_str(&contents(&groups, !stats.is_empty()));
    for (key, rows) in &groups {
        html.push_str(&table_section(out, key, rows, figures, pages));
    }
    html.push_str(&footer(summary.as_ref()));
    html.push_str("</body>\n</html>\n");
    let path = out.join("index.html");
    std::fs::write(&path, html).with_context(|| format!("cannot write {}", path.display()))
}

/// Table-5 groups: (scenario, robot, layout, plant, period) -> rows, in table5.csv order.
fn table_groups(table5: &[Row]) -> Vec<(TableKey, Vec<&Row>)> {
    let mut groups: Vec<(TableKey, Vec<&Row>)> = Vec::new();
    for r in table5 {
        let key = (
            r["scenario"].clone(),
            r["robot"].clone(),
            r["layout"].clone(),
            r["plant"].clone(),
            r["step_period_s"].clone(),
        );
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, rows)) => rows.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    groups
}

/// The layout families' medians and their figures.
fn families_section(out: &Path, stats: &[Row], figures: &[Figure]) -> String {
    let mut html = String::new();
    html.push_str("<h2 id=\"families\">Layout families</h2>\n<p class=\"note\">Medians over the layouts of each family (infeasible layouts not run; details in <a href=\"stats.md\">stats.md</a>).</p>\n<table>\n<tr><th>scenario</th><th>family</th><th>plant</th><th>T [s]</th><th>method</th><th>run</th><th>free/blocking/infeasible</th><th>success</th><th>median err_max [95% CI]</th><th>p90</th><th>ratio to cp-opt (p10)</th><th>contacts</th></tr>\n");
    for r in stats {
        let class = if num(r, "contacts").is_some_and(|c| c > 0.0) { " class=\"contact\"" } else { "" };
        let _ = writeln!(
            html,
            "<tr{class}><td class=\"text\">{}</td><td class=\"text\">{}</td><td class=\"text\">{}</td><td>{}</td><td class=\"text\">{}</td><td>{}</td><td>{}</td><td>{:.0}%</td><td>{} [{}, {}]</td><td>{}</td><td>{} ({})</td><td>{}</td></tr>",
            esc(&r["scenario"]),
            esc(&r["family"]),
            esc(&r["plant"]),
            esc(&r["step_period_s"]),
            esc(&r["method"]),
            esc(&r["run"]),
            esc(&r["free_blocking_infeasible"]),
            num(r, "success_rate").unwrap_or(0.0) * 100.0,
            cell(&r["err_max_median_mm"]),
            cell(&r["err_max_median_ci_low_mm"]),
            cell(&r["err_max_median_ci_high_mm"]),
            cell(&r["err_max_p90_mm"]),
            cell(&r["ratio_to_cp_opt_median"]),
            cell(&r["ratio_to_cp_opt_p10"]),
            esc(&r["contacts"]),
        );
    }
    html.push_str("</table>\n");
    html.push_str("<div class=\"figs\">\n");
    for f in figures.iter().filter(|f| f.section.contains(", family ")) {
        html.push_str(&figure_html(out, f));
    }
    html.push_str("</div>\n");
    html
}

/// The table of contents.
fn contents(groups: &[(TableKey, Vec<&Row>)], families: bool) -> String {
    let mut html =
        String::from("<h2>Contents</h2>\n<nav>\n<ul>\n<li><a href=\"#summary\">Summary</a></li>\n");
    if families {
        html.push_str("<li><a href=\"#families\">Layout families</a></li>\n");
    }
    for ((sc, _, layout, plant, period), _) in groups {
        let _ = writeln!(
            html,
            "<li><a href=\"#{}\">{}, {}, {}, T = {} s</a></li>",
            anchor(&[sc, layout, plant, period]),
            esc(sc),
            esc(layout),
            esc(plant),
            esc(period)
        );
    }
    html.push_str("</ul>\n</nav>\n");
    html
}

/// One table's section: its rows (segment errors, the whole circle, clearance, flags), its
/// replay and strip links, and its figures.
fn table_section(
    out: &Path,
    key: &TableKey,
    rows: &[&Row],
    figures: &[Figure],
    pages: &[TablePages],
) -> String {
    let (sc, robot, layout, plant, period) = key;
    let mut html = String::new();
    let id = anchor(&[sc, layout, plant, period]);
    let _ = writeln!(
        html,
        "<h2 id=\"{id}\">{} ({}), layout {}, {}, T = {} s</h2>\n<div class=\"section\">\n<div class=\"table\">",
        esc(sc),
        esc(robot),
        esc(layout),
        esc(plant),
        esc(period)
    );
    let mut segs: Vec<String> =
        rows[0].keys().filter(|k| k.starts_with("seg") && k.ends_with("_err_max_mm")).cloned().collect();
    segs.sort_by_key(|k| {
        k.trim_start_matches("seg").trim_end_matches("_err_max_mm").parse::<usize>().unwrap_or(0)
    });
    let used: Vec<&String> = segs.iter().filter(|k| rows.iter().any(|r| !r[*k].is_empty())).collect();
    html.push_str("<table>\n<tr><th>method</th>");
    for k in 1..=used.len() {
        let _ = write!(html, "<th>{k}</th>");
    }
    html.push_str("<th>max</th><th>after start</th><th>mean</th><th>clearance</th><th>contacts</th><th>flags</th></tr>\n");
    // The best at the table's command rate, as in the summary (after the start).
    let best = rows
        .iter()
        .filter(|r| is_ok(r) && !is_reference(r))
        .filter_map(|r| num(r, "err_max_after_start_mm"))
        .fold(f64::INFINITY, f64::min);
    for r in rows {
        html.push_str(&table_row(r, &used, best));
    }
    html.push_str("</table>\n");
    if let Some(p) = pages
        .iter()
        .find(|p| p.scenario == *sc && p.layout == *layout && p.plant == *plant && p.period == *period)
    {
        let _ = writeln!(
            html,
            "<p><a href=\"{}\">3D replay</a> &middot; <a href=\"{1}.svg\">the arm at the teaching points</a> (SVG)</p>",
            p.replay, p.strip
        );
    }
    html.push_str("</div>\n<div class=\"figs\">\n");
    let prefix = format!("figures/{}/{}/{}/", safe(sc), safe(layout), safe(plant));
    let tagged = format!("{prefix}T{period}_");
    for f in figures.iter().filter(|f| {
        f.file.starts_with(&tagged) || (f.file.starts_with(&prefix) && f.file.ends_with("err_vs_period"))
    }) {
        html.push_str(&figure_html(out, f));
    }
    html.push_str("</div>\n</div>\n");
    html
}

/// One method's row of a table, coloured by its status, the best after the start in bold.
fn table_row(r: &Row, used: &[&String], best: f64) -> String {
    let mut html = String::new();
    let status = status_of(r);
    let failed = status == Some(RunStatus::Failed);
    let flagged = status == Some(RunStatus::Flagged);
    let marked = status == Some(RunStatus::Marked);
    let contact = num(r, "contacts").is_some_and(|c| c > 0.0);
    let class = if failed {
        " class=\"failed\""
    } else if flagged {
        " class=\"flagged\""
    } else if contact {
        " class=\"contact\""
    } else if marked {
        " class=\"marked\""
    } else {
        ""
    };
    let _ = write!(html, "<tr{class}><td>{}</td>", esc(&r["method"]));
    if failed {
        let _ = write!(html, "<td class=\"text\" colspan=\"{}\">{}</td>", used.len() + 6, esc(&r["status"]));
    } else {
        for k in used {
            let _ = write!(html, "<td>{}</td>", cell(&r[*k]));
        }
        let is_best = is_ok(r)
            && !is_reference(r)
            && num(r, "err_max_after_start_mm").is_some_and(|v| v <= best + super::tunables::NO_EFFECT_MM);
        let flags = r
            .get("status")
            .filter(|_| flagged || marked)
            .and_then(|s| s.split_once(": ").map(|(_, why)| why))
            .unwrap_or("-");
        let _ = write!(
            html,
            "<td>{}</td><td{}>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"text\">{}</td>",
            cell(&r["err_max_mm"]),
            if is_best { " class=\"best\"" } else { "" },
            cell(&r["err_max_after_start_mm"]),
            cell(&r["err_mean_mm"]),
            cell(&r["min_clearance_mm"]),
            esc(&r["contacts"]),
            esc(flags)
        );
    }
    html.push_str("</tr>\n");
    html
}

/// The provenance: the first shard's revision, command, start and machine, and the versions.
fn footer(summary: Option<&SweepSummary>) -> String {
    let shard = summary.and_then(SweepSummary::own_shard);
    let machine = shard.map(|s| s.machine.clone()).unwrap_or_default();
    let text = |f: &dyn Fn(&ShardSection) -> String, none: &str| shard.map_or_else(|| none.to_string(), f);
    format!(
        "<footer>git revision {}; command <code>{}</code>; started {}; machine {} ({} {}, {} CPUs), {} threads; harness {}, rapier3d-f64 {}.</footer>\n",
        esc(&text(&|s| s.git_revision.clone(), "unknown")),
        esc(&text(&|s| s.command_line.join(" "), "")),
        esc(&text(&|s| s.started_utc.clone(), "unknown")),
        esc(if machine.hostname.is_empty() { "unknown" } else { &machine.hostname }),
        esc(&machine.os),
        esc(&machine.arch),
        machine.cpus,
        shard.map_or(0, |s| s.jobs),
        esc(summary.map_or("", |s| s.harness_version.as_str())),
        esc(summary.map_or("", |s| s.rapier3d_f64.as_str())),
    )
}
