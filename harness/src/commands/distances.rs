//! `harness scene SCENARIO --q Q1,...,Q7 [--layout L]`: every distance the verdict checks at
//! one configuration, from the robot's collision geometry: each moving link to each obstacle
//! part and each fixed link of the robot's body (`distances`), and each pair of moving links
//! not allowed to touch (`self`). Negative or zero is contact.

use std::path::Path;

use anyhow::anyhow;
use planner::JointVector;
use serde_json::{Value, json};

use super::Failure;
use crate::scenario::Scenario;

/// The distances at `q` in `layout` (default: the scenario's first), as JSON.
///
/// # Errors
/// `(2, error)` for bad input: an unreadable scenario, and [`distances_of`]'s.
pub fn distances(scenario: &Path, layout: Option<&str>, q: &[f64]) -> Result<Value, Failure> {
    let sc = Scenario::load(scenario).map_err(|e| (2u8, e))?;
    distances_of(&sc, layout, q).map_err(|e| (2u8, e))
}

/// The distances at `q` in `layout` of the loaded scenario `sc` (also the Python package's
/// `Scenario.distances`).
///
/// # Errors
/// A wrong number of joint values, a value outside its limits, an unknown layout, a scenario
/// that checks the capsule model.
pub fn distances_of(sc: &Scenario, layout: Option<&str>, q: &[f64]) -> anyhow::Result<Value> {
    let model = &sc.model;
    if q.len() != planner::DOF {
        anyhow::bail!("q: {} values given, the arm has {} joints", q.len(), planner::DOF);
    }
    let q = JointVector::from_column_slice(q);
    for (i, j) in model.joints().iter().enumerate() {
        if !j.limits.contains(q[i]) {
            anyhow::bail!(
                "q: joint {} = {} is outside its limits [{}, {}]",
                j.name,
                q[i],
                j.limits.lower,
                j.limits.upper
            );
        }
    }
    let layout = match layout {
        Some(l) => l.to_string(),
        None => sc.layout_names().into_iter().next().ok_or_else(|| anyhow!("no layout"))?,
    };
    let obstacles = sc.layouts.get(&layout).ok_or_else(|| {
        anyhow!(
            "layout {layout}: not a layout of {} (it has {})",
            sc.path.display(),
            sc.layout_names().join(", ")
        )
    })?;
    let Some(geometry) = &sc.geometry else {
        anyhow::bail!(
            "{}: the verdict checks the capsule model here ([robot] collision = \"capsules\", or a URDF without collision shapes): the distances are the URDF's shapes'",
            sc.path.display()
        );
    };
    let d = geometry.distances(model.chain(), &q, obstacles);
    let entries: Vec<Value> =
        d.obstacles.iter().map(|(l, o, m)| json!({ "link": l, "obstacle": o, "distance_m": m })).collect();
    let own: Vec<Value> = d.own.iter().map(|(a, b, m)| json!({ "links": [a, b], "distance_m": m })).collect();
    Ok(json!({
        "scenario": sc.path.display().to_string(),
        "layout": layout,
        "q_rad": q.as_slice(),
        "distances": entries,
        "self": own,
    }))
}
