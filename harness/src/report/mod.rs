//! The report: what a finished sweep becomes for people and for tools. `runs.csv` and Table 5
//! (`tables`, its fixed text in `table5_text`), `cycles.csv` (`cycles`), the sensitivity studies (`study`), `summary.json` (`summary`), the statistics over layout families (`stats`), the
//! effect of every tunable list (`tunables`), the figures (`figures` draws them with the shared
//! style of `style` and their legends placed by `legend`, the run figures of `run_figures` and the family figures of
//! `family_figures`), `index.html` (`index`), the replay pages (`replay`) and strips (`strip`),
//! and the regression check against golden tables (`check`, its report in `check_output`).
//!
//! Does not: run anything or decide what runs (`crate::sweep`, `crate::run`); it reads the
//! finished runs a sweep hands over, or the files a sweep wrote.

pub mod check;
pub mod check_output;
pub mod cycle_figures;
pub mod cycles;
pub mod family_figures;
pub mod figures;
pub mod index;
pub mod legend;
pub mod pages;
pub mod path_plane;
pub mod pieces;
pub mod plot_area;
pub mod psi_map_figure;
pub mod replay;
pub mod run_figures;
pub mod scene_figure;
pub mod stats;
pub mod strip;
pub mod study;
pub mod study_figures;
pub mod style;
pub mod summary;
pub mod table5_text;
pub mod tables;
pub mod tunables;

use std::path::Path;

use crate::sweep::execute::Finished;

/// The tables and summary [`write_outputs`] writes, removed again when one of them fails.
const TABLES: [&str; 11] = [
    "runs.csv",
    "segments.csv",
    "pieces.csv",
    "cycles.csv",
    "table5.csv",
    "table5.md",
    "stats.csv",
    "stats.md",
    "study.csv",
    "study.md",
    "summary.json",
];

/// Writes the tables and `summary.json` of `results` into `out` (the sweep's and the merge's
/// one writer, so that both give the same bytes). When a write fails (a full disk), the tables
/// written so far are removed, so that no half set reads as a result; the run files and
/// series stay, and `--resume` (or `harness merge`) writes the tables again.
///
/// # Errors
/// Unwritable files, with the path and what to do.
pub fn write_outputs(out: &Path, finished: &Finished) -> anyhow::Result<()> {
    write_tables(out, finished).map_err(|e| {
        for name in TABLES {
            let _ = std::fs::remove_file(out.join(name));
        }
        e.context(format!(
            "the tables of {} were not written (the finished runs are kept: --resume writes them again)",
            out.display()
        ))
    })
}

fn write_tables(out: &Path, finished: &Finished) -> anyhow::Result<()> {
    let Finished { results, scenarios, scenario_errors, shards, .. } = finished;
    tables::write_runs_csv(&out.join("runs.csv"), &out.join("segments.csv"), results, scenarios)?;
    cycles::write_cycles_csv(&out.join("cycles.csv"), results, scenarios)?;
    let effects = tunables::effects(results, scenarios);
    tables::write_table5(&out.join("table5.csv"), &out.join("table5.md"), results, scenarios, &effects)?;
    pieces::write_pieces_csv(&out.join("pieces.csv"), results, scenarios)?;
    pieces::append_piece_tables(&out.join("table5.md"), results, scenarios)?;
    let stats = stats::write(&out.join("stats.csv"), &out.join("stats.md"), results, scenarios)?;
    study::write(&out.join("study.csv"), &out.join("study.md"), results, scenarios)?;
    let mut summary = summary::summary(results, scenarios, scenario_errors, shards);
    summary.families = stats::families_json(scenarios);
    summary.stats = stats;
    summary.tunables = effects.iter().map(tunables::Effect::entry).collect();
    let path = out.join("summary.json");
    crate::sweep::store::write_atomic(&path, summary.to_json()?.as_bytes())
}
