//! `pieces.csv` and the per-piece tables below Table 5: each piece of a path other than the
//! circle (line, arc, blend) with its length and the run's error and clearance there, because
//! a welding engineer reads the error per seam leg and per corner.
//!
//! Written only when a run of the sweep is on such a path: a sweep of circles writes the files
//! it always wrote, byte for byte.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

use super::tables::{method_label, period_cell};
use crate::scenario::Scenario;
use crate::sweep::execute::RunResult;

/// Most pieces a per-piece table in table5.md shows (a column each); a path with more (a CAD
/// polyline) is said in one line, its pieces in pieces.csv.
pub const MAX_TABLE_PIECES: usize = 16;

/// Columns of `pieces.csv`.
pub const PIECES_COLUMNS: [&str; 13] = [
    "run_id",
    "scenario",
    "layout",
    "method_label",
    "plant",
    "step_period_s",
    "piece",
    "kind",
    "length_m",
    "err_max_mm",
    "err_rms_mm",
    "ori_err_max_deg",
    "min_clearance_mm",
];

fn any_pieces(results: &[RunResult], scenarios: &[Scenario]) -> bool {
    results.iter().any(|r| !scenarios[r.plan.scenario].task_paths[r.plan.task.path].pieces().is_empty())
}

/// Writes `pieces.csv` (one row per completed run and piece of its path) when a run is on a
/// path with pieces, and removes a stale one otherwise.
///
/// # Errors
/// I/O errors, naming the file.
pub fn write_pieces_csv(path: &Path, results: &[RunResult], scenarios: &[Scenario]) -> anyhow::Result<()> {
    if !any_pieces(results, scenarios) {
        let _ = std::fs::remove_file(path);
        return Ok(());
    }
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(PIECES_COLUMNS)?;
    for r in results {
        let sc = &scenarios[r.plan.scenario];
        let Some(m) = &r.metrics else { continue };
        let pieces = sc.task_paths[r.plan.task.path].pieces();
        for (k, (piece, s)) in pieces.iter().zip(&m.pieces).enumerate() {
            w.write_record([
                r.plan.id.clone(),
                sc.name.clone(),
                r.plan.layout.clone(),
                method_label(r),
                r.plan.plant.clone(),
                period_cell(r),
                (k + 1).to_string(),
                piece.kind.name().to_string(),
                format!("{:.6}", piece.length_m),
                format!("{:.6}", s.err_max_mm),
                format!("{:.6}", s.err_rms_mm),
                format!("{:.6}", s.ori_err_max_deg),
                s.min_clearance_mm.map_or_else(String::new, |v| format!("{v:.3}")),
            ])?;
        }
    }
    w.flush().with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Appends to `table5.md` one table per scenario, layout and step period of a path with
/// pieces: the largest error on each piece, one row per run (failed runs have no numbers).
///
/// # Errors
/// I/O errors, naming the file.
pub fn append_piece_tables(md: &Path, results: &[RunResult], scenarios: &[Scenario]) -> anyhow::Result<()> {
    if !any_pieces(results, scenarios) {
        return Ok(());
    }
    let mut text = String::from(
        "\n# Per piece: largest tool position error on each piece of the path [mm]\n\nPieces as pieces.csv numbers them (line, arc, blend: the fillet that rounds a corner); a failed run has no numbers.\n",
    );
    // As Table 5 groups them: per scenario, layout and step period, a run that does not
    // depend on the period (common, diffik at its own tick) in the table of every period.
    let mut periods: std::collections::BTreeMap<(usize, &str), Vec<String>> =
        std::collections::BTreeMap::new();
    for r in results {
        let p = period_cell(r);
        let list = periods.entry((r.plan.scenario, r.plan.layout.as_str())).or_default();
        if !p.is_empty() && !list.contains(&p) {
            list.push(p);
        }
    }
    let mut groups: Vec<(usize, &str, String)> = Vec::new();
    for r in results {
        if scenarios[r.plan.scenario].task_paths[r.plan.task.path].pieces().is_empty() {
            continue;
        }
        let all = &periods[&(r.plan.scenario, r.plan.layout.as_str())];
        let mine = period_cell(r);
        let keys = if !mine.is_empty() {
            vec![mine]
        } else if all.is_empty() {
            vec![String::new()]
        } else {
            all.clone()
        };
        for period in keys {
            let key = (r.plan.scenario, r.plan.layout.as_str(), period);
            if !groups.contains(&key) {
                groups.push(key);
            }
        }
    }
    for (scenario, layout, period) in &groups {
        let sc = &scenarios[*scenario];
        let rows: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.plan.scenario == *scenario && r.plan.layout == *layout)
            .filter(|r| {
                let p = period_cell(r);
                p == *period || p.is_empty()
            })
            .collect();
        let pieces = sc.task_paths[rows[0].plan.task.path].pieces();
        let shown = if period.is_empty() { "-" } else { period.as_str() };
        text.push_str(&format!("\n## {}, layout `{layout}`, T = {shown} s\n\n", sc.name));
        if pieces.len() > MAX_TABLE_PIECES {
            text.push_str(&format!(
                "The path has {} pieces, more than a table shows ({MAX_TABLE_PIECES}): pieces.csv has each.\n",
                pieces.len()
            ));
            continue;
        }
        text.push_str("| method | plant |");
        for (k, p) in pieces.iter().enumerate() {
            text.push_str(&format!(" {} {} ({:.0} mm) |", k + 1, p.kind.name(), p.length_m * 1e3));
        }
        text.push_str("\n| --- | --- |");
        text.push_str(&" ---: |".repeat(pieces.len()));
        text.push('\n');
        for r in rows {
            text.push_str(&format!("| {} | {} |", method_label(r), r.plan.plant));
            for k in 0..pieces.len() {
                let cell =
                    r.metrics.as_ref().and_then(|m| m.pieces.get(k)).map(|s| format!("{:.3}", s.err_max_mm));
                text.push_str(&format!(" {} |", cell.unwrap_or_else(|| "failed".into())));
            }
            text.push('\n');
        }
    }
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(md)
        .with_context(|| format!("cannot write {}", md.display()))?;
    f.write_all(text.as_bytes()).with_context(|| format!("cannot write {}", md.display()))
}
