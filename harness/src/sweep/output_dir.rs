//! The output folder of a sweep: one sweep's results, never half old and half new.
//!
//! A sweep (or merge) owns the names it writes in its folder and nothing else: before it
//! starts, the previous sweep's tables, run files, series, figures and report are removed (a
//! `--resume` keeps the run files and series of the runs it will reuse, and removes the
//! others), so that a folder never mixes the runs of two sweeps; other files (a `golden/`
//! folder, a README) are left alone. `harness plot` likewise removes the old figures and pages
//! before drawing.

use std::collections::BTreeSet;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// The lock file of an output folder: held (an OS file lock) by the one sweep, merge or plot
/// that writes into the folder; its text names the holder.
pub const LOCK_FILE: &str = ".harness.lock";

/// One writer's hold on an output folder, released when dropped (or when the process ends,
/// however it ends: the OS drops the lock with the file).
#[derive(Debug)]
pub struct OutLock {
    _file: std::fs::File,
    path: PathBuf,
}

impl OutLock {
    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Takes `out` for `what` (`harness sweep`, `harness merge`), creating it: a second writer
/// into the same folder is refused at once, naming the holder, instead of two sweeps leaving
/// one folder that matches neither.
///
/// # Errors
/// The folder cannot be created or locked; another process holds it (its pid and command).
pub fn lock(out: &Path, what: &str) -> anyhow::Result<OutLock> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let path = out.join(LOCK_FILE);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(&path).unwrap_or_default();
            bail!(
                "{}: another harness writes into this folder ({}); wait for it to finish or give another --out",
                out.display(),
                if holder.trim().is_empty() {
                    "its holder did not say who it is".to_string()
                } else {
                    holder.trim().to_string()
                }
            );
        }
        Err(std::fs::TryLockError::Error(e)) => {
            return Err(e).with_context(|| format!("cannot lock {}", path.display()));
        }
    }
    let me = format!("{what}, pid {}, since {}", std::process::id(), unix_time());
    file.set_len(0)
        .and_then(|()| file.write_all(me.as_bytes()))
        .and_then(|()| file.flush())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(OutLock { _file: file, path })
}

/// Seconds since 1970 (for the lock's note of when it was taken).
fn unix_time() -> String {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or_else(|_| "?".into(), |d| format!("{} s after 1970", d.as_secs()))
}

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
/// files (`runs/<id>.json.gz`) of those run ids and the series files of those names stay.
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
                prune(&dir, |name| super::store::run_id_of(name).is_some_and(|id| ids.contains(id)))?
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
