//! `harness ik`: IK solutions with the redundancy parameter psi, per branch.

use anyhow::{Context, anyhow};
use planner::redundancy::{PsiSearch, Solution};
use planner::{Branch, Model, Pose};
use serde_json::{Value, json};

fn solution_json(model: &Model, s: &Solution) -> Value {
    json!({
        "q": s.q.as_slice(),
        "psi": s.psi,
        "branch": s.branch.to_string(),
        "limit_margin_rad": model.limit_margin(&s.q),
    })
}

/// IK solutions for `pose`: with `psi`, at that psi (the branch farthest from the limits, or
/// every branch with `all`); without, per branch the psi farthest from the limits (the best
/// branch, or every branch with `all`). With `only`, that branch alone.
///
/// # Errors
/// When no branch reaches the pose: every branch tried, each with its failure.
pub fn ik(
    model: &Model,
    pose: &Pose,
    psi: Option<f64>,
    all: bool,
    only: Option<Branch>,
) -> anyhow::Result<Value> {
    let mut solutions: Vec<Solution> = Vec::new();
    let wanted = |b: Branch| only.is_none_or(|o| o == b);
    let mut errors: Vec<String> = Vec::new();
    match psi {
        Some(psi) => {
            for (branch, result) in model.ik_branches(pose, psi)?.into_iter().filter(|(b, _)| wanted(*b)) {
                match result {
                    Ok(q) => solutions.push(Solution { q, psi, branch }),
                    Err(e) => errors.push(format!("{branch}: {e}")),
                }
            }
        }
        None => {
            for branch in Branch::ALL.into_iter().filter(|b| wanted(*b)) {
                match model.ik_best_psi(pose, branch, PsiSearch::default()) {
                    Ok(s) => solutions.push(s),
                    Err(e) => errors.push(format!("{branch}: {e}")),
                }
            }
        }
    }
    if solutions.is_empty() {
        let tried = if only.is_some() { "the branch asked for" } else { "every branch" };
        return Err(anyhow!("{}", errors.join("; ")))
            .context(format!("no IK solution on {tried} ({} tried)", errors.len()));
    }
    if !all {
        let best = solutions
            .iter()
            .copied()
            .max_by(|a, b| model.limit_margin(&a.q).total_cmp(&model.limit_margin(&b.q)))
            .expect("not empty");
        solutions = vec![best];
    }
    Ok(json!({ "solutions": solutions.iter().map(|s| solution_json(model, s)).collect::<Vec<_>>() }))
}
