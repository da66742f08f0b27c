//! `harness clear`: the psi nearest to a previous one at which every configuration plane is
//! clear of the obstacles.

use anyhow::{Context, anyhow};
use planner::{Branch, Model, Pose};
use serde_json::{Value, json};

/// The psi nearest to `psi_prev` that keeps every plane clear of `obstacles` (on `branch`, or
/// on the branch that needs the smallest change), with the per-plane clearances.
///
/// # Errors
/// When no branch reaches the pose clear of the obstacles: the first branch's reason.
pub fn clear(
    model: &Model,
    pose: &Pose,
    obstacles: &[robot::obstacles::Obstacle],
    psi_prev: f64,
    branch: Option<Branch>,
    options: &planner::clearance::ClearanceOptions,
) -> anyhow::Result<Value> {
    let branches: Vec<Branch> = match branch {
        Some(b) => vec![b],
        None => Branch::ALL.to_vec(),
    };
    let mut best: Option<(Branch, planner::clearance::Cleared)> = None;
    let mut first_error = None;
    for b in branches {
        match model.solve_clear(pose, psi_prev, b, obstacles, options) {
            Ok(c) => {
                let better = best.as_ref().is_none_or(|(_, o)| {
                    let (d, od) = ((c.psi - psi_prev).abs(), (o.psi - psi_prev).abs());
                    d < od - 1e-12
                        || (d <= od + 1e-12 && c.report.min_clearance_m() > o.report.min_clearance_m())
                });
                if better {
                    best = Some((b, c));
                }
            }
            Err(e) => {
                first_error.get_or_insert(format!("{b}: {e}"));
            }
        }
    }
    let Some((b, c)) = best else {
        return Err(anyhow!(first_error.unwrap_or_default())).context("no clear configuration");
    };
    let planes = c.report.per_plane_m(model.planes().len());
    let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    Ok(json!({
        "q": c.q.as_slice(),
        "psi": c.psi,
        "branch": b.to_string(),
        "safety_distance_m": options.safety_distance_m,
        "min_clearance_m": finite(c.report.min_clearance_m()),
        "planes": planes.iter().enumerate().map(|(k, &v)| json!({ "plane": format!("P{}", k + 1), "min_clearance_m": finite(v) })).collect::<Vec<_>>(),
        "pairs": c.report.pairs.iter().map(|p| json!({
            "plane": format!("P{}", p.plane + 1),
            "link": p.link,
            "obstacle": p.obstacle,
            "clearance_m": p.clearance_m,
        })).collect::<Vec<_>>(),
    }))
}
