//! The sweep's outputs: `runs.csv`, `table5.csv`, `table5.md` (the paper's Table 5 form) and
//! `summary.json`. The CSV and Markdown files hold no timings, so that the same sweep gives
//! the same bytes; timings live in `summary.json`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;

use super::table5_text::{table5_header, table5_preamble};
use crate::run::metrics::SegmentStats;
use crate::run::series::fixed;
use crate::run::summary::RunStatus;
use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;
use crate::sweep::plan::fmt_period;

/// Columns of `runs.csv` before the tunables: who the run is and what moved the arm.
const RUN_HEAD: [&str; 22] = [
    "run_id",
    "scenario",
    "robot",
    "acm",
    "layout",
    "method",
    "method_label",
    "variant",
    "source",
    "ours",
    "mode",
    "plant",
    "drive",
    "interface",
    "physics_step_s",
    "step_period_s",
    "path",
    "speed_m_s",
    "accel_m_s2",
    "radius_m",
    "path_length_m",
    "teaching_points",
];

/// Columns of the statistics of a stretch of the circle (the whole run in `runs.csv`, one
/// teaching segment in `segments.csv`).
const STATS_COLUMNS: [&str; 11] = [
    "err_max_mm",
    "err_rms_mm",
    "err_mean_mm",
    "err_max_after_start_mm",
    "path_err_max_mm",
    "ori_err_max_deg",
    "min_clearance_mm",
    "contacts",
    "max_joint_speed_rad_s",
    "joint_speed_rms_rad_s",
    "max_joint_accel_rad_s2",
];

/// Columns of `runs.csv` after the statistics: the run's yes/no answers, counters and status,
/// and its time series (`series/NAME.parquet` or `.csv`, relative to the output folder; a failed run's
/// holds what it recorded until it failed).
const RUN_TAIL: [&str; 20] = [
    "completed",
    "collision_free",
    "limits_respected",
    "max_torque_ratio",
    "torque_saturations",
    "accel_limit_violations",
    "jerk_limit_violations",
    "limit_violations",
    "branch_jumps",
    "psi_jumps",
    "singular_commands",
    "clamped_commands",
    "safety_distance_mm",
    "start_transient_s",
    "status",
    "flags",
    "marks",
    "planner_labels",
    "error",
    "series",
];

/// Columns of `runs.csv`: one row per run. Every tunable of every method is a column of its
/// own, holding the run's value where its method reads the key and empty where it does not.
pub fn runs_columns() -> Vec<&'static str> {
    RUN_HEAD
        .into_iter()
        .chain(planner::methods::settings::keys())
        .chain(STATS_COLUMNS)
        .chain(RUN_TAIL)
        .collect()
}

/// Columns of `segments.csv`: one row per run and teaching segment.
pub fn segments_columns() -> Vec<&'static str> {
    ["run_id", "scenario", "layout", "method_label", "plant", "step_period_s", "segment"]
        .into_iter()
        .chain(STATS_COLUMNS)
        .collect()
}

fn stats_cells(s: &SegmentStats) -> Vec<String> {
    vec![
        fixed(s.err_max_mm, 6),
        fixed(s.err_rms_mm, 6),
        fixed(s.err_mean_mm, 6),
        fixed(s.err_max_after_start_mm, 6),
        fixed(s.path_err_max_mm, 6),
        fixed(s.ori_err_max_deg, 6),
        s.min_clearance_mm.map_or_else(String::new, |v| fixed(v, 3)),
        s.contacts.to_string(),
        fixed(s.max_joint_speed_rad_s, 6),
        fixed(s.joint_speed_rms_rad_s, 6),
        fixed(s.max_joint_accel_rad_s2, 6),
    ]
}

/// The run's step period; empty for a run that does not depend on one (`common`, and
/// `diffik` at its own servo tick), which Table 5 shows in the table of every step period.
pub fn period_cell(r: &RunResult) -> String {
    r.plan.step_period_s.map_or_else(String::new, fmt_period)
}

/// How much of a failed run's error table5.md shows in its cell [characters]: its start (the
/// time, the segment and what failed) and its end (the last line an external planner wrote to
/// stderr, such as a Python exception); runs.csv and table5.csv keep the whole error, which
/// with an external planner's stderr tail (up to five lines) runs to several hundred.
const ERROR_CELL_HEAD: usize = 200;
const ERROR_CELL_TAIL: usize = 80;

/// `text` with its middle left out when it is longer than `head + tail` characters, saying
/// where the rest is.
fn cell_text(text: &str, head: usize, tail: usize) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.len() <= head + tail {
        return text.to_string();
    }
    let start: String = chars[..head].iter().collect();
    let end: String = chars[chars.len() - tail..].iter().collect();
    format!("{} ... {} (the whole error is in runs.csv)", start.trim_end(), end.trim_start())
}

/// Table 5's status of a completed run: `ok`, `flagged: ...` (its flags) or `marked: ...`
/// (its marks).
fn status_cell(flags: &[String], marks: &[String]) -> String {
    let text = if !flags.is_empty() {
        format!("{}: {}", RunStatus::Flagged, flags.join("; "))
    } else if !marks.is_empty() {
        format!("{}: {}", RunStatus::Marked, marks.join("; "))
    } else {
        RunStatus::Ok.to_string()
    };
    text.replace('\n', " ")
}

/// The flags of a run as one cell (`; `-separated), empty for a clean or failed run.
pub fn flags_cell(r: &RunResult) -> String {
    r.metrics.as_ref().map(|m| m.flags().join("; ")).unwrap_or_default().replace('\n', " ")
}

/// The cells of `runs.csv` up to the statistics: identity, plant, task and tunables.
fn run_head(r: &RunResult, sc: &Scenario) -> Vec<String> {
    let physics = r.plan.mode == crate::scenario::Mode::Physics;
    let when_physics = |cell: String| if physics { cell } else { String::new() };
    let path = &sc.task_paths[r.plan.task.path];
    let mut row = vec![
        r.plan.id.clone(),
        sc.name.clone(),
        sc.model.name().to_string(),
        sc.acm_shown().unwrap_or_else(|| "none (the capsule model)".to_string()),
        r.plan.layout.clone(),
        r.plan.method.name().to_string(),
        method_label(r),
        r.plan.variant.label(),
        source(r).name().to_string(),
        ours_cell(r),
        r.plan.mode.name().to_string(),
        r.plan.plant.clone(),
        when_physics(r.plan.sim.drive.name().to_string()),
        when_physics(r.plan.sim.interface.name().to_string()),
        when_physics(format!("{}", r.plan.sim.dt_s)),
        period_cell(r),
        path.kind().to_string(),
        format!("{}", r.plan.task.speed_m_s),
        r.plan.task.accel_m_s2.map_or_else(String::new, |a| format!("{a}")),
        path.radius_m().map_or_else(String::new, |r| fixed(r, 6)),
        fixed(path.length_m(), 6),
        r.plan.task.teaching_points.to_string(),
    ];
    for key in planner::methods::settings::keys() {
        let value = r.plan.method.reads(key).then(|| r.plan.settings.get(key)).flatten();
        row.push(value.map_or_else(String::new, |v| v.cell()));
    }
    row
}

/// Writes `runs.csv` (one row per run: the whole circle's statistics) and `segments.csv`
/// (one row per run and teaching segment). A failed run has its row in `runs.csv` with every
/// metric and counter empty (nothing that could read as a result), `completed = false`,
/// `status = failed` and its error, and no rows in `segments.csv`.
///
/// # Errors
/// I/O errors.
pub fn write_runs_csv(
    runs_path: &Path,
    segments_path: &Path,
    results: &[RunResult],
    scenarios: &[Scenario],
) -> anyhow::Result<()> {
    let open = |p: &Path| csv::Writer::from_path(p).with_context(|| format!("cannot write {}", p.display()));
    let (mut w, mut seg) = (open(runs_path)?, open(segments_path)?);
    w.write_record(runs_columns())?;
    seg.write_record(segments_columns())?;
    for r in results {
        let mut row = run_head(r, &scenarios[r.plan.scenario]);
        let status = RunStatus::of(r.metrics.as_ref()).to_string();
        let error = text_cell(r.record.error.as_deref().unwrap_or_default());
        let Some(m) = &r.metrics else {
            row.extend(std::iter::repeat_n(String::new(), STATS_COLUMNS.len()));
            row.push("false".into());
            // Every cell between `completed` and `status` is empty.
            let empty = RUN_TAIL.iter().position(|c| *c == "status").expect("runs.csv has a status") - 1;
            row.extend(std::iter::repeat_n(String::new(), empty));
            row.extend([
                status,
                String::new(),
                String::new(),
                text_cell(&r.record.planner_labels.join("; ")),
                error,
                crate::sweep::plan::series_path(&r.plan),
            ]);
            w.write_record(&row)?;
            continue;
        };
        row.extend(stats_cells(&m.whole));
        row.extend([
            r.record.completed.to_string(),
            m.collision_free.to_string(),
            m.limits_respected.to_string(),
            r.record.max_torque_ratio.map_or_else(String::new, |v| fixed(v, 6)),
            r.record.torque_saturations.to_string(),
            r.record.accel_limit_violations.to_string(),
            r.record.jerk_limit_violations.to_string(),
            m.limit_violations.to_string(),
            m.branch_jumps.to_string(),
            r.record.psi_jumps.to_string(),
            r.record.singular_commands.to_string(),
            r.record.clamped_commands.to_string(),
            m.marks.safety_distance_mm.map_or_else(String::new, |v| fixed(v, 3)),
            fixed(r.record.start_transient_s, 3),
            status,
            flags_cell(r),
            text_cell(&m.marks.marks().join("; ")),
            text_cell(&m.marks.planner_labels.join("; ")),
            error,
            crate::sweep::plan::series_path(&r.plan),
        ]);
        w.write_record(&row)?;
        let (scenario, label, period) = (&scenarios[r.plan.scenario].name, method_label(r), period_cell(r));
        for (k, s) in m.segments.iter().enumerate() {
            let mut srow = vec![
                r.plan.id.clone(),
                scenario.clone(),
                r.plan.layout.clone(),
                label.clone(),
                r.plan.plant.clone(),
                period.clone(),
                (k + 1).to_string(),
            ];
            srow.extend(stats_cells(s));
            seg.write_record(&srow)?;
        }
    }
    w.flush()?;
    seg.flush()?;
    Ok(())
}

/// One table of Table 5: a scenario, layout and step period; its rows are the methods (and
/// variants) on every plant, so that the kinematic and the physics errors sit side by side.
struct Group<'a> {
    scenario: &'a str,
    robot: &'a str,
    layout: &'a str,
    period: f64,
    segments: usize,
    rows: Vec<&'a RunResult>,
}

/// A run's label in the tables: the method, its variant in brackets when it has one
/// (`cp-opt [compensation_gain=0.5]`), and what of it is ours, not the paper's
/// (`cp-opt (ours: landing)`, `diffik (ours)`; `planner::methods::provenance`), so that no row
/// that uses an addition of ours reads as the paper's method.
pub fn method_label(r: &RunResult) -> String {
    let suffix = planner::methods::provenance::label_suffix(&r.plan.method.additions(&r.plan.settings));
    if r.plan.variant.is_empty() {
        format!("{}{suffix}", r.plan.method.name())
    } else {
        format!("{} [{}]{suffix}", r.plan.method.name(), r.plan.variant)
    }
}

/// Whose a run's method is: the paper's, ours, or an external planner's.
pub fn source(r: &RunResult) -> planner::methods::provenance::Source {
    r.plan.method.source(&r.plan.settings)
}

/// The additions of ours a run uses, as `key: what` items joined by `; ` (empty for the
/// paper's method as described).
fn ours_cell(r: &RunResult) -> String {
    r.plan
        .method
        .additions(&r.plan.settings)
        .iter()
        .map(|a| format!("{} ({})", a.name, a.key))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Whether a row commands at the table's step period: every method but those at a servo tick
/// of their own, resolved-rate control (the reference) and external planners asked every
/// `control_tick_s` (`tick = "control"`, whose runs have no step period), unless that tick is
/// the table's period.
fn at_table_rate(r: &RunResult, period: f64) -> bool {
    let own_tick = match r.plan.method {
        planner::methods::MethodKind::DiffIk => true,
        planner::methods::MethodKind::External(_) => r.plan.step_period_s.is_none(),
        _ => false,
    };
    !own_tick || (r.plan.settings.control_tick_s - period).abs() < 1e-9
}

/// Indices of the best rows of each plant among `rows` (the rows of one table): unflagged,
/// completed, at the table's command rate, smallest error after the start transient (shown to
/// the table's three decimals, so that a tie on the page is a tie here).
fn best_rows(rows: &[&RunResult], period: f64) -> Vec<usize> {
    let shown = |r: &RunResult| {
        r.metrics
            .as_ref()
            .filter(|m| m.flags().is_empty() && at_table_rate(r, period))
            .map(|m| (m.whole.err_max_after_start_mm * 1e3).round() as i64)
    };
    let mut best = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let Some(v) = shown(r) else { continue };
        let smallest = rows.iter().filter(|o| o.plan.plant == r.plan.plant).filter_map(|o| shown(o)).min();
        if smallest == Some(v) {
            best.push(i);
        }
    }
    best
}

/// Kinematic first, then the ideal drive, then the others by name.
fn plant_order(plant: &str) -> u8 {
    match plant {
        "kinematic" => 0,
        "physics" => 1,
        _ => 2,
    }
}

fn groups<'a>(results: &'a [RunResult], scenarios: &'a [Scenario]) -> Vec<Group<'a>> {
    let mut map: BTreeMap<(usize, String, String, usize), Group<'a>> = BTreeMap::new();
    for (si, sc) in scenarios.iter().enumerate() {
        // Generated layouts are summarised in stats.csv, not given a table each.
        let mine: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.plan.scenario == si && sc.family_of(&r.plan.layout).is_none())
            .collect();
        let periods: Vec<f64> = sc.step_periods_s();
        for r in &mine {
            let ps: Vec<f64> = match r.plan.step_period_s {
                Some(t) => vec![t],
                None => periods.clone(),
            };
            for t in ps {
                let key = (si, r.plan.layout.clone(), fmt_period(t), r.plan.task.teaching_points);
                map.entry(key)
                    .or_insert_with(|| Group {
                        scenario: &sc.name,
                        robot: sc.model.name(),
                        layout: &r.plan.layout,
                        period: t,
                        segments: r.plan.task.teaching_points,
                        rows: Vec::new(),
                    })
                    .rows
                    .push(r);
            }
        }
    }
    let mut out: Vec<Group<'a>> = map.into_values().collect();
    // Longest step period first within a scenario and layout (the paper's 0.75 s on top).
    out.sort_by(|a, b| {
        (a.scenario, a.layout).cmp(&(b.scenario, b.layout)).then(b.period.total_cmp(&a.period))
    });
    for g in &mut out {
        // The paper's rows first, then ours, then external planners.
        g.rows.sort_by(|a, b| {
            (source(a), a.plan.method, a.plan.variant.label(), plant_order(&a.plan.plant), &a.plan.plant).cmp(
                &(
                    source(b),
                    b.plan.method,
                    b.plan.variant.label(),
                    plant_order(&b.plan.plant),
                    &b.plan.plant,
                ),
            )
        });
    }
    out
}

/// Writes `table5.csv` and `table5.md`: per scenario, layout, mode and step period, one row
/// per method (and variant), columns the segments' largest errors, the run's largest and mean
/// error [mm].
///
/// # Errors
/// I/O errors.
pub fn write_table5(
    csv_path: &Path,
    md_path: &Path,
    results: &[RunResult],
    scenarios: &[Scenario],
    effects: &[super::tunables::Effect],
) -> anyhow::Result<()> {
    let groups = groups(results, scenarios);
    let max_segments = groups.iter().map(|g| g.segments).max().unwrap_or(8);
    let mut w =
        csv::Writer::from_path(csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?;
    w.write_record(table5_header(max_segments))?;
    let other_paths =
        results.iter().any(|r| scenarios[r.plan.scenario].task_paths[r.plan.task.path].circle().is_none());
    let mut md = table5_preamble(effects, other_paths);
    for g in &groups {
        write_table5_heading(&mut md, g);
        let best = best_rows(&g.rows, g.period);
        for (index, r) in g.rows.iter().enumerate() {
            let (row, mdrow) = table5_row(g, r, best.contains(&index), max_segments);
            w.write_record(&row)?;
            md.push_str(&mdrow);
        }
    }
    w.flush()?;
    std::fs::write(md_path, md).with_context(|| format!("cannot write {}", md_path.display()))?;
    Ok(())
}

/// One table's heading and column header in `table5.md`, with as many segment columns as the
/// table has segments.
fn write_table5_heading(md: &mut String, g: &Group<'_>) {
    let _ = writeln!(
        md,
        "\n## {} ({}), layout `{}`, T = {} s\n",
        g.scenario,
        g.robot,
        g.layout,
        fmt_period(g.period),
    );
    let mut line = String::from("| method | plant |");
    let mut rule = String::from("| --- | --- |");
    for k in 1..=g.segments {
        let _ = write!(line, " {k} |");
        rule.push_str(" ---: |");
    }
    line.push_str(" max | max after start | mean | clearance | contacts | flags |");
    rule.push_str(" ---: | ---: | ---: | ---: | ---: | --- |");
    let _ = writeln!(md, "{line}\n{rule}");
}

/// One run's row of `table5.csv` and of `table5.md` (`best`: its numbers in bold), so that the
/// two files always say the same.
fn table5_row(g: &Group<'_>, r: &RunResult, best: bool, max_segments: usize) -> (Vec<String>, String) {
    let bold = |text: String| if best { format!("**{text}**") } else { text };
    let mut row = vec![
        g.scenario.to_string(),
        g.robot.to_string(),
        g.layout.to_string(),
        fmt_period(g.period),
        method_label(r),
        source(r).name().to_string(),
        r.plan.plant.clone(),
        r.plan.id.clone(),
    ];
    let at_rate = at_table_rate(r, g.period).to_string();
    let mut mdrow = format!("| {} | {} |", bold(method_label(r)), r.plan.plant);
    match &r.metrics {
        None => push_failed_cells(&mut row, &mut mdrow, r, g.segments, max_segments, at_rate),
        Some(m) => push_metric_cells(&mut row, &mut mdrow, m, g.segments, max_segments, at_rate, bold),
    }
    (row, mdrow)
}

/// A failed run's cells: no number in any column, the error in the last (text) column, so that
/// the row keeps the header's column count.
fn push_failed_cells(
    row: &mut Vec<String>,
    mdrow: &mut String,
    r: &RunResult,
    segments: usize,
    max_segments: usize,
    at_rate: String,
) {
    row.extend(std::iter::repeat_n(String::new(), max_segments + 7));
    let e = r.record.error.clone().unwrap_or_default().replace(['\n', '|'], " ");
    row.push(format!("{}: {}", RunStatus::Failed, text_cell(&e)));
    row.push(at_rate);
    for _ in 0..segments {
        mdrow.push_str(" - |");
    }
    // No number in any column; the message in the last (text) column, so that the
    // row keeps the header's column count.
    let _ = writeln!(
        mdrow,
        " {} | - | - | - | - | error: {} |",
        RunStatus::Failed,
        cell_text(&e, ERROR_CELL_HEAD, ERROR_CELL_TAIL)
    );
}

/// A completed run's cells: the segments' and the whole circle's errors, clearance, counts and
/// flags (the Markdown's errors through `bold`).
fn push_metric_cells(
    row: &mut Vec<String>,
    mdrow: &mut String,
    m: &crate::run::metrics::Metrics,
    segments: usize,
    max_segments: usize,
    at_rate: String,
    bold: impl Fn(String) -> String,
) {
    for k in 0..max_segments {
        row.push(m.segments.get(k).map_or_else(String::new, |s| fixed(s.err_max_mm, 6)));
        if k < segments {
            let shown = m.segments.get(k).map_or_else(String::new, |s| format!("{:.3}", s.err_max_mm));
            let _ = write!(mdrow, " {shown} |");
        }
    }
    let flags = m.flags();
    row.extend([
        fixed(m.whole.err_max_mm, 6),
        fixed(m.whole.err_max_after_start_mm, 6),
        fixed(m.whole.err_mean_mm, 6),
        m.whole.min_clearance_mm.map_or_else(String::new, |v| fixed(v, 3)),
        m.whole.contacts.to_string(),
        m.limit_violations.to_string(),
        m.branch_jumps.to_string(),
        status_cell(&flags, &m.marks.marks()),
        at_rate,
    ]);
    let marks = m.tokens();
    let c = m.whole.min_clearance_mm.map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
    let _ = writeln!(
        mdrow,
        " {} | {} | {:.3} | {c} | {} | {} |",
        bold(format!("{:.3}", m.whole.err_max_mm)),
        bold(format!("{:.3}", m.whole.err_max_after_start_mm)),
        m.whole.err_mean_mm,
        m.whole.contacts,
        if marks.is_empty() { "-".to_string() } else { marks.join(", ") }
    );
}

/// A text cell of runs.csv: one line, no control characters (a planner's bytes in an error or
/// a label, a newline in a message), each written as `\u{..}`; CSV quotes the rest.
pub fn text_cell(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\r' | '\t' => " ".to_string(),
            c if c.is_control() => format!("\\u{{{:x}}}", c as u32),
            c => c.to_string(),
        })
        .collect()
}
