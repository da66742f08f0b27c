//! `harness check` and `harness bless`: a sweep against golden tables
//! (`crate::report::check`), with the report as text, JSON or JUnit XML.

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::Failure;
use crate::report::check::{self, Tolerance};

/// Compares `out` with `golden`; writes the JSON and JUnit reports when asked.
///
/// # Errors
/// Exit 1 with the report when the check fails; 2 for bad input or I/O.
pub fn check(
    out: &Path,
    golden: &Path,
    tol: Tolerance,
    json: Option<&PathBuf>,
    junit: Option<&PathBuf>,
) -> Result<String, Failure> {
    let input = |e: anyhow::Error| (2, e);
    let report = check::check(out, golden, tol).map_err(input)?;
    let write = |path: &PathBuf, text: String| {
        std::fs::write(path, text).map_err(|e| input(anyhow!("cannot write {}: {e}", path.display())))
    };
    if let Some(path) = json {
        write(path, serde_json::to_string_pretty(&report.json()).map_err(|e| input(e.into()))? + "\n")?;
    }
    if let Some(path) = junit {
        write(path, report.junit())?;
    }
    let text = report.text();
    if report.passed() {
        Ok(text.trim_end().to_string())
    } else {
        Err((1, CheckFailed(text.trim_end().to_string()).into()))
    }
}

/// A regression check that found problems: its report, every line of it (the error printer
/// keeps them, where other messages become one line).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CheckFailed(pub String);

/// Makes the tables of `out` the golden ones in `golden`.
///
/// # Errors
/// Exit 2: not a finished sweep, or I/O.
pub fn bless(out: &Path, golden: &Path) -> Result<String, Failure> {
    let copied = check::bless(out, golden).map_err(|e| (2, e))?;
    Ok(format!("blessed: {}", copied.join(", ")))
}
