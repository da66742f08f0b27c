//! `harness merge`: the shard folders of a sharded sweep merged (`crate::sweep::merge`) and
//! their tables written (`crate::report`), as the unsharded sweep would have them.

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::Failure;

/// Merges `shards` into `out`, writes the tables (and figures with `plot`).
///
/// # Errors
/// Exit 1 when the shards do not fit together, runs failed (without `allow_failures`) or
/// carry a mark of `fail_on`,
/// 2 for I/O.
pub fn merge(
    shards: &[PathBuf],
    out: &Path,
    plot: bool,
    svg: bool,
    allow_failures: bool,
    fail_on: &[super::fail_on::FailOn],
) -> Result<String, Failure> {
    // One writer per folder, held until the tables and figures are written.
    let _lock = crate::sweep::output_dir::lock(out, "harness merge").map_err(|e| (2, e))?;
    let merged = crate::sweep::merge::merge(shards, out).map_err(|e| (1, e))?;
    crate::report::write_outputs(out, &merged.sweep).map_err(|e| (2, e))?;
    let mut text = crate::sweep::merge::describe(&merged.outcome, out);
    if plot || svg {
        let n = crate::report::figures::plot(out, svg).map_err(|e| (2, e))?;
        text.push_str(&format!("; {n} figure files and {}", out.join("index.html").display()));
    }
    if merged.outcome.failed > 0 && !allow_failures {
        return Err((1, anyhow!("{text}; runs failed (--allow-failures exits 0)")));
    }
    if let Some(why) = super::fail_on::offending(&merged.sweep.results, fail_on) {
        return Err((1, anyhow!("{text}; {why}")));
    }
    Ok(text)
}
