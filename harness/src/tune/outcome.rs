//! How a tune ended, for the command's message and exit status. Does not: decide it (`super`,
//! `super::validate`).

/// How a tune ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TuneOutcome {
    /// Every trial done and the outputs written: a best setting (or a front) was found.
    Done {
        /// What to tell the user.
        message: String,
    },
    /// Every trial done, but none met the constraints: no best setting, said so.
    NoFeasible {
        /// Which constraints failed how often.
        message: String,
    },
    /// This worker found nothing left to claim; other workers finish the trials they hold,
    /// and the last of them writes the outputs.
    LeftToOthers {
        /// Which.
        message: String,
    },
    /// Ctrl-C: the finished trials are in the journal; `--resume` continues.
    Interrupted,
}
