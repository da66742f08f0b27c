//! The output folder of a sweep: one sweep's results, never half old and half new.
//!
//! A sweep (or merge) owns the names it writes in its folder and nothing else: before it
//! starts, the previous sweep's tables, run files, series, figures and report are removed (a
//! `--resume` keeps the run files and series of the runs it will reuse, and removes the
//! others), so that a folder never mixes the runs of two sweeps; other files (a `golden/`
//! folder, a README) are left alone. `harness plot` likewise removes the old figures and pages
//! before drawing.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::Context;

/// Files a sweep writes at the top of its folder.
pub const SWEEP_FILES: [&str; 9] = [
    "runs.csv",
    "segments.csv",
    "table5.csv",
    "table5.md",
    "stats.csv",
    "stats.md",
    "summary.json",
    "manifest.json",
    "index.html",
];

/// Folders a sweep writes, the run store and the series first.
pub const SWEEP_DIRS: [&str; 6] = ["runs", "series", "figures", "replay", "strips", "assets"];

/// The report's part: what `harness plot` writes.
pub const REPORT_ENTRIES: [&str; 5] = ["index.html", "figures", "replay", "strips", "assets"];

fn remove(path: &Path) -> anyhow::Result<()> {
    let result = if path.is_dir() { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) };
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e).with_context(|| format!("cannot remove the old {}", path.display())),
    }
}

/// Removes a previous sweep's outputs from `out` (see the module doc); with `keep`, the run
/// files (`runs/<id>.json`) of those run ids and the series files of those names stay.
///
/// # Errors
/// Files that cannot be removed.
pub fn clear(out: &Path, keep: Option<(&BTreeSet<String>, &BTreeSet<String>)>) -> anyhow::Result<()> {
    for f in SWEEP_FILES {
        remove(&out.join(f))?;
    }
    for d in SWEEP_DIRS {
        let dir = out.join(d);
        match (keep, d) {
            (Some((ids, _)), "runs") => {
                prune(&dir, |name| name.strip_suffix(".json").is_some_and(|id| ids.contains(id)))?
            }
            (Some((_, series)), "series") => prune(&dir, |name| series.contains(name))?,
            _ => remove(&dir)?,
        }
    }
    Ok(())
}

/// Removes the entries of `dir` whose file names `keep` refuses.
fn prune(dir: &Path, keep: impl Fn(&str) -> bool) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries {
        let path = entry.with_context(|| format!("cannot read {}", dir.display()))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if !keep(&name) {
            remove(&path)?;
        }
    }
    Ok(())
}

/// Removes the report of `out` (index.html, figures, replays, strips, assets) before it is
/// drawn again.
///
/// # Errors
/// Files that cannot be removed.
pub fn clear_report(out: &Path) -> anyhow::Result<()> {
    for e in REPORT_ENTRIES {
        remove(&out.join(e))?;
    }
    Ok(())
}
