//! The classification of a layout before any run, from its (t, psi) feasibility map
//! (`planner::feasibility`, issue 33): `free` (the start the methods take, psi held, stays
//! feasible all along), `blocking` (a band of feasible psi runs around the whole turn from the
//! start, and the held start psi leaves it: where and why), `infeasible` only when no band
//! runs around the turn, with the time, segment and causes where the longest one closes.

use planner::feasibility::bands::Verdict;
use planner::methods::{MethodSettings, Task};
use serde::{Deserialize, Serialize};

/// How a layout stands before any run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "class", rename_all = "lowercase")]
pub enum Class {
    /// The start psi stays feasible all along the path.
    Free,
    /// Psi must move somewhere, and a band of feasible psi runs around the turn.
    Blocking {
        /// First instant where the start psi, held, is excluded [s].
        first_blocked_s: f64,
        /// What excludes it there: a joint's limit, an obstacle's safety distance, no IK.
        cause: String,
    },
    /// No band of feasible psi runs around the turn (or none from a pinned start).
    Infeasible {
        /// Why: where the longest band closes and what closes it.
        reason: String,
        /// Where on the path [s], when it is an instant.
        at_s: Option<f64>,
    },
}

impl Class {
    /// `free`, `blocking` or `infeasible`.
    pub fn name(&self) -> &'static str {
        match self {
            Class::Free => "free",
            Class::Blocking { .. } => "blocking",
            Class::Infeasible { .. } => "infeasible",
        }
    }
}

/// Classifies the layout of `task` with the methods' `settings` (safety distance), on the
/// task's map (or one built for it).
pub fn classify(task: &Task<'_>, settings: &MethodSettings) -> Class {
    match planner::methods::start::verdict(task, settings) {
        Verdict::Free => Class::Free,
        Verdict::Blocking { first_blocked_s, cause } => Class::Blocking { first_blocked_s, cause },
        Verdict::Infeasible { at_s, reason } => Class::Infeasible { reason, at_s: Some(at_s) },
    }
}
