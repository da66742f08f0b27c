//! `harness layouts SCENARIO`: every layout of a scenario, generated ones with their class,
//! without running anything.

use std::path::Path;

use serde_json::{Value, json};

use crate::scenario::Scenario;

/// The layouts of the scenario at `path`: fixed ones, and per family its class counts and
/// every member with its class (and reason) and its obstacles as drawn.
///
/// # Errors
/// A scenario that does not load.
pub fn layouts(path: &Path) -> anyhow::Result<Value> {
    let sc = Scenario::load(path)?;
    let fixed: Vec<Value> = sc
        .layouts
        .keys()
        .filter(|l| sc.family_of(l).is_none())
        .map(|l| json!({ "name": l, "obstacles": sc.layout_specs.get(l) }))
        .collect();
    let families: Vec<Value> = sc
        .families
        .iter()
        .map(|(name, members)| {
            let count = |class: &str| {
                members.iter().filter(|m| sc.classes.get(*m).is_some_and(|c| c.name() == class)).count()
            };
            json!({
                "family": name,
                "layouts": members.len(),
                "free": count("free"),
                "blocking": count("blocking"),
                "infeasible": count("infeasible"),
                "members": members.iter().map(|m| json!({
                    "name": m,
                    "classification": sc.classes.get(m),
                    "obstacles": sc.layout_specs.get(m),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    Ok(json!({ "scenario": sc.name, "robot": sc.model.name(), "fixed": fixed, "families": families }))
}
