//! `harness plot`: the figures, replays, strips and `index.html` of a finished sweep, drawn
//! again from its files (the old ones removed first).

use std::path::Path;

use super::Failure;

/// Draws the report of the sweep in `out` (PNG figures, and SVG beside them when `svg`).
///
/// # Errors
/// Exit 2: not a finished sweep, or drawing and I/O errors.
pub fn plot(out: &Path, svg: bool) -> Result<String, Failure> {
    crate::sweep::output_dir::clear_report(out).map_err(|e| (2, e))?;
    let n = crate::report::figures::plot(out, svg).map_err(|e| (2, e))?;
    Ok(format!("{n} figure files and {}", out.join("index.html").display()))
}
