//! The classification of a layout before any run, with the planner's own in-plane checks at
//! the teaching points and at [`CLASSIFY_SAMPLES`] instants between them: `free` (the start psi
//! stays clear all along), `blocking` (psi must move somewhere, and a clear psi exists
//! everywhere), `infeasible` (no clear start, or no clear psi at some instant, with where).

use planner::methods::{self, MethodSettings, Task};
use serde::Serialize;

/// Instants along the circle where the classification checks psi (besides the teaching points).
pub const CLASSIFY_SAMPLES: usize = 240;

/// How a layout stands before any run.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "class", rename_all = "lowercase")]
pub enum Class {
    /// The start psi stays clear all along the path.
    Free,
    /// Psi must move somewhere, and a clear psi exists everywhere.
    Blocking {
        /// First instant where the start psi interferes [s].
        first_blocked_s: f64,
        /// What the start psi meets there: `obstacle` (a link within the safety distance), or
        /// `joint limits` (the pose at that psi needs a joint beyond its limits, which can
        /// happen on a layout without obstacles).
        cause: String,
    },
    /// No clear start, or no clear psi at some instant.
    Infeasible {
        /// Why.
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

/// Classifies the layout of `task` with the methods' `settings` (safety distance).
pub fn classify(task: &Task<'_>, settings: &MethodSettings) -> Class {
    let model = task.model;
    let options = settings.clearance();
    let pose0 = task.path.sample(0.0).pose;
    let start_clear = planner::Branch::ALL.iter().any(|b| {
        model
            .ik_best_psi(&pose0, *b, planner::redundancy::PsiSearch::default())
            .is_ok_and(|s| model.solve_clear(&pose0, s.psi, *b, task.obstacles, &options).is_ok())
    });
    if !start_clear {
        let e =
            methods::initial_configuration(task, settings).err().map_or_else(String::new, |e| e.to_string());
        return Class::Infeasible { reason: format!("the start is blocked: {e}"), at_s: Some(0.0) };
    }
    let start = match methods::initial_configuration(task, settings) {
        Ok(s) => s,
        Err(e) => {
            return Class::Infeasible {
                reason: format!("no branch reaches every teaching point clear: {e}"),
                at_s: None,
            };
        }
    };
    let psi0 = start.q[model.redundancy_joint()];
    let duration = task.path.duration_s();
    let mut times: Vec<f64> =
        (0..CLASSIFY_SAMPLES).map(|k| duration * k as f64 / CLASSIFY_SAMPLES as f64).collect();
    times.extend(task.path.teaching_times(task.teaching_points));
    times.sort_by(f64::total_cmp);
    let mut ws = planner::Kinematics::new(model);
    // Why the start psi does not hold at `t`, if it does not.
    let blocked = |t: f64, ws: &mut planner::Kinematics| match model.ik(
        &task.path.sample(t).pose,
        psi0,
        start.branch,
    ) {
        Err(_) => Some("joint limits"),
        Ok(q) => (!model.is_clear(
            model.kinematics(&q, ws),
            task.obstacles,
            options.safety_distance_m,
            options.margin_m,
        ))
        .then_some("obstacle"),
    };
    let Some((first_blocked_s, cause)) = times.iter().find_map(|t| blocked(*t, &mut ws).map(|c| (*t, c)))
    else {
        return Class::Free;
    };
    let mut psi = psi0;
    for t in times {
        match model.solve_clear(&task.path.sample(t).pose, psi, start.branch, task.obstacles, &options) {
            Ok(c) => psi = c.psi,
            Err(e) => {
                return Class::Infeasible {
                    reason: format!(
                        "no clear psi at t = {t:.2} s ({:.0}% of the circle): {e}",
                        100.0 * t / duration
                    ),
                    at_s: Some(t),
                };
            }
        }
    }
    Class::Blocking { first_blocked_s, cause: cause.to_string() }
}
