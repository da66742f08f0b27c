//! `harness tune`: the search of `crate::tune` and its exit status (0 with a best setting or
//! a front, 1 when no trial met the constraints or the tune was interrupted, 2 for a refused
//! tune file or I/O errors). A worker that found nothing left to claim exits 0 saying which
//! worker finishes.

use anyhow::anyhow;

use super::Failure;
pub use crate::tune::TuneArgs;
use crate::tune::TuneOutcome;

/// Runs the tune and returns the final line.
///
/// # Errors
/// Exit 2 for bad input, 1 when no trial is feasible or on Ctrl-C.
pub fn tune(args: &TuneArgs) -> Result<String, Failure> {
    match crate::tune::tune(args).map_err(|e| (2, e))? {
        TuneOutcome::Done { message } => {
            Ok(format!("{message}; best.toml, validation.md and index.html in {}", args.out.display()))
        }
        TuneOutcome::LeftToOthers { message } => Ok(message),
        TuneOutcome::NoFeasible { message } => Err((
            1,
            anyhow!(
                "{message}; trials.csv and validation.md in {} say more (no best.toml)",
                args.out.display()
            ),
        )),
        TuneOutcome::Interrupted => Err((
            1,
            anyhow!(
                "interrupted; the finished trials are in {}; harness tune --resume continues",
                args.out.join("journal.jsonl").display()
            ),
        )),
    }
}
